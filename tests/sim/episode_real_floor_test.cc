// The episode on a real floor read through the map_server loader, which comes
// with the tools (OpenCV): kept out of the runtime-only and cross builds.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/planning/graph_search.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_server.h"
#include "tests/test_paths.h"

namespace ariadne::sim {
namespace {

// willow_full_005 has free streaks SLAM drew through glass: frontiers no
// viewpoint reaches, seen by nodes the robot cannot get to. The testing rule
// ends the episode done there, with utility left in the graph; GraphSearch
// (Dijkstra, not the episode's flood) confirms that none of it is reachable.
TEST(EpisodeTest, TestingDoneRuleEndsWhenNoReachableNodeHasUtility) {
  const std::filesystem::path yaml = testing::SharedDir() / "maps/real/willow_full_005.yaml";
  if (!std::filesystem::exists(yaml)) GTEST_SKIP() << yaml << " is missing";
  GroundTruth truth;
  std::string error;
  ASSERT_TRUE(LoadMapServerMap(yaml.string(), 0.05, &truth, &error)) << error;
  const EpisodeConfig config = EpisodeConfigForMap(truth);
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  baselines::NearestFrontierPlanner planner;
  ASSERT_TRUE(planner.Init(config.observation.max_nodes, config.observation.k).ok());
  RunReport report;
  ASSERT_TRUE(RunEpisode(episode, planner, {}, nullptr, &report).ok());
  EXPECT_EQ(report.stop, RunStop::kFinished);
  ASSERT_TRUE(episode.done()) << "ended at step " << episode.steps();
  const ObservationBuilder& obs = episode.observation();
  EXPECT_GT(obs.total_utility(), 0) << "the training rule would have ended it too";
  EXPECT_GT(truth.free_cells - episode.known_free_cells(), config.free_cells_margin);
  planning::GraphSearch search;
  ASSERT_TRUE(search.Init(config.observation.max_nodes, config.observation.k).ok());
  ASSERT_TRUE(search.Run(obs, obs.current_node()).ok());
  for (int i = 0; i < obs.node_count(); ++i) {
    if (search.reachable(i)) {
      EXPECT_EQ(obs.utilities()[i], 0) << "node " << i;
    }
  }
}

}  // namespace
}  // namespace ariadne::sim
