// Replays the published implementation's episode traces
// (../shared/fixtures/reference/trace_*.json) through our simulator and
// compares every step (acceptance criteria of issue #2).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_png.h"
#include "tests/test_paths.h"

namespace ariadne::sim {
namespace {

using nlohmann::json;

// Neighbour lists are compared as sets after dropping the members at the
// largest distance in either list: the published k-d tree orders equal
// distances arbitrarily and keeps an arbitrary subset at the k-th distance.
bool SameUpToTies(const json& reference, std::span<const int32_t> ours,
                  std::span<const Point> coords, int node) {
  auto d2 = [&](int j) { return SquaredDistance(coords[node], coords[j]); };
  int64_t largest = -1;
  for (const int j : reference) largest = std::max(largest, d2(j));
  for (const int j : ours) largest = std::max(largest, d2(j));
  std::set<int> a;
  std::set<int> b;
  for (const int j : reference) {
    if (d2(j) < largest) a.insert(j);
  }
  for (const int j : ours) {
    if (d2(j) < largest) b.insert(j);
  }
  return a == b;
}

class TraceReplayTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TraceReplayTest, ReproducesEveryStep) {
  const auto path = ariadne::testing::ReferenceDir() / GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared fixtures not found: " << path;
  std::ifstream in(path);
  const json trace = json::parse(in);
  const auto map_path =
      ariadne::testing::SharedDir() / "maps" / "dungeon-dev" / trace["map"].get<std::string>();
  GroundTruth truth;
  std::string error;
  ASSERT_TRUE(LoadDungeonMap(map_path.string(), &truth, &error)) << error;
  ASSERT_EQ(truth.start, (Point{trace["start"][0], trace["start"][1]}));
  ASSERT_EQ(truth.free_cells, trace["ground_truth_free_cells"].get<int>());

  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  int64_t nodes_seen = 0;
  int64_t utility_agree = 0;
  int64_t neighbors_agree = 0;
  for (const json& step : trace["steps"]) {
    const int s = step["step"];
    const ObservationBuilder& obs = episode.observation();
    ASSERT_EQ(episode.robot(), (Point{step["robot"][0], step["robot"][1]})) << "step " << s;
    const json& coords = step["node_coords"];
    ASSERT_EQ(int(coords.size()), obs.node_count()) << "step " << s;
    for (int i = 0; i < obs.node_count(); ++i) {
      ASSERT_EQ(obs.node_coords()[i], (Point{coords[i][0], coords[i][1]})) << "step " << s;
      ASSERT_EQ(obs.guidepost()[i], step["guidepost"][i].get<int>()) << "step " << s;
      utility_agree += obs.utilities()[i] == step["utility"][i].get<int>();
      neighbors_agree += SameUpToTies(step["neighbors"][i], obs.neighbors(i), obs.node_coords(), i);
    }
    nodes_seen += obs.node_count();
    const json& frontiers = step["frontiers"];
    ASSERT_EQ(frontiers.size(), obs.frontiers().size()) << "step " << s;
    for (size_t i = 0; i < frontiers.size(); ++i) {
      ASSERT_EQ(obs.frontiers()[i], (Point{frontiers[i][0], frontiers[i][1]})) << "step " << s;
    }
    ASSERT_EQ(episode.known_free_cells(), step["known_free_cells"].get<int>()) << "step " << s;
    ASSERT_EQ(episode.known_occupied_cells(), step["known_occupied_cells"].get<int>())
        << "step " << s;
    ASSERT_NEAR(episode.travel_distance(), step["travel_dist"].get<double>(), 1e-9);
    if (!step.contains("action") || step["action"].is_null()) break;

    StepResult result;
    ASSERT_TRUE(episode.Step(step["action"], &result, MoveRule::kAlongClearLine).ok())
        << "step " << s;
    if (result.off_graph) {
      std::printf("step %d: action %d is not linked in our graph (a tie); moved along a clear "
                  "line\n", s, step["action"].get<int>());
    }
    EXPECT_NEAR(result.reward, step["reward_after_action"].get<double>(), 1e-9) << "step " << s;
    EXPECT_EQ(result.done, step["done_after_action"].get<bool>()) << "step " << s;
  }
  EXPECT_GE(double(utility_agree), 0.995 * nodes_seen);
  EXPECT_GE(double(neighbors_agree), 0.995 * nodes_seen);
  std::printf("%s: utilities agree %lld/%lld, neighbour lists agree up to ties %lld/%lld\n",
              GetParam().c_str(), (long long)utility_agree, (long long)nodes_seen,
              (long long)neighbors_agree, (long long)nodes_seen);
}

INSTANTIATE_TEST_SUITE_P(PublishedTraces, TraceReplayTest,
                         ::testing::Values("trace_img_10000.json", "trace_img_10007.json",
                                           "trace_img_10024.json", "trace_img_10053.json",
                                           "trace_greedy_img_10010.json",
                                           "trace_greedy_img_10030.json"),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.size() - 5);
                           std::replace(name.begin(), name.end(), '.', '_');
                           return name;
                         });

}  // namespace
}  // namespace ariadne::sim
