// ros/map_adapter.h: grids of other resolutions, sizes and origins brought to
// the model's cells and window; a growing map; bad messages.
#include "ros/map_adapter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "ariadne/cell_values.h"

namespace ariadne::ros {
namespace {

// A 10 m lidar on a model trained with 80-cell range: 0.125 m cells, in a
// 64 x 48 cell window (8 m x 6 m).
MapAdapterConfig Config() {
  return {
      .sensor_range_m = 10.0, .model_sensor_range = 80, .window_width = 64, .window_height = 48};
}

// An OccupancyGrid message: all unknown until cells are set.
struct Grid {
  int width, height;
  double resolution, origin_x, origin_y;
  std::vector<int8_t> data;

  Grid(int w, int h, double res, double ox, double oy)
      : width(w), height(h), resolution(res), origin_x(ox), origin_y(oy), data(size_t(w) * h, -1) {}
  // Cells whose centre lies in the map-frame rectangle [x0, x1) x [y0, y1).
  Grid& Fill(double x0, double y0, double x1, double y1, int8_t v) {
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const double cx = origin_x + (x + 0.5) * resolution;
        const double cy = origin_y + (y + 0.5) * resolution;
        if (cx >= x0 && cx < x1 && cy >= y0 && cy < y1) data[size_t(y) * width + x] = v;
      }
    }
    return *this;
  }
  OccupancyGridView view() const {
    return {data.data(), data.size(), width, height, resolution, origin_x, origin_y, 0.0};
  }
};

uint8_t At(const MapAdapter& a, double x, double y) {
  Point c;
  EXPECT_TRUE(a.ToCell(x, y, &c)) << x << ", " << y;
  const GridView v = a.view();
  return v.cells[size_t(c.y) * v.stride + c.x];
}

// A 4 m x 2 m free room with a wall along its top, around (1, 1) in the map frame.
Grid Room(double resolution, double origin_x = -3.0, double origin_y = -2.0, int w = 0, int h = 0) {
  if (w == 0) w = int(std::lround(8.0 / resolution));
  if (h == 0) h = int(std::lround(6.0 / resolution));
  Grid g(w, h, resolution, origin_x, origin_y);
  g.Fill(-1.0, 0.0, 3.0, 2.0, 0).Fill(-1.0, 2.0, 3.0, 2.25, 100);
  return g;
}

TEST(MapAdapterTest, CellsOfTheModelsScaleCentredOnTheKnownArea) {
  MapAdapter a;
  ASSERT_TRUE(a.Init(Config()).ok());
  EXPECT_DOUBLE_EQ(a.cell_size(), 0.125);
  // A 14 m x 10 m grid, larger than the 8 m x 6 m window both ways.
  const Grid g = Room(0.125, -6.0, -4.0, 112, 80);
  Window changed;
  ASSERT_TRUE(a.Update(g.view(), &changed).ok());
  EXPECT_TRUE(a.placed());
  // The known area (x -1..3, y 0..2.25) is centred: its middle is the window's.
  Point centre;
  ASSERT_TRUE(a.ToCell(1.0, 1.125, &centre));
  EXPECT_EQ(centre.x, 32);
  EXPECT_EQ(centre.y, 24);
  EXPECT_EQ(At(a, 0.5, 1.0), kCellFree);
  EXPECT_EQ(At(a, 0.5, 2.1), kCellOccupied);
  EXPECT_EQ(At(a, 0.5, 2.6), kCellUnknown);
  EXPECT_EQ(At(a, -1.2, 1.0), kCellUnknown);
  // Same scale: one window cell per grid cell, so the free cells match.
  int free = 0;
  const GridView v = a.view();
  for (int i = 0; i < v.width * v.height; ++i) free += v.cells[i] == kCellFree;
  EXPECT_EQ(free, 32 * 16);
  // Metres out are cell centres.
  double x, y;
  a.ToMetres(centre, &x, &y);
  EXPECT_NEAR(x, 1.0625, 1e-9);
  EXPECT_NEAR(y, 1.1875, 1e-9);
  EXPECT_FALSE(changed.empty());
}

// A grid that fits the window is centred on it, whatever is known: one of
// the window's size and scale maps cell for cell (as the closed-loop ROS test
// relies on).
TEST(MapAdapterTest, AGridThatFitsTheWindowIsCentredOnIt) {
  MapAdapter a;
  ASSERT_TRUE(a.Init(Config()).ok());
  Grid g(64, 48, 0.125, 10.0, 20.0);
  g.Fill(10.0, 20.0, 11.0, 21.0, 0);  // Known only in one corner.
  g.data[size_t(5) * 64 + 3] = 100;
  Window changed;
  ASSERT_TRUE(a.Update(g.view(), &changed).ok());
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      const int8_t v = g.data[size_t(y) * 64 + x];
      const uint8_t expected = v < 0 ? kCellUnknown : v >= 65 ? kCellOccupied : kCellFree;
      ASSERT_EQ(a.view().cells[size_t(y) * 64 + x], expected) << x << ", " << y;
    }
  }
  Point cell;
  ASSERT_TRUE(a.ToCell(10.0 + 3.5 * 0.125, 20.0 + 5.5 * 0.125, &cell));
  EXPECT_EQ(cell, (Point{3, 5}));
  // A smaller grid is centred too: 4 m x 2 m in the 8 m x 6 m window.
  MapAdapter b;
  ASSERT_TRUE(b.Init(Config()).ok());
  Grid small(32, 16, 0.125, 0.0, 0.0);
  small.Fill(0.0, 0.0, 0.5, 0.5, 0);
  ASSERT_TRUE(b.Update(small.view(), &changed).ok());
  ASSERT_TRUE(b.ToCell(0.01, 0.01, &cell));
  EXPECT_EQ(cell, (Point{16, 16}));
}

// With align_cells the centred grid's corner moves down to a whole multiple of
// it: a 30 x 20 grid in the 64 x 48 window is centred at (17, 14), aligned to
// 5 cells at (15, 10), so window cells 15, 20, ... are the grid's 0, 5, ...
TEST(MapAdapterTest, AnAlignedWindowPutsTheGridsCornerOnAMultipleOfTheAlignment) {
  for (const int align : {1, 5}) {
    MapAdapterConfig config = Config();
    config.align_cells = align;
    MapAdapter a;
    ASSERT_TRUE(a.Init(config).ok());
    Grid g(30, 20, 0.125, -1.0, 2.0);
    g.Fill(-1.0, 2.0, 0.0, 3.0, 0);
    Window changed;
    ASSERT_TRUE(a.Update(g.view(), &changed).ok());
    EXPECT_FALSE(a.outgrown());
    Point cell;
    ASSERT_TRUE(a.ToCell(-1.0 + 0.01, 2.0 + 0.01, &cell));
    EXPECT_EQ(cell, align == 1 ? (Point{17, 14}) : (Point{15, 10})) << "align " << align;
  }
}

// OccupancyGrid's resolution is a float32: 0.1 m arrives as 0.10000000149.
// A 640 x 480 grid of it still maps cell for cell onto a window of 0.1 m cells.
TEST(MapAdapterTest, AFloat32ResolutionStillMapsCellForCell) {
  MapAdapter a;
  ASSERT_TRUE(a.Init({.sensor_range_m = 8.0,
                      .model_sensor_range = 80,
                      .window_width = 640,
                      .window_height = 480})
                  .ok());
  Grid g(640, 480, double(0.1f), 0.0, 0.0);
  for (size_t i = 0; i < g.data.size(); ++i)
    g.data[i] = int8_t(i % 7 == 0 ? 100 : i % 3 == 0 ? -1 : 0);
  Window changed;
  ASSERT_TRUE(a.Update(g.view(), &changed).ok());
  for (size_t i = 0; i < g.data.size(); ++i) {
    const uint8_t expected = g.data[i] < 0      ? kCellUnknown
                             : g.data[i] == 100 ? kCellOccupied
                                                : kCellFree;
    ASSERT_EQ(a.view().cells[i], expected) << i % 640 << ", " << i / 640;
  }
}

TEST(MapAdapterTest, FinerAndCoarserGridsGiveTheSameRoom) {
  for (const double resolution : {0.025, 0.0625, 0.25}) {
    SCOPED_TRACE(resolution);
    MapAdapter a;
    ASSERT_TRUE(a.Init(Config()).ok());
    Window changed;
    ASSERT_TRUE(a.Update(Room(resolution).view(), &changed).ok());
    EXPECT_EQ(At(a, 0.5, 1.0), kCellFree);
    EXPECT_EQ(At(a, 2.9, 0.1), kCellFree);
    EXPECT_EQ(At(a, 0.5, 2.1), kCellOccupied);
    EXPECT_EQ(At(a, 0.5, 2.6), kCellUnknown);
  }
}

TEST(MapAdapterTest, OccupiedWinsAndFreeNeedsHalfTheCellKnownFree) {
  MapAdapter a;
  ASSERT_TRUE(a.Init(Config()).ok());
  // 0.0625 m cells: four per window cell. Window cells are placed from the
  // known area, here [0, 2) x [0, 2), so they start on grid cell edges.
  Grid g(32, 32, 0.0625, 0.0, 0.0);
  g.Fill(0.0, 0.0, 2.0, 2.0, 0);
  g.data[0] = 100;                              // One occupied quarter: occupied.
  g.data[2] = g.data[3] = -1;                   // Two unknown quarters: still free (half).
  g.data[4] = g.data[5] = g.data[32 + 4] = -1;  // Three unknown: unknown.
  Window changed;
  ASSERT_TRUE(a.Update(g.view(), &changed).ok());
  EXPECT_EQ(At(a, 0.01, 0.01), kCellOccupied);
  EXPECT_EQ(At(a, 0.13, 0.01), kCellFree);
  EXPECT_EQ(At(a, 0.26, 0.01), kCellUnknown);
  EXPECT_EQ(At(a, 0.38, 0.01), kCellFree);
}

TEST(MapAdapterTest, AGrowingMapKeepsTheWindowAndReportsWhatChanged) {
  MapAdapter a;
  ASSERT_TRUE(a.Init(Config()).ok());
  Window changed;
  ASSERT_TRUE(a.Update(Room(0.05).view(), &changed).ok());
  Point before;
  ASSERT_TRUE(a.ToCell(0.5, 1.0, &before));
  // The same room again: nothing changed.
  ASSERT_TRUE(a.Update(Room(0.05).view(), &changed).ok());
  EXPECT_TRUE(changed.empty());
  // SLAM grew the map to the left and down (new origin, larger grid) and
  // mapped a corridor there: the window stays, and only the corridor changed.
  Grid grown = Room(0.05, -4.0, -2.5, 180, 130);
  grown.Fill(-2.0, 0.5, -1.0, 1.0, 0);
  ASSERT_TRUE(a.Update(grown.view(), &changed).ok());
  Point after;
  ASSERT_TRUE(a.ToCell(0.5, 1.0, &after));
  EXPECT_EQ(after, before);
  EXPECT_EQ(At(a, 0.5, 1.0), kCellFree);
  EXPECT_EQ(At(a, -1.5, 0.75), kCellFree);
  Point corridor0, corridor1;
  ASSERT_TRUE(a.ToCell(-2.0, 0.5, &corridor0));
  ASSERT_TRUE(a.ToCell(-1.001, 0.999, &corridor1));
  EXPECT_EQ(changed.x0, corridor0.x);
  EXPECT_EQ(changed.y0, corridor0.y);
  EXPECT_EQ(changed.x1, corridor1.x);
  EXPECT_EQ(changed.y1, corridor1.y);
  EXPECT_FALSE(a.outgrown());
}

TEST(MapAdapterTest, AKnownAreaWiderThanTheWindowIsReported) {
  MapAdapter a;
  ASSERT_TRUE(a.Init(Config()).ok());
  Window changed;
  ASSERT_TRUE(a.Update(Room(0.1).view(), &changed).ok());
  Grid wide(200, 60, 0.1, -8.0, -2.0);
  wide.Fill(-8.0, 0.0, 12.0, 2.0, 0);  // 20 m wide; the window is 8 m.
  const Status s = a.Update(wide.view(), &changed);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.message();
  EXPECT_TRUE(a.outgrown());
  // What fits is still there, for the nearest-frontier fallback.
  EXPECT_EQ(At(a, 0.5, 1.0), kCellFree);
  a.Reset();
  EXPECT_FALSE(a.outgrown());
  EXPECT_FALSE(a.placed());
}

TEST(MapAdapterTest, BadMessagesChangeNothing) {
  MapAdapter a;
  ASSERT_TRUE(a.Init(Config()).ok());
  Window changed;
  ASSERT_TRUE(a.Update(Room(0.125).view(), &changed).ok());
  const GridView v = a.view();
  const std::vector<uint8_t> before(v.cells, v.cells + v.width * v.height);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Grid g = Room(0.125);
  std::vector<OccupancyGridView> bad(7, g.view());
  bad[0].data = nullptr;  // Empty.
  bad[1].width = 0;
  bad[2].size -= 1;  // Data shorter than width x height.
  bad[3].resolution = 0.0;
  bad[4].resolution = nan;
  bad[5].origin_x = nan;
  bad[6].origin_yaw = 0.5;  // Rotated.
  for (const OccupancyGridView& m : bad) {
    const Status s = a.Update(m, &changed);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.message();
    EXPECT_TRUE(changed.empty());
    EXPECT_EQ(std::vector<uint8_t>(v.cells, v.cells + v.width * v.height), before);
  }
  const Grid unknown(10, 10, 0.1, 0.0, 0.0);
  EXPECT_EQ(a.Update(unknown.view(), &changed).code(), StatusCode::kFailedPrecondition);
  Point cell;
  EXPECT_FALSE(a.ToCell(nan, 0.0, &cell));
  EXPECT_FALSE(a.ToCell(100.0, 0.0, &cell));
}

TEST(MapAdapterTest, InitChecksTheSetting) {
  MapAdapter a;
  Window changed;
  EXPECT_EQ(a.Update(Room(0.1).view(), &changed).code(), StatusCode::kFailedPrecondition);
  std::vector<MapAdapterConfig> bad(7, Config());
  bad[0].sensor_range_m = 0.0;
  bad[1].sensor_range_m = std::numeric_limits<double>::quiet_NaN();
  bad[2].model_sensor_range = 0;
  bad[3].window_width = 1;
  bad[4].occupied_threshold = 101;
  bad[5].align_cells = 0;
  bad[6].align_cells = 49;  // Past the window's shorter side.
  for (const MapAdapterConfig& c : bad) EXPECT_EQ(a.Init(c).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ariadne::ros
