// Our environment against the published one: nearest and utility10 run on
// every dev map with the test-time done rule and 128 steps (EpisodeConfig
// defaults), compared with the trajectory lengths the same planners reach in
// the published Python environment
// (../shared/fixtures/reference/published_env_baselines_dev.json, whose "note"
// defines both planners): means within 3 %; single maps may
// differ where two targets or two paths tie in length and the two
// implementations break the tie differently, which then changes the episode.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/baselines/utility_planner.h"
#include "ariadne/graph_planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_png.h"
#include "tests/test_paths.h"

namespace ariadne {
namespace {

struct Outcome {
  double length = 0.0;
  int steps = 0;
  bool done = false;
};

Outcome RunEpisode(const sim::GroundTruth& truth, GraphPlanner& planner) {
  const sim::EpisodeConfig config;
  sim::Episode episode;
  EXPECT_TRUE(episode.Reset(truth, config).ok());
  sim::RunReport report;
  const Status s = sim::RunEpisode(episode, planner, {}, nullptr, &report);
  EXPECT_TRUE(s.ok() || report.stop == sim::RunStop::kPlannerError)
      << truth.name << ": " << s.message();
  return {episode.travel_distance(), episode.steps(), episode.done()};
}

class PublishedBaselinesTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PublishedBaselinesTest, MeanLengthOnTheDevMapsMatchesThePublishedEnvironment) {
  const std::filesystem::path maps = testing::SharedDir() / "maps" / "dungeon-dev";
  const std::filesystem::path fixture =
      testing::ReferenceDir() / "published_env_baselines_dev.json";
  if (!std::filesystem::exists(maps) || !std::filesystem::exists(fixture)) {
    GTEST_SKIP() << "needs " << maps << " and " << fixture;
  }
  const std::string name = GetParam();
  const nlohmann::json published = nlohmann::json::parse(std::ifstream(fixture))["planners"][name];
  const ObservationConfig observation;
  baselines::NearestFrontierPlanner nearest;
  baselines::UtilityPlanner utility10(10.0, "utility10");
  GraphPlanner* planner = &nearest;
  if (name == "utility10") planner = &utility10;
  ASSERT_TRUE(nearest.Init(observation.max_nodes, observation.k).ok());
  ASSERT_TRUE(utility10.Init(observation.max_nodes, observation.k).ok());
  ASSERT_STREQ(planner->name(), name.c_str());

  double ours_sum = 0.0;
  double theirs_sum = 0.0;
  int maps_run = 0;
  int same = 0;
  for (const auto& [map, entry] : published["per_map"].items()) {
    sim::GroundTruth truth;
    std::string error;
    ASSERT_TRUE(sim::LoadDungeonMap((maps / map).string(), &truth, &error)) << error;
    const Outcome ours = RunEpisode(truth, *planner);
    const double theirs = entry["length"].get<double>();
    ours_sum += ours.length;
    theirs_sum += theirs;
    ++maps_run;
    if (std::abs(ours.length - theirs) < 1e-2 && ours.steps == entry["steps"].get<int>() &&
        ours.done == entry["done"].get<bool>()) {
      ++same;
    } else {
      std::printf("%s %s: ours %.3f (%d steps, done %d), published %.3f (%d steps, done %d)\n",
                  name.c_str(), map.c_str(), ours.length, ours.steps, int(ours.done), theirs,
                  entry["steps"].get<int>(), int(entry["done"].get<bool>()));
    }
  }
  ASSERT_EQ(maps_run, published["n_maps"].get<int>());
  const double ours_mean = ours_sum / maps_run;
  const double theirs_mean = theirs_sum / maps_run;
  std::printf("%s: mean length ours %.1f, published %.1f (%+.2f %%); %d of %d maps identical\n",
              name.c_str(), ours_mean, theirs_mean, 100.0 * (ours_mean / theirs_mean - 1.0), same,
              maps_run);
  EXPECT_NEAR(ours_mean, published["mean_length"].get<double>(), 0.03 * theirs_mean);
}

INSTANTIATE_TEST_SUITE_P(Planners, PublishedBaselinesTest,
                         ::testing::Values("nearest", "utility10"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

}  // namespace
}  // namespace ariadne
