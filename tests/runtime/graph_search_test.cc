#include "ariadne/planning/graph_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/runtime/planner_test_support.h"

namespace ariadne::planning {
namespace {

using testing::Belief;

double EdgeLength(const ObservationBuilder& obs, int a, int b) {
  return std::sqrt(double(SquaredDistance(obs.node_coords()[a], obs.node_coords()[b])));
}

// Bellman-Ford over the same directed edges: the reference distances.
std::vector<double> ReferenceDistances(const ObservationBuilder& obs, int source) {
  std::vector<double> dist(obs.node_count(), GraphSearch::kUnreachable);
  dist[source] = 0.0;
  for (int round = 0; round < obs.node_count(); ++round) {
    for (int u = 0; u < obs.node_count(); ++u) {
      for (const int v : obs.neighbors(u)) {
        dist[v] = std::min(dist[v], dist[u] + EdgeLength(obs, u, v));
      }
    }
  }
  return dist;
}

TEST(GraphSearchTest, MatchesBellmanFordOnGeneratedMaps) {
  const ObservationConfig config;
  GraphSearch search;
  ASSERT_TRUE(search.Init(config.max_nodes, config.k).ok());
  for (const sim::MapLevel level : {sim::MapLevel::kMedium, sim::MapLevel::kComplex}) {
    const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = level, .seed = 7});
    sim::Episode episode;
    ASSERT_TRUE(episode.Reset(truth, sim::EpisodeConfig{}).ok());
    // A few steps in, so that the graph has grown.
    for (int step = 0; step < 10; ++step) {
      const ObservationBuilder& obs = episode.observation();
      const int source = obs.current_node();
      ASSERT_TRUE(search.Run(obs, source).ok());
      ASSERT_EQ(search.source(), source);
      ASSERT_EQ(search.node_count(), obs.node_count());
      const std::vector<double> reference = ReferenceDistances(obs, source);
      int farthest = source;
      for (int v = 0; v < obs.node_count(); ++v) {
        if (reference[v] == GraphSearch::kUnreachable) {
          EXPECT_FALSE(search.reachable(v));
          EXPECT_EQ(search.parent(v), -1);
          EXPECT_EQ(search.FirstStep(v), -1);
          continue;
        }
        EXPECT_NEAR(search.distance(v), reference[v], 1e-9);
        if (v == source) continue;
        // The parent's distance plus the edge gives the node's distance.
        const int p = search.parent(v);
        ASSERT_GE(p, 0);
        const auto list = obs.neighbors(p);
        EXPECT_NE(std::find(list.begin(), list.end(), v), list.end());
        EXPECT_NEAR(search.distance(p) + EdgeLength(obs, p, v), search.distance(v), 1e-9);
        const int first = search.FirstStep(v);
        EXPECT_EQ(search.parent(first), source);
        if (reference[v] > reference[farthest]) farthest = v;
      }
      EXPECT_EQ(search.FirstStep(source), -1);
      sim::StepResult result;
      ASSERT_TRUE(episode.Step(search.FirstStep(farthest), &result).ok());
    }
  }
}

TEST(GraphSearchTest, EqualPathsGoThroughTheLowerIndex) {
  // A 16 x 16 room with a block on the diagonal from (0, 0) to (8, 8): two
  // paths of length 16, through (0, 8) (node 1) and through (8, 0) (node 3).
  const Belief room = Belief(16, 16, kCellFree).Draw({3, 3, 5, 5}, kCellOccupied);
  ObservationConfig config;
  config.map_width = 16;
  config.map_height = 16;
  config.lattice_cols = 3;  // x, y = 0, 8, 15
  config.lattice_rows = 3;
  config.k = 9;
  config.max_nodes = 10;
  config.utility_range = 8;
  config.utility_update_range = 8;
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(config).ok());
  ASSERT_TRUE(obs.Reset(room.view(), {0, 0}).ok());
  const int via_left = obs.FindNode({0, 8});
  const int via_top = obs.FindNode({8, 0});
  const int target = obs.FindNode({8, 8});
  ASSERT_EQ(via_left, 1);
  ASSERT_EQ(via_top, 3);
  const auto list = obs.neighbors(0);
  ASSERT_EQ(std::find(list.begin(), list.end(), target), list.end()) << "the diagonal is blocked";
  GraphSearch search;
  ASSERT_TRUE(search.Init(config.max_nodes, config.k).ok());
  ASSERT_TRUE(search.Run(obs, 0).ok());
  EXPECT_DOUBLE_EQ(search.distance(target), 16.0);
  EXPECT_EQ(search.parent(target), via_left);
  EXPECT_EQ(search.FirstStep(target), via_left);
}

TEST(GraphSearchTest, UnreachableNodesAndErrors) {
  // A wall splits the corridor: the right half cannot be reached.
  const Belief split = Belief(64, 16, kCellFree).Draw({28, 0, 35, 15}, kCellOccupied);
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(testing::CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(split.view(), {20, 8}).ok());
  GraphSearch search;
  EXPECT_EQ(search.Run(obs, 0).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(search.Init(0, 4).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(search.Init(19, 4).ok());
  EXPECT_EQ(search.Run(obs, -1).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(search.Run(obs, obs.node_count()).code(), StatusCode::kOutOfRange);
  ASSERT_TRUE(search.Run(obs, 0).ok());
  const int right = obs.FindNode({47, 0});
  ASSERT_GE(right, 0);
  EXPECT_FALSE(search.reachable(right));
  EXPECT_EQ(search.distance(right), GraphSearch::kUnreachable);
  EXPECT_EQ(search.FirstStep(right), -1);
  EXPECT_TRUE(search.reachable(obs.FindNode({8, 0})));
  GraphSearch small;
  ASSERT_TRUE(small.Init(4, 4).ok());
  EXPECT_EQ(small.Run(obs, 0).code(), StatusCode::kCapacityExceeded);
  GraphSearch narrow;
  ASSERT_TRUE(narrow.Init(19, 3).ok());
  EXPECT_EQ(narrow.Run(obs, 0).code(), StatusCode::kCapacityExceeded);
}

}  // namespace
}  // namespace ariadne::planning
