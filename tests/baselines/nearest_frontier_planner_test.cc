#include "ariadne/baselines/nearest_frontier_planner.h"

#include <gtest/gtest.h>

#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

using testing::Belief;
using testing::Corridor;
using testing::CorridorConfig;

TEST(NearestFrontierPlannerTest, HeadsForTheNearerEndOfACorridor) {
  // The start (20, 8) is nearer the left end, where the frontier is nearer too.
  const Belief corridor = Corridor();
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  baselines::NearestFrontierPlanner planner;
  EXPECT_STREQ(planner.name(), "nearest");
  EXPECT_TRUE(planner.MovesAlongGraph());
  ASSERT_TRUE(planner.Init(19, 4).ok());
  int next = -1;
  ASSERT_TRUE(planner.Plan(corridor.view(), obs, &next).ok());
  const Point target = obs.node_coords()[planner.last_target()];
  EXPECT_LT(target.x, 20) << "the left end is nearer";
  EXPECT_GT(obs.utilities()[planner.last_target()], 0);
  EXPECT_TRUE(testing::IsCollisionFreeEdge(corridor.view(), obs, obs.current_node(), next));
  EXPECT_LT(obs.node_coords()[next].x, 20);
}

TEST(NearestFrontierPlannerTest, OfTwoEquallyNearTargetsTakesTheLowerIndex) {
  // Unknown only right of x = 56; the start (43, 0) lies 4 pixels from the
  // nodes (39, 0) and (47, 0), which both see the frontier at x = 52 within
  // the range of 20. The lower index wins, although it is farther from it.
  const Belief belief = Belief(64, 16).Draw({0, 0, 55, 15}, kCellFree);
  ObservationConfig config = CorridorConfig();
  config.utility_range = 20;
  config.utility_update_range = 20;
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(config).ok());
  ASSERT_TRUE(obs.Reset(belief.view(), {43, 0}).ok());
  const int left = obs.FindNode({39, 0});
  const int right = obs.FindNode({47, 0});
  ASSERT_GE(left, 0);
  ASSERT_LT(left, right);
  ASSERT_GT(obs.utilities()[left], 0);
  ASSERT_GT(obs.utilities()[right], 0);
  baselines::NearestFrontierPlanner planner;
  ASSERT_TRUE(planner.Init(19, 4).ok());
  int next = -1;
  ASSERT_TRUE(planner.Plan(belief.view(), obs, &next).ok());
  EXPECT_EQ(planner.last_target(), left);
  EXPECT_DOUBLE_EQ(planner.last_target_distance(), 4.0);
  EXPECT_EQ(next, left);
}

TEST(NearestFrontierPlannerTest, FailsCleanlyWithoutATarget) {
  const Belief known(64, 16, kCellFree);  // Fully known: no frontier.
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(known.view(), {20, 8}).ok());
  baselines::NearestFrontierPlanner planner;
  int next = -1;
  EXPECT_EQ(planner.Plan(known.view(), obs, &next).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(planner.Init(19, 4).ok());
  EXPECT_EQ(planner.Plan(known.view(), obs, nullptr).code(), StatusCode::kInvalidArgument);
  const Status s = planner.Plan(known.view(), obs, &next);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "no reachable node has utility > 0");
  EXPECT_EQ(planner.last_target(), -1);
  baselines::NearestFrontierPlanner tiny;
  ASSERT_TRUE(tiny.Init(4, 4).ok());
  EXPECT_EQ(tiny.Plan(known.view(), obs, &next).code(), StatusCode::kCapacityExceeded);
}

TEST(NearestFrontierPlannerTest, ExploresGeneratedMapsAlongCollisionFreeEdges) {
  const ObservationConfig config;
  baselines::NearestFrontierPlanner planner;
  ASSERT_TRUE(planner.Init(config.max_nodes, config.k).ok());
  testing::CheckOnGeneratedMaps(planner);
}

}  // namespace
}  // namespace ariadne
