// Replays the published implementation's episode traces
// (../shared/fixtures/reference/trace_*.json) with
// `ariadne-explore --map MAP --actions ... --dump OURS.json` and compares every
// step of the dump with the trace.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "tests/cli_test_support.h"
#include "tools/common/trace_json.h"

namespace ariadne {
namespace {

using tools::Trace;
using tools::TraceStep;

// Neighbour lists are compared as sets after dropping the members at the
// largest distance in either list: the published k-d tree orders equal
// distances arbitrarily and keeps an arbitrary subset at the k-th distance.
bool SameUpToTies(const std::vector<int>& reference, const std::vector<int>& ours,
                  const std::vector<Point>& coords, int node) {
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

class TraceReplayTest : public testing::CliTest, public ::testing::WithParamInterface<std::string> {
 protected:
  TraceReplayTest() : CliTest("ariadne-explore") {}
};

TEST_P(TraceReplayTest, ExploreReplayReproducesEveryStep) {
  const auto path = ariadne::testing::ReferenceDir() / GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared fixtures not found: " << path;
  Trace reference;
  std::string error;
  ASSERT_TRUE(tools::ReadTrace(path.string(), &reference, &error)) << error;

  std::string actions;
  for (const TraceStep& step : reference.steps) {
    if (!step.action) break;
    actions += (actions.empty() ? "" : ",") + std::to_string(*step.action);
  }
  const auto map = ariadne::testing::SharedDir() / "maps" / "dungeon-dev" / reference.map;
  const std::string dump = Path("replay.json");
  const testing::CliResult run =
      Run("--quiet --map '" + map.string() + "' --actions " + actions + " --dump " + dump);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string output = run.out + run.err;
  Trace ours;
  ASSERT_TRUE(tools::ReadTrace(dump, &ours, &error)) << error;

  EXPECT_EQ(ours.start, reference.start);
  EXPECT_EQ(ours.ground_truth_free_cells, reference.ground_truth_free_cells);
  ASSERT_EQ(ours.steps.size(), reference.steps.size()) << output;
  int64_t nodes_seen = 0;
  int64_t utility_agree = 0;
  int64_t neighbors_agree = 0;
  for (size_t s = 0; s < reference.steps.size(); ++s) {
    const TraceStep& want = reference.steps[s];
    const TraceStep& got = ours.steps[s];
    ASSERT_EQ(got.robot, want.robot) << "step " << s;
    ASSERT_EQ(got.node_coords, want.node_coords) << "step " << s;
    ASSERT_EQ(got.guidepost, want.guidepost) << "step " << s;
    ASSERT_EQ(got.frontiers, want.frontiers) << "step " << s;
    ASSERT_EQ(got.known_free_cells, want.known_free_cells) << "step " << s;
    ASSERT_EQ(got.known_occupied_cells, want.known_occupied_cells) << "step " << s;
    ASSERT_NEAR(got.travel_dist, want.travel_dist, 1e-6) << "step " << s;
    for (size_t i = 0; i < want.node_coords.size(); ++i) {
      utility_agree += got.utility[i] == want.utility[i];
      neighbors_agree += SameUpToTies(want.neighbors[i], got.neighbors[i], want.node_coords, i);
    }
    nodes_seen += want.node_coords.size();
    ASSERT_EQ(got.action, want.action) << "step " << s;
    if (want.action) {
      EXPECT_NEAR(got.reward_after_action, want.reward_after_action, 1e-9) << "step " << s;
      EXPECT_EQ(got.done_after_action, want.done_after_action) << "step " << s;
    }
  }
  EXPECT_GE(double(utility_agree), 0.995 * nodes_seen);
  EXPECT_GE(double(neighbors_agree), 0.995 * nodes_seen);
  std::printf("%s: utilities agree %lld/%lld, neighbour lists agree up to ties %lld/%lld\n%s",
              GetParam().c_str(), (long long)utility_agree, (long long)nodes_seen,
              (long long)neighbors_agree, (long long)nodes_seen, output.c_str());
}

INSTANTIATE_TEST_SUITE_P(PublishedTraces, TraceReplayTest,
                         ::testing::Values("trace_img_10000.json", "trace_img_10007.json",
                                           "trace_img_10024.json", "trace_img_10053.json",
                                           "trace_greedy_img_10010.json",
                                           "trace_greedy_img_10030.json"),
                         [](const auto& info) {
                           return info.param.substr(0, info.param.size() - 5);
                         });

}  // namespace
}  // namespace ariadne
