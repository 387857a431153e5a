#include "ariadne/baselines/utility_planner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/planning/graph_search.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

using testing::Belief;
using testing::CorridorConfig;

// The corridor with a wall across the upper half of its left end: the left
// frontiers are nearer the start (20, 8) but fewer (2) than the right ones (4).
Belief LopsidedCorridor() { return testing::Corridor().Draw({4, 0, 7, 7}, kCellOccupied); }

// Checks the planner's target against a brute-force argmax of
// u * exp(-lambda * C / 640) over the reachable nodes with utility (ties to
// the lowest index) and returns it.
int CheckTargetIsTheArgmax(const baselines::UtilityPlanner& planner,
                           const ObservationBuilder& obs) {
  planning::GraphSearch search;
  EXPECT_TRUE(search.Init(obs.config().max_nodes, obs.config().k).ok());
  EXPECT_TRUE(search.Run(obs, obs.current_node()).ok());
  int best = -1;
  double best_g = 0.0;
  for (int i = 0; i < obs.node_count(); ++i) {
    if (i == obs.current_node() || obs.utilities()[i] <= 0 || !search.reachable(i)) continue;
    const double g = obs.utilities()[i] * std::exp(-planner.lambda() * search.distance(i) / 640.0);
    if (best < 0 || g > best_g) {
      best = i;
      best_g = g;
    }
  }
  EXPECT_EQ(planner.last_target(), best);
  EXPECT_DOUBLE_EQ(planner.last_score(), best_g);
  return best;
}

TEST(UtilityPlannerTest, SmallLambdaGoesForUtilityLargeLambdaForDistance) {
  const Belief corridor = LopsidedCorridor();
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  const auto coords = obs.node_coords();
  baselines::UtilityPlanner greedy(1.0, "utility1");
  baselines::UtilityPlanner cautious(25.0, "utility25");
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(greedy.Init(19, 4).ok());
  ASSERT_TRUE(cautious.Init(19, 4).ok());
  ASSERT_TRUE(nearest.Init(19, 4).ok());
  EXPECT_STREQ(greedy.name(), "utility1");
  EXPECT_STREQ(cautious.name(), "utility25");

  int next = -1;
  ASSERT_TRUE(greedy.Plan(corridor.view(), obs, &next).ok());
  const int big = CheckTargetIsTheArgmax(greedy, obs);
  EXPECT_GT(coords[big].x, 40) << "lambda = 1: the right end's larger utility wins";
  EXPECT_GT(coords[next].x, 20);
  EXPECT_TRUE(testing::IsCollisionFreeEdge(corridor.view(), obs, obs.current_node(), next));

  ASSERT_TRUE(cautious.Plan(corridor.view(), obs, &next).ok());
  const int near = CheckTargetIsTheArgmax(cautious, obs);
  ASSERT_TRUE(nearest.Plan(corridor.view(), obs, &next).ok());
  EXPECT_LT(coords[near].x, 20) << "lambda = 25: the nearer left end wins";
  EXPECT_EQ(near, nearest.last_target()) << "a large lambda behaves like nearest";
}

TEST(UtilityPlannerTest, ZeroLambdaTakesTheLargestUtilityLowestIndexFirst) {
  const Belief corridor = testing::Corridor();
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  baselines::UtilityPlanner flat(0.0, "utility0");
  ASSERT_TRUE(flat.Init(19, 4).ok());
  int next = -1;
  ASSERT_TRUE(flat.Plan(corridor.view(), obs, &next).ok());
  int best = -1;
  for (int i = 1; i < obs.node_count(); ++i) {
    if (best < 0 || obs.utilities()[i] > obs.utilities()[best]) best = i;
  }
  EXPECT_EQ(flat.last_target(), best);
  EXPECT_DOUBLE_EQ(flat.last_score(), obs.utilities()[best]);
}

TEST(UtilityPlannerTest, RejectsABadLambdaAndFailsCleanly) {
  EXPECT_EQ(baselines::UtilityPlanner(-1.0, "bad").Init(19, 4).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(baselines::UtilityPlanner(INFINITY, "bad").Init(19, 4).code(),
            StatusCode::kInvalidArgument);
  const Belief known(64, 16, kCellFree);
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(known.view(), {20, 8}).ok());
  baselines::UtilityPlanner planner(10.0, "utility10");
  int next = -1;
  EXPECT_EQ(planner.Plan(known.view(), obs, &next).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(planner.Init(19, 4).ok());
  EXPECT_EQ(planner.Plan(known.view(), obs, nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(planner.Plan(known.view(), obs, &next).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(planner.last_target(), -1);
  baselines::UtilityPlanner tiny(10.0, "utility10");
  ASSERT_TRUE(tiny.Init(4, 4).ok());
  EXPECT_EQ(tiny.Plan(known.view(), obs, &next).code(), StatusCode::kCapacityExceeded);
}

TEST(UtilityPlannerTest, ExploresGeneratedMapsAlongCollisionFreeEdges) {
  const ObservationConfig config;
  for (const double lambda : {1.0, 10.0, 25.0}) {
    baselines::UtilityPlanner planner(lambda, "utility");
    ASSERT_TRUE(planner.Init(config.max_nodes, config.k).ok());
    testing::CheckOnGeneratedMaps(planner);
  }
}

}  // namespace
}  // namespace ariadne
