#include "ariadne/nearest_frontier_planner.h"

#include <gtest/gtest.h>

#include <vector>

namespace ariadne {
namespace {

// A horizontal corridor y in [0, 16) of a 64 x 16 map, known free for
// x in [8, 56); the start (20, 8) is nearer the left end, where the
// frontier is nearer too.
struct Corridor {
  std::vector<uint8_t> cells = std::vector<uint8_t>(64 * 16, kCellUnknown);
  Corridor() {
    for (int y = 0; y < 16; ++y) {
      for (int x = 8; x < 56; ++x) cells[y * 64 + x] = kCellFree;
    }
  }
  GridView view() const { return {cells.data(), 64, 16, 64}; }
};

ObservationConfig CorridorConfig() {
  ObservationConfig c;
  c.map_width = 64;
  c.map_height = 16;
  c.lattice_cols = 9;  // x = 0, 8, ..., 63
  c.lattice_rows = 2;  // y = 0, 15
  c.k = 4;
  c.max_nodes = 19;
  c.utility_range = 12;
  c.utility_update_range = 12;
  return c;
}

TEST(NearestFrontierPlannerTest, HeadsForTheNearerEndOfACorridor) {
  const Corridor corridor;
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  NearestFrontierPlanner planner;
  ASSERT_TRUE(planner.Init(19, 4).ok());
  int next = -1;
  ASSERT_TRUE(planner.Plan(obs, &next).ok());
  const Point target = obs.node_coords()[planner.last_target()];
  EXPECT_LT(target.x, 20) << "the left end is nearer";
  EXPECT_GT(obs.utilities()[planner.last_target()], 0);
  // The step is an edge of the robot's node.
  const auto list = obs.neighbors(obs.current_node());
  EXPECT_NE(std::find(list.begin() + 1, list.end(), next), list.end());
  EXPECT_LT(obs.node_coords()[next].x, 20);
}

TEST(NearestFrontierPlannerTest, FailsCleanlyWithoutATarget) {
  std::vector<uint8_t> cells(64 * 16, kCellFree);  // Fully known: no frontier.
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset({cells.data(), 64, 16, 64}, {20, 8}).ok());
  NearestFrontierPlanner planner;
  int next = -1;
  EXPECT_EQ(planner.Plan(obs, &next).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(planner.Init(19, 4).ok());
  const Status s = planner.Plan(obs, &next);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "no reachable node has utility > 0");
  NearestFrontierPlanner tiny;
  ASSERT_TRUE(tiny.Init(4, 4).ok());
  EXPECT_EQ(tiny.Plan(obs, &next).code(), StatusCode::kCapacityExceeded);
}

}  // namespace
}  // namespace ariadne
