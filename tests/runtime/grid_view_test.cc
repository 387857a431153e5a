#include "ariadne/grid_view.h"

#include <gtest/gtest.h>

#include "ariadne/line_of_sight.h"

namespace ariadne {
namespace {

TEST(CellClassifierTest, PublishedEncodingHasThreeClasses) {
  const CellClassifier classify(GridView{.encoding = CellEncoding::kPublished});
  EXPECT_EQ(classify(255), kCellFree);
  EXPECT_EQ(classify(127), kCellUnknown);
  EXPECT_EQ(classify(1), kCellOccupied);
  // Anything else is treated as an obstacle: never planned through.
  EXPECT_EQ(classify(0), kCellOccupied);
  EXPECT_EQ(classify(200), kCellOccupied);
}

TEST(CellClassifierTest, RosOccupancyUsesThreshold) {
  GridView view{.encoding = CellEncoding::kRosOccupancy, .occupied_threshold = 65};
  const CellClassifier classify(view);
  EXPECT_EQ(classify(uint8_t(int8_t(-1))), kCellUnknown);
  EXPECT_EQ(classify(0), kCellFree);
  EXPECT_EQ(classify(64), kCellFree);
  EXPECT_EQ(classify(65), kCellOccupied);
  EXPECT_EQ(classify(100), kCellOccupied);
  EXPECT_EQ(classify(101), kCellUnknown);
}

TEST(LineOfSightTest, EndCellIsNotCheckedStartCellIs) {
  // 5 x 1 strip: free free free occupied free.
  uint8_t cells[5] = {kCellFree, kCellFree, kCellFree, kCellOccupied, kCellFree};
  const GridView view{cells, 5, 1, 5};
  EXPECT_TRUE(LineOfSightClear(view, {0, 0}, {3, 0}));
  EXPECT_FALSE(LineOfSightClear(view, {0, 0}, {4, 0}));
  EXPECT_FALSE(LineOfSightClear(view, {3, 0}, {0, 0}));
  EXPECT_TRUE(LineOfSightClear(view, {3, 0}, {3, 0}));
}

TEST(LineOfSightTest, UnknownBlocks) {
  uint8_t cells[4] = {kCellFree, kCellUnknown, kCellFree, kCellFree};
  const GridView view{cells, 4, 1, 4};
  EXPECT_FALSE(LineOfSightClear(view, {0, 0}, {2, 0}));
  EXPECT_TRUE(LineOfSightClear(view, {2, 0}, {3, 0}));
}

TEST(LineOfSightTest, WalkIsFourConnected) {
  // A diagonal step is two axis steps: a blocked cell beside the diagonal blocks.
  uint8_t cells[4] = {kCellFree, kCellOccupied, kCellFree, kCellFree};
  const GridView view{cells, 2, 2, 2};
  // From (0,0) to (1,1): error = 0 so the walk goes to (0,1) first, which is free.
  EXPECT_TRUE(LineOfSightClear(view, {0, 0}, {1, 1}));
  cells[2] = kCellOccupied;
  EXPECT_FALSE(LineOfSightClear(view, {0, 0}, {1, 1}));
}

}  // namespace
}  // namespace ariadne
