#include "ariadne/baselines/tare_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ariadne/baselines/tare_local_planner.h"
#include "ariadne/planning/graph_search.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_generator.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

using testing::Belief;

// On the paper's maps the default horizon holds the whole map, so there is no
// global layer: every move is TARE Local's, from the same seed.
TEST(TarePlannerTest, OnThePapersMapsItIsTareLocal) {
  const baselines::TareConfig wide;
  const ObservationConfig observation;
  for (const uint64_t seed : {1, 2}) {
    const sim::GroundTruth truth =
        sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = seed});
    baselines::TarePlanner tare;
    baselines::TareLocalPlanner local;
    ASSERT_TRUE(tare.Init(observation.max_nodes, observation.k, 7, wide).ok());
    ASSERT_TRUE(local.Init(observation.max_nodes, observation.k, 7).ok());
    const testing::EpisodeRecord a = testing::RunCheckedEpisode(truth, tare);
    const testing::EpisodeRecord b = testing::RunCheckedEpisode(truth, local);
    EXPECT_EQ(a.nodes, b.nodes) << truth.name;
    EXPECT_TRUE(a.done) << truth.name;
    EXPECT_TRUE(tare.last_global_tour().empty());
  }
}

// A corridor known for 1200 cells with its only frontiers at the far end,
// beyond a 100-cell horizon: the robot heads along the graph for the nearest
// exploring subspace, the global tour's first.
TEST(TarePlannerTest, WithNothingInTheHorizonItHeadsForTheTourFirstSubspace) {
  const Belief corridor = Belief(1240, 40).Draw({0, 0, 1199, 39}, kCellFree);
  const ObservationConfig observation =
      ObservationConfig{}.WithSpacedLattice(1240, 40, sim::kLargeMapLatticeSpacing);
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(observation).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 20}).ok());
  baselines::TareConfig config;
  config.horizon_cells = 100;
  baselines::TarePlanner tare;
  ASSERT_TRUE(tare.Init(observation.max_nodes, observation.k, 1, config).ok());
  int next = -1;
  ASSERT_TRUE(tare.Plan(corridor.view(), obs, &next).ok());
  ASSERT_FALSE(tare.last_global_tour().empty());
  const int first = tare.last_global_tour()[0];
  EXPECT_GT(obs.node_coords()[first].x, 1000) << "the exploring subspace at the far end";
  // Of that subspace, the member nearest the robot.
  planning::GraphSearch search;
  ASSERT_TRUE(search.Init(observation.max_nodes, observation.k).ok());
  ASSERT_TRUE(search.Run(obs, obs.current_node()).ok());
  for (int i = 0; i < obs.node_count(); ++i) {
    if (obs.utilities()[i] > 0 && obs.node_coords()[i].x / config.subspace_cells ==
                                      obs.node_coords()[first].x / config.subspace_cells) {
      EXPECT_GE(search.distance(i), search.distance(first)) << i;
    }
  }
  EXPECT_EQ(next, search.FirstStep(first));
  EXPECT_TRUE(testing::IsCollisionFreeEdge(corridor.view(), obs, obs.current_node(), next));
}

// The global tour visits the exploring subspaces in a 2-opt-optimal order.
TEST(TarePlannerTest, TheGlobalTourIsTwoOptOptimalOverItsLegs) {
  const sim::GroundTruth truth = sim::GenerateDungeonMap({1920, 1440, sim::MapLevel::kComplex, 2});
  sim::EpisodeConfig config = sim::EpisodeConfigForMap(truth);
  config.max_steps = 200;
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  baselines::TarePlanner tare;
  ASSERT_TRUE(tare.Init(config.observation.max_nodes, config.observation.k, 1).ok());
  planning::GraphSearch search;
  ASSERT_TRUE(search.Init(config.observation.max_nodes, config.observation.k).ok());
  int tours = 0;
  while (!episode.finished()) {
    const ObservationBuilder& obs = episode.observation();
    int next = -1;
    ASSERT_TRUE(tare.Plan(episode.belief(), obs, &next).ok());
    const auto tour = tare.last_global_tour();
    if (!tare.last_plan_followed_target() && tour.size() >= 3) {
      ++tours;
      ASSERT_TRUE(search.Run(obs, obs.current_node()).ok());
      std::vector<int> path = {obs.current_node()};
      path.insert(path.end(), tour.begin(), tour.end());
      const auto leg = [&](size_t a, size_t b) {
        if (a == 0) return search.distance(path[b]);
        return std::sqrt(
            double(SquaredDistance(obs.node_coords()[path[a]], obs.node_coords()[path[b]])));
      };
      const size_t m = tour.size();
      for (size_t i = 1; i < m; ++i) {
        for (size_t j = i + 1; j <= m; ++j) {
          double delta = leg(i - 1, j) - leg(i - 1, i);
          if (j < m) delta += leg(i, j + 1) - leg(j, j + 1);
          EXPECT_GE(delta, -1e-6) << "reversing " << i << ".." << j << " shortens the tour";
        }
      }
    }
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(next, &result).ok());
  }
  EXPECT_GT(tours, 10);
}

TEST(TarePlannerTest, RejectsBadSettingsNamingThem) {
  baselines::TarePlanner tare;
  baselines::TareConfig config;
  config.horizon_cells = 0;
  Status s = tare.Init(100, 20, 1, config);
  EXPECT_NE(std::string(s.message()).find("horizon_cells"), std::string::npos) << s.message();
  config = {};
  config.subspace_cells = 0;
  s = tare.Init(100, 20, 1, config);
  EXPECT_NE(std::string(s.message()).find("subspace_cells"), std::string::npos) << s.message();
  config = {};
  config.local.iterations = 0;
  s = tare.Init(100, 20, 1, config);
  EXPECT_NE(std::string(s.message()).find("iterations"), std::string::npos) << s.message();
  EXPECT_EQ(baselines::TarePlanner::RequiredArenaBytes(100, 20, config), 0u);
  int next = -1;
  ObservationBuilder obs;
  EXPECT_EQ(tare.Plan({}, obs, &next).code(), StatusCode::kFailedPrecondition);
}

TEST(TarePlannerTest, ExploresGeneratedMapsAlongCollisionFreeEdges) {
  const ObservationConfig observation;
  baselines::TarePlanner tare;
  ASSERT_TRUE(tare.Init(observation.max_nodes, observation.k, 1).ok());
  testing::CheckOnGeneratedMaps(tare);
}

}  // namespace
}  // namespace ariadne
