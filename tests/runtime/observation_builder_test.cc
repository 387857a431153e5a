#include "ariadne/observation_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "ariadne/line_of_sight.h"
#include "ariadne/planning/line_walk.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_generator.h"
#include "tests/runtime/observation_test_support.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

// A 16 x 16 map, down-sampled by 4 to 4 x 4, with a 4 x 4 lattice at
// x, y in {0, 5, 10, 15}.
ObservationConfig SmallConfig() {
  ObservationConfig c;
  c.map_width = 16;
  c.map_height = 16;
  c.lattice_cols = 4;
  c.lattice_rows = 4;
  c.k = 5;
  c.max_nodes = 17;
  c.utility_range = 12;
  c.utility_update_range = 12;
  c.utility_update_radius = 40;
  return c;
}

// Left half (x < 8) free, the rest unknown.
std::vector<uint8_t> HalfKnownGrid() {
  std::vector<uint8_t> cells(16 * 16, kCellUnknown);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 8; ++x) cells[y * 16 + x] = kCellFree;
  }
  return cells;
}

GridView View(const std::vector<uint8_t>& cells) { return {cells.data(), 16, 16, 16}; }

TEST(ObservationBuilderTest, FrontiersNodesAndUtilitiesOnAHandMadeMap) {
  ObservationBuilder builder;
  ASSERT_TRUE(builder.Init(SmallConfig()).ok());
  const auto cells = HalfKnownGrid();
  ASSERT_TRUE(builder.Reset(View(cells), {2, 2}).ok());

  // Down-sampled column 1 is free next to unknown column 2: 2 or 3 unknown
  // neighbours each, so all four of its cells are frontiers.
  const std::vector<Point> frontiers(builder.frontiers().begin(), builder.frontiers().end());
  EXPECT_EQ(frontiers, (std::vector<Point>{{4, 0}, {4, 4}, {4, 8}, {4, 12}}));

  // Node 0 is the start, then the free lattice points by x, then y.
  const std::vector<Point> nodes(builder.node_coords().begin(), builder.node_coords().end());
  EXPECT_EQ(nodes, (std::vector<Point>{{2, 2}, {0, 0}, {0, 5}, {0, 10}, {0, 15}, {5, 0}, {5, 5},
                                       {5, 10}, {5, 15}}));
  // (5, 5) sees all four frontiers within 12 cells; (0, 15) all but (4, 0).
  EXPECT_EQ(builder.utilities()[6], 4);
  EXPECT_EQ(builder.utilities()[4], 3);
  EXPECT_EQ(builder.guidepost()[0], 1);
  EXPECT_EQ(builder.guidepost()[6], 0);

  // Each list starts with the node itself and is sorted by distance.
  for (int i = 0; i < builder.node_count(); ++i) {
    const auto list = builder.neighbors(i);
    ASSERT_FALSE(list.empty());
    EXPECT_EQ(list[0], i);
    for (size_t j = 1; j < list.size(); ++j) {
      EXPECT_LE(SquaredDistance(nodes[i], nodes[list[j - 1]]),
                SquaredDistance(nodes[i], nodes[list[j]]));
    }
  }
  std::vector<float> features(builder.node_count() * kNodeFeatureDim);
  ASSERT_TRUE(builder.FillNodeFeatures(features).ok());
  EXPECT_FLOAT_EQ(features[6 * 4 + 0], 5.0f / 640.0f);
  EXPECT_FLOAT_EQ(features[6 * 4 + 2], 4.0f / 50.0f);
  EXPECT_FLOAT_EQ(features[0 * 4 + 3], 1.0f);
}

TEST(ObservationBuilderTest, StepVisitsNodeAndAddsNewlyFreeLatticePoints) {
  ObservationBuilder builder;
  ASSERT_TRUE(builder.Init(SmallConfig()).ok());
  auto cells = HalfKnownGrid();
  ASSERT_TRUE(builder.Reset(View(cells), {2, 2}).ok());
  // Reveal x in [8, 11]: lattice column x = 10 becomes free.
  for (int y = 0; y < 16; ++y) {
    for (int x = 8; x < 12; ++x) cells[y * 16 + x] = kCellFree;
  }
  ASSERT_TRUE(builder.Step(View(cells), {5, 5}, {8, 0, 11, 15}).ok());
  EXPECT_EQ(builder.current_node(), 6);
  EXPECT_EQ(builder.utilities()[6], 0);
  EXPECT_EQ(builder.guidepost()[6], 1);
  ASSERT_EQ(builder.node_count(), 13);
  EXPECT_EQ(builder.node_coords()[9], (Point{10, 0}));
  EXPECT_EQ(builder.node_coords()[12], (Point{10, 15}));
  // The old frontier column is gone, a new one at down-sampled x = 2.
  EXPECT_EQ(builder.frontiers_removed(), 4);
  for (const Point f : builder.frontiers()) EXPECT_EQ(f.x, 8);
}

TEST(ObservationBuilderTest, RosOccupancyGridGivesTheSameObservation) {
  const auto cells = HalfKnownGrid();
  std::vector<uint8_t> ros(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    ros[i] = cells[i] == kCellFree ? 0 : cells[i] == kCellUnknown ? uint8_t(int8_t(-1)) : 100;
  }
  ObservationBuilder a;
  ObservationBuilder b;
  ASSERT_TRUE(a.Init(SmallConfig()).ok());
  ASSERT_TRUE(b.Init(SmallConfig()).ok());
  ASSERT_TRUE(a.Reset(View(cells), {2, 2}).ok());
  GridView ros_view = View(ros);
  ros_view.encoding = CellEncoding::kRosOccupancy;
  ASSERT_TRUE(b.Reset(ros_view, {2, 2}).ok());
  ASSERT_EQ(a.node_count(), b.node_count());
  EXPECT_TRUE(std::equal(a.utilities().begin(), a.utilities().end(), b.utilities().begin()));
  EXPECT_EQ(a.frontiers().size(), b.frontiers().size());
  for (int i = 0; i < a.node_count(); ++i) {
    EXPECT_TRUE(std::ranges::equal(a.neighbors(i), b.neighbors(i)));
  }
}

TEST(ObservationBuilderTest, StridedGridIsReadInPlace) {
  const auto cells = HalfKnownGrid();
  std::vector<uint8_t> padded(16 * 20, 0);
  for (int y = 0; y < 16; ++y) std::copy_n(&cells[y * 16], 16, &padded[y * 20]);
  ObservationBuilder a;
  ObservationBuilder b;
  ASSERT_TRUE(a.Init(SmallConfig()).ok());
  ASSERT_TRUE(b.Init(SmallConfig()).ok());
  ASSERT_TRUE(a.Reset(View(cells), {2, 2}).ok());
  ASSERT_TRUE(b.Reset({padded.data(), 16, 16, 20}, {2, 2}).ok());
  EXPECT_TRUE(std::ranges::equal(a.utilities(), b.utilities()));
  EXPECT_EQ(a.frontiers().size(), b.frontiers().size());
}

TEST(ObservationBuilderTest, RejectsBadInputWithAMessage) {
  ObservationBuilder builder;
  const auto cells = HalfKnownGrid();
  EXPECT_EQ(builder.Reset(View(cells), {2, 2}).code(), StatusCode::kFailedPrecondition);

  ObservationConfig bad = SmallConfig();
  bad.k = 0;
  const Status invalid = builder.Init(bad);
  EXPECT_EQ(invalid.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(invalid.message(), "k must be in [1, 255]");

  ASSERT_TRUE(builder.Init(SmallConfig()).ok());
  EXPECT_EQ(builder.Init(SmallConfig()).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(builder.Step(View(cells), {2, 2}, Window::Full(16, 16)).code(),
            StatusCode::kFailedPrecondition);

  GridView wrong_size = View(cells);
  wrong_size.width = 15;
  Status s = builder.Reset(wrong_size, {2, 2});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "grid size differs from the configured map size");

  GridView no_cells = View(cells);
  no_cells.cells = nullptr;
  EXPECT_EQ(builder.Reset(no_cells, {2, 2}).code(), StatusCode::kInvalidArgument);

  GridView narrow = View(cells);
  narrow.stride = 8;
  EXPECT_EQ(builder.Reset(narrow, {2, 2}).code(), StatusCode::kInvalidArgument);

  EXPECT_EQ(builder.Reset(View(cells), {16, 2}).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(builder.Reset(View(cells), {-1, 0}).code(), StatusCode::kOutOfRange);
  s = builder.Reset(View(cells), {12, 2});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "start position is not a free cell of the grid");

  ASSERT_TRUE(builder.Reset(View(cells), {2, 2}).ok());
  s = builder.Step(View(cells), {3, 3}, Window::Full(16, 16));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "robot position is not a node of the graph");

  std::vector<float> too_small(3);
  EXPECT_EQ(builder.FillNodeFeatures(too_small).code(), StatusCode::kCapacityExceeded);
}

TEST(ObservationBuilderTest, GraphOverCapacityIsAnErrorAndChangesNothing) {
  ObservationConfig config = SmallConfig();
  config.max_nodes = 8;
  ObservationBuilder builder;
  ASSERT_TRUE(builder.Init(config).ok());
  auto cells = HalfKnownGrid();
  // 1 start + 8 free lattice points do not fit in 8.
  EXPECT_EQ(builder.Reset(View(cells), {2, 2}).code(), StatusCode::kCapacityExceeded);

  config.max_nodes = 9;
  ObservationBuilder fits;
  ASSERT_TRUE(fits.Init(config).ok());
  ASSERT_TRUE(fits.Reset(View(cells), {2, 2}).ok());
  const std::vector<int32_t> utilities(fits.utilities().begin(), fits.utilities().end());
  for (int y = 0; y < 16; ++y) {
    for (int x = 8; x < 12; ++x) cells[y * 16 + x] = kCellFree;
  }
  const Status s = fits.Step(View(cells), {5, 5}, Window::Full(16, 16));
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded);
  EXPECT_STREQ(s.message(), "viewpoint graph would exceed max_nodes");
  EXPECT_EQ(fits.node_count(), 9);
  EXPECT_EQ(fits.current_node(), 0);
  EXPECT_TRUE(std::ranges::equal(fits.utilities(), utilities));
}

TEST(ObservationBuilderTest, CallerArenaIsUsedAndMustBeLargeEnough) {
  const ObservationConfig config = SmallConfig();
  const size_t need = ObservationBuilder::RequiredArenaBytes(config);
  ASSERT_GT(need, 0u);
  std::vector<std::byte> arena(need);
  ObservationBuilder small;
  EXPECT_EQ(small.Init(config, {arena.data(), need / 2}).code(), StatusCode::kCapacityExceeded);
  ObservationBuilder builder;
  ASSERT_TRUE(builder.Init(config, arena).ok());
  EXPECT_LE(builder.arena_used_bytes(), need);
  const auto cells = HalfKnownGrid();
  ASSERT_TRUE(builder.Reset(View(cells), {2, 2}).ok());
  const auto* first = reinterpret_cast<const std::byte*>(builder.node_coords().data());
  EXPECT_GE(first, arena.data());
  EXPECT_LT(first, arena.data() + arena.size());
}

TEST(ObservationBuilderTest, PublishedArenaSize) {
  // The published setting needed 622,784 bytes when this was written; fail
  // if that grows by more than 3 % without a reason.
  const size_t bytes = ObservationBuilder::RequiredArenaBytes(ObservationConfig{});
  EXPECT_GT(bytes, 100'000u);
  EXPECT_LT(bytes, 641'500u);
}

TEST(ObservationBuilderTest, ObservedFrontiersListsWhatTheUtilityCounts) {
  const testing::StalePocket scene;
  ObservationBuilder builder;
  ASSERT_TRUE(builder.Init(scene.Config()).ok());
  ASSERT_TRUE(builder.Reset(scene.pocket.view(), scene.start).ok());
  const auto frontiers = builder.frontiers();
  ASSERT_FALSE(frontiers.empty());
  std::vector<int32_t> list(builder.max_observed_frontiers());
  int observers = 0;
  for (int i = 0; i < builder.node_count(); ++i) {
    // After Reset every count is fresh: the list is exactly the utility.
    const int count = builder.ObservedFrontiers(i, list);
    ASSERT_EQ(count, builder.utilities()[i]) << "node " << i;
    observers += count > 0;
    std::vector<int32_t> sorted(list.begin(), list.begin() + count);
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
    for (const int32_t f : sorted) {
      ASSERT_GE(f, 0);
      ASSERT_LT(f, int(frontiers.size()));
      EXPECT_LT(SquaredDistance(frontiers[f], builder.node_coords()[i]), 20 * 20);
      EXPECT_TRUE(LineOfSightClear(scene.pocket.view(), builder.node_coords()[i], frontiers[f]));
    }
    // A short buffer gets the first entries; the count is the same.
    int32_t first = -1;
    EXPECT_EQ(builder.ObservedFrontiers(i, {&first, 1}), count);
    if (count > 0) {
      EXPECT_EQ(first, list[0]);
    }
  }
  EXPECT_GT(observers, 3);

  // The pocket is revealed while the robot stays far away: its frontiers are
  // gone, the utilities around it are stale, and nothing is listed.
  const int next = builder.neighbors(0)[1];
  const Point robot = builder.node_coords()[next];
  ASSERT_TRUE(builder.Step(scene.revealed.view(), robot, scene.changed).ok());
  EXPECT_TRUE(builder.frontiers().empty());
  EXPECT_GT(builder.total_utility(), 0);
  for (int i = 0; i < builder.node_count(); ++i) {
    EXPECT_EQ(builder.ObservedFrontiers(i, list), 0) << "node " << i;
  }
}

TEST(ObservationBuilderTest, CopyIsIndistinguishableAndIndependent) {
  const testing::StalePocket scene;
  const ObservationConfig config = scene.Config();
  ObservationBuilder original;
  ASSERT_TRUE(original.Init(config).ok());
  ASSERT_TRUE(original.Reset(scene.pocket.view(), scene.start).ok());
  const Point first = original.node_coords()[original.neighbors(0)[1]];
  ASSERT_TRUE(original.Step(scene.pocket.view(), first, Window::Full(320, 48)).ok());

  // A caller's arena one byte off alignment: the copy's buffers start at
  // another offset into its block than the original's, at the same offsets
  // from the aligned base.
  std::vector<std::byte> arena(ObservationBuilder::RequiredArenaBytes(config) + 1);
  ObservationBuilder copy;
  ASSERT_TRUE(copy.Init(config, {arena.data() + 1, arena.size() - 1}).ok());
  ASSERT_TRUE(copy.CopyFrom(original).ok());
  EXPECT_TRUE(testing::SameObservation(copy, original));
  const auto* coords = reinterpret_cast<const std::byte*>(copy.node_coords().data());
  EXPECT_GE(coords, arena.data());
  EXPECT_LT(coords, arena.data() + arena.size());

  // The same steps give the same observations.
  ObservationBuilder snapshot;
  ASSERT_TRUE(snapshot.Init(config).ok());
  ASSERT_TRUE(snapshot.CopyFrom(original).ok());
  const Point second = original.node_coords()[original.neighbors(original.current_node())[1]];
  ASSERT_TRUE(original.Step(scene.revealed.view(), second, scene.changed).ok());
  ASSERT_TRUE(copy.Step(scene.revealed.view(), second, scene.changed).ok());
  EXPECT_TRUE(testing::SameObservation(copy, original));
  // Stepping the original and the copy left the snapshot as it was.
  EXPECT_FALSE(testing::SameObservation(snapshot, original));
  ObservationBuilder replay;
  ASSERT_TRUE(replay.Init(config).ok());
  ASSERT_TRUE(replay.Reset(scene.pocket.view(), scene.start).ok());
  ASSERT_TRUE(replay.Step(scene.pocket.view(), first, Window::Full(320, 48)).ok());
  EXPECT_TRUE(testing::SameObservation(snapshot, replay));
  // A copy of a fresh episode goes on like it.
  ASSERT_TRUE(replay.Reset(scene.pocket.view(), scene.start).ok());
  ASSERT_TRUE(copy.CopyFrom(replay).ok());
  EXPECT_TRUE(testing::SameObservation(copy, replay));
  ASSERT_TRUE(copy.CopyFrom(copy).ok());
  EXPECT_TRUE(testing::SameObservation(copy, replay));
}

TEST(ObservationBuilderTest, CopyNeedsTwoBuildersOfOneConfig) {
  const testing::StalePocket scene;
  ObservationBuilder source;
  ASSERT_TRUE(source.Init(scene.Config()).ok());
  ASSERT_TRUE(source.Reset(scene.pocket.view(), scene.start).ok());
  ObservationBuilder uninitialised;
  EXPECT_EQ(uninitialised.CopyFrom(source).code(), StatusCode::kFailedPrecondition);
  ObservationBuilder other;
  ObservationConfig config = scene.Config();
  config.coord_scale = 320.0f;  // The same arena layout, another config.
  ASSERT_TRUE(other.Init(config).ok());
  const Status s = other.CopyFrom(source);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "ObservationBuilder::CopyFrom: the builders' configs differ");
  EXPECT_EQ(other.node_count(), 0);
  EXPECT_EQ(source.CopyFrom(uninitialised).code(), StatusCode::kInvalidArgument);
}

// The nodes of a free `width` x `height` map with a viewpoint every 20 cells,
// the start at (1, 1).
std::vector<Point> SpacedNodes(int width, int height) {
  const ObservationConfig config = SmallConfig().WithSpacedLattice(width, height, 20);
  EXPECT_TRUE(config.Validate().ok()) << config.Validate().message();
  ObservationBuilder builder;
  EXPECT_TRUE(builder.Init(config).ok());
  const std::vector<uint8_t> cells(size_t(width) * height, kCellFree);
  EXPECT_TRUE(builder.Reset({cells.data(), width, height, width}, {1, 1}).ok());
  return {builder.node_coords().begin(), builder.node_coords().end()};
}

// A viewpoint at every multiple of the spacing, and a larger map keeps every
// point of a smaller one, unlike the published lattice, which spreads a fixed
// count over the map.
TEST(ObservationBuilderTest, ASpacedLatticeKeepsItsPointsOnALargerMap) {
  const std::vector<Point> small = SpacedNodes(100, 60);
  ASSERT_EQ(small.size(), size_t(5 * 3 + 1));  // x in {0, ..., 80}, y in {0, 20, 40}, the start.
  for (size_t i = 1; i < small.size(); ++i) {
    EXPECT_EQ(small[i].x % 20, 0);
    EXPECT_EQ(small[i].y % 20, 0);
  }
  const std::vector<Point> large = SpacedNodes(141, 60);
  EXPECT_EQ(large.size(), size_t(8 * 3 + 1));  // x up to 140.
  for (const Point p : small) {
    EXPECT_NE(std::find(large.begin(), large.end(), p), large.end()) << p.x << ", " << p.y;
  }
}

// The features of `cells` (width x height, free or occupied) from `start`,
// with coordinates relative to the robot.
std::vector<float> RelativeFeatures(const std::vector<uint8_t>& cells, int width, int height,
                                    Point start) {
  ObservationConfig config = SmallConfig().WithSpacedLattice(width, height, 20);
  config.robot_relative_coords = true;
  ObservationBuilder builder;
  EXPECT_TRUE(builder.Init(config).ok());
  EXPECT_TRUE(builder.Reset({cells.data(), width, height, width}, start).ok());
  std::vector<float> features(size_t(builder.node_count()) * kNodeFeatureDim);
  EXPECT_TRUE(builder.FillNodeFeatures(features).ok());
  return features;
}

// The same room gives the same features wherever it is in the map, as long as
// the spacing's lattice falls on it alike.
TEST(ObservationBuilderTest, RobotRelativeCoordinatesDoNotDependOnWhereTheRoomIs) {
  const std::vector<uint8_t> room(100 * 60, kCellFree);
  std::vector<uint8_t> floor(200 * 140, kCellOccupied);
  for (int y = 40; y < 100; ++y) {
    for (int x = 40; x < 140; ++x) floor[size_t(y) * 200 + x] = kCellFree;
  }
  const std::vector<float> near_corner = RelativeFeatures(room, 100, 60, {1, 1});
  const std::vector<float> inside = RelativeFeatures(floor, 200, 140, {41, 41});
  ASSERT_EQ(near_corner.size(), size_t(16 * kNodeFeatureDim));
  EXPECT_EQ(near_corner, inside);
  // The robot is the origin.
  EXPECT_EQ(near_corner[0], 0.0f);
  EXPECT_EQ(near_corner[1], 0.0f);
}

// A free `width` x `height` rectangle at the corner of a grid of
// grid_width x grid_height cells, unknown around it.
std::vector<uint8_t> KnownCorner(int width, int height, int grid_width, int grid_height) {
  std::vector<uint8_t> cells(size_t(grid_width) * grid_height, kCellUnknown);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) cells[size_t(y) * grid_width + x] = kCellFree;
  }
  return cells;
}

void ExpectSameObservation(const ObservationBuilder& a, const ObservationBuilder& b) {
  ASSERT_EQ(a.node_count(), b.node_count());
  EXPECT_TRUE(std::equal(a.node_coords().begin(), a.node_coords().end(), b.node_coords().begin()));
  EXPECT_TRUE(std::equal(a.utilities().begin(), a.utilities().end(), b.utilities().begin()));
  EXPECT_TRUE(std::equal(a.frontiers().begin(), a.frontiers().end(), b.frontiers().begin(),
                         b.frontiers().end()));
  for (int i = 0; i < a.node_count(); ++i) {
    EXPECT_TRUE(std::equal(a.neighbors(i).begin(), a.neighbors(i).end(), b.neighbors(i).begin(),
                           b.neighbors(i).end()))
        << "node " << i;
  }
}

// With a spaced lattice a grid smaller than the capacity is the capacity
// with the rest unknown: the same frontiers (its edge is not a wall), nodes,
// edges and utilities. The known part's width, 118, ends inside a block of
// the down-sampling.
TEST(ObservationBuilderTest, AGridBelowTheCapacityIsTheCapacityWithTheRestUnknown) {
  ObservationConfig config = SmallConfig().WithSpacedLattice(200, 100, 20);
  config.utility_range = config.utility_update_range = 40;  // Nodes 20 apart see the edge.
  config.utility_update_radius = 400;
  const std::vector<uint8_t> small = KnownCorner(118, 60, 118, 60);
  const std::vector<uint8_t> whole = KnownCorner(118, 60, 200, 100);
  ObservationBuilder a, b;
  ASSERT_TRUE(a.Init(config).ok());
  ASSERT_TRUE(b.Init(config).ok());
  ASSERT_TRUE(a.Reset({small.data(), 118, 60, 118}, {1, 1}).ok());
  ASSERT_TRUE(b.Reset({whole.data(), 200, 100, 200}, {1, 1}).ok());
  EXPECT_GT(a.frontiers().size(), 0u);
  EXPECT_GT(a.total_utility(), 0);
  ExpectSameObservation(a, b);

  // The grid grows (a robot's map does): its new cells count as changed.
  const std::vector<uint8_t> grown = KnownCorner(160, 80, 160, 80);
  const std::vector<uint8_t> grown_whole = KnownCorner(160, 80, 200, 100);
  ASSERT_TRUE(a.Step({grown.data(), 160, 80, 160}, {0, 0}, Window::Empty()).ok());
  ASSERT_TRUE(b.Step({grown_whole.data(), 200, 100, 200}, {0, 0}, {0, 0, 159, 79}).ok());
  ExpectSameObservation(a, b);
  EXPECT_EQ(a.node_count(), 8 * 4 + 1);  // x in {0, ..., 140}, y in {0, ..., 60}, the start.

  // Past the capacity, or smaller than before: refused, nothing changed.
  const std::vector<uint8_t> past(201 * 100, kCellFree);
  const Status too_large = a.Step({past.data(), 201, 100, 201}, {0, 0}, Window::Empty());
  EXPECT_EQ(too_large.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(too_large.message(),
               "grid larger than the capacity (map_width x map_height) the builder was "
               "initialised with");
  const Status shrunk = a.Step({small.data(), 118, 60, 118}, {0, 0}, Window::Empty());
  EXPECT_EQ(shrunk.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(shrunk.message(), "grid is smaller than at the last Reset() or Step()");
  EXPECT_EQ(a.node_count(), 8 * 4 + 1);
}

// The neighbour lists, found through lattice rings, are the k nearest nodes
// over all of them (ties to the lower index) that the node sees, as a brute
// force finds them: on the published lattice, and on a spaced one at 4x the
// area with the start off the lattice.
TEST(ObservationBuilderTest, NeighbourListsAreTheBruteForceNearestInSight) {
  for (const bool spaced : {false, true}) {
    SCOPED_TRACE(spaced ? "spaced lattice, 1280 x 960" : "published lattice");
    const int width = spaced ? 1280 : 640, height = spaced ? 960 : 480;
    const sim::GroundTruth truth =
        sim::GenerateDungeonMap({width, height, sim::MapLevel::kComplex, 4});
    const ObservationConfig config =
        spaced ? ObservationConfig{}.WithSpacedLattice(width, height, 20) : ObservationConfig{};
    ObservationBuilder builder;
    ASSERT_TRUE(builder.Init(config).ok());
    ASSERT_TRUE(builder.Reset(truth.view(), truth.start).ok());  // All known: every free point.
    const int n = builder.node_count();
    ASSERT_GT(n, 200);
    const auto coords = builder.node_coords();
    const CellClassifier classify(truth.view());
    for (int i = 0; i < n; ++i) {
      std::vector<std::pair<int64_t, int>> all;
      for (int j = 0; j < n; ++j) all.push_back({SquaredDistance(coords[i], coords[j]), j});
      std::sort(all.begin(), all.end());
      std::vector<int32_t> expected;
      for (int r = 0; r < std::min(config.k, n); ++r) {
        const int j = all[size_t(r)].second;
        if (j == i || !planning::LineBlocked(truth.view(), classify, coords[i], coords[j])) {
          expected.push_back(j);
        }
      }
      const auto list = builder.neighbors(i);
      ASSERT_EQ(std::vector<int32_t>(list.begin(), list.end()), expected) << "node " << i;
    }
  }
}

// The frontier list is edited step by step (removed and added cells merged
// in); it must stay the list a fresh build finds on the same belief, for
// frontiers depend on the belief alone.
TEST(ObservationBuilderTest, TheEditedFrontierListIsTheOneAFreshBuildFinds) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 6});
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, {}).ok());
  for (int step = 0; step < 30 && !episode.done(); ++step) {
    const ObservationBuilder& obs = episode.observation();
    const auto list = obs.neighbors(obs.current_node());
    ASSERT_GT(list.size(), 1u);
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(list[1 + step % (list.size() - 1)], &result).ok());
    ObservationBuilder fresh;
    ASSERT_TRUE(fresh.Init(ObservationConfig{}).ok());
    ASSERT_TRUE(fresh.Reset(episode.belief(), episode.robot()).ok());
    const auto edited = episode.observation().frontiers();
    ASSERT_TRUE(std::equal(edited.begin(), edited.end(), fresh.frontiers().begin(),
                           fresh.frontiers().end()))
        << "step " << step << ": " << edited.size() << " against " << fresh.frontiers().size();
  }
}

TEST(ObservationBuilderTest, ASpacedLatticeMustMatchItsCounts) {
  ObservationConfig config = SmallConfig().WithSpacedLattice(100, 60, 20);
  config.lattice_cols = 4;
  const Status s = config.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(),
               "lattice_cols and lattice_rows must be (map side - 1) / lattice_spacing + 1 with "
               "lattice_spacing > 0");
  EXPECT_FALSE(SmallConfig().WithSpacedLattice(100, 60, -3).Validate().ok());
}

// A lattice with more points than the largest capacity is refused by name,
// not cut to a capacity that the map's graph would outgrow.
TEST(ObservationBuilderTest, ALatticePastTheLargestCapacityIsRefusedByName) {
  // 1023 x 1023 points and the start fit in 2^20 nodes; 1025 x 1025 do not.
  const ObservationConfig fits = ObservationConfig{}.WithSpacedLattice(20460, 20460, 20);
  EXPECT_EQ(fits.max_nodes, 1023 * 1023 + 1);
  EXPECT_TRUE(fits.Validate().ok()) << fits.Validate().message();
  const ObservationConfig past = ObservationConfig{}.WithSpacedLattice(20481, 20481, 20);
  EXPECT_EQ(past.max_nodes, 1025 * 1025 + 1);
  const Status s = past.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("lattice_spacing"), std::string::npos) << s.message();
  ObservationConfig sized;
  EXPECT_FALSE(
      ObservationConfig{}.WithSpacedLattice(640, 480, 20).ForMapOfSize(20481, 20481, &sized).ok());
}

}  // namespace
}  // namespace ariadne
