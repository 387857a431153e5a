#include "ariadne/sim/lidar.h"

#include <gtest/gtest.h>

#include <vector>

namespace ariadne::sim {
namespace {

// A 30 x 5 map: rows 0, 1, 3, 4 occupied; row 2 free except a wall of
// `wall` cells starting at x = 5. Rays leave row 2 only downward or upward,
// into walls, so row 2 past the wall is reached only through it.
GroundTruth Strip(int wall) {
  GroundTruth t;
  t.width = 30;
  t.height = 5;
  t.cells.assign(30 * 5, kCellOccupied);
  for (int x = 0; x < 30; ++x) t.cells[2 * 30 + x] = kCellFree;
  for (int x = 5; x < 5 + wall; ++x) t.cells[2 * 30 + x] = kCellOccupied;
  t.start = {2, 2};
  return t;
}

TEST(LidarTest, RayMarksAThinWallAndStopsAtTheFreeCellBehindIt) {
  const GroundTruth truth = Strip(3);
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  ApplyLidarScan(truth, truth.start, LidarConfig{}, belief.data());
  for (int x = 5; x < 8; ++x) EXPECT_EQ(belief[2 * 30 + x], kCellOccupied) << x;
  for (int x = 8; x < 30; ++x) EXPECT_EQ(belief[2 * 30 + x], kCellUnknown) << x;
  for (int x = 0; x < 5; ++x) EXPECT_EQ(belief[2 * 30 + x], kCellFree) << x;
}

TEST(LidarTest, RayMarksAtMostNineWallCells) {
  const GroundTruth truth = Strip(12);
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  ApplyLidarScan(truth, truth.start, LidarConfig{}, belief.data());
  for (int x = 5; x < 14; ++x) EXPECT_EQ(belief[2 * 30 + x], kCellOccupied) << x;
  EXPECT_EQ(belief[2 * 30 + 14], kCellUnknown);
}

TEST(LidarTest, EndCellIsNeverMarked) {
  const GroundTruth truth = Strip(0);
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  LidarConfig config;
  config.range = 5;
  ApplyLidarScan(truth, truth.start, config, belief.data());
  for (int x = 0; x < 7; ++x) EXPECT_EQ(belief[2 * 30 + x], kCellFree) << x;
  EXPECT_EQ(belief[2 * 30 + 7], kCellUnknown);
}

TEST(LidarTest, ReportsExactlyTheCellsItChanged) {
  const GroundTruth truth = Strip(3);
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  const std::vector<uint8_t> before = belief;
  const ScanResult scan = ApplyLidarScan(truth, truth.start, LidarConfig{}, belief.data());
  int free = 0;
  int occupied = 0;
  Window changed;
  for (int y = 0; y < truth.height; ++y) {
    for (int x = 0; x < truth.width; ++x) {
      const size_t i = size_t(y) * truth.width + x;
      if (belief[i] == before[i]) continue;
      changed.Include({x, y});
      free += belief[i] == kCellFree;
      occupied += belief[i] == kCellOccupied;
    }
  }
  EXPECT_EQ(scan.changed, changed);
  EXPECT_EQ(scan.newly_free, free);
  EXPECT_EQ(scan.newly_occupied, occupied);
  // A second scan from the same place changes nothing.
  const ScanResult again = ApplyLidarScan(truth, truth.start, LidarConfig{}, belief.data());
  EXPECT_TRUE(again.changed.empty());
  EXPECT_EQ(again.newly_free + again.newly_occupied, 0);
}

}  // namespace
}  // namespace ariadne::sim
