// ros/exploration_core.h: the node's planning without ROS. Driven by the
// simulator through OccupancyGrids of another resolution and origin, it
// makes the same moves as sim::RunEpisode; an outgrown map plans with the
// nearest-frontier fallback; bad calls fail with a status.
#include "ros/exploration_core.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/cell_values.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"
#include "model_io/model_writer.h"

namespace ariadne::ros {
namespace {

// An untrained small policy over the published observation (k 20, 640 x 480).
class ExplorationCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    NetworkConfig network;
    network.embedding_dim = 16;
    network.heads = 2;
    network.encoder_layers = 1;
    network.feed_forward_dim = 32;
    std::string error;
    ASSERT_TRUE(model_io::BuildModelFile(network, ObservationConfig{}, 80,
                                         model_io::InitTensors(network, NetworkRole::kPolicy, 5),
                                         {}, model_io::Provenance{}, &bytes_, &error))
        << error;
    ASSERT_TRUE(model_.Load(bytes_).ok());
  }

  std::vector<uint8_t> bytes_;
  Model model_;
};

// The belief as a ROS grid: -1 / 0 / 100, `resolution` metres a cell, its
// corner at (origin_x, origin_y).
struct RosGrid {
  std::vector<int8_t> data;
  int width = 0, height = 0;
  double resolution = 0.0, origin_x = 0.0, origin_y = 0.0;
  OccupancyGridView view() const {
    return {data.data(), data.size(), width, height, resolution, origin_x, origin_y, 0.0};
  }
};

RosGrid ToRos(const GridView& belief, double resolution, double origin_x, double origin_y) {
  RosGrid g{{}, belief.width, belief.height, resolution, origin_x, origin_y};
  for (int y = 0; y < belief.height; ++y) {
    for (int x = 0; x < belief.width; ++x) {
      const uint8_t v = belief.cells[size_t(y) * belief.stride + x];
      g.data.push_back(v == kCellFree ? 0 : v == kCellOccupied ? 100 : int8_t(-1));
    }
  }
  return g;
}

// The node of `obs` at `cell`, or -1.
int NodeAt(const ObservationBuilder& obs, Point cell) {
  for (int i = 0; i < obs.node_count(); ++i) {
    if (obs.node_coords()[i] == cell) return i;
  }
  return -1;
}

TEST_F(ExplorationCoreTest, MakesTheSimulatorsMovesThroughRosGridsOfAnotherScaleAndOrigin) {
  sim::EpisodeConfig config;
  config.done_rule = sim::DoneRule::kTraining;
  config.max_steps = 400;
  // A 4 m lidar over 5 cm cells: the model's 80 cells. The map's corner off the origin.
  constexpr double kResolution = 0.05, kOriginX = -3.2, kOriginY = 1.7;
  for (const char* name : {"utility10", "ariadne"}) {
    SCOPED_TRACE(name);
    const sim::GroundTruth truth =
        sim::GenerateDungeonMap({.level = sim::MapLevel::kMedium, .seed = 21});
    // The reference: the planner in the simulator's own loop.
    sim::Episode reference;
    ASSERT_TRUE(reference.Reset(truth, config).ok());
    std::string error;
    auto planner = baselines::MakePlanner(name, &model_, config.observation.max_nodes,
                                          config.observation.k, 1, &error);
    ASSERT_NE(planner, nullptr) << error;
    sim::RunReport report;
    (void)sim::RunEpisode(reference, *planner, {}, nullptr, &report);
    ASSERT_GT(reference.steps(), 5);

    // The core, fed the same world as a robot would feed it.
    ExplorationCore core;
    ASSERT_TRUE(core.Init(model_, {.planner = name, .sensor_range_m = 4.0}, &error).ok()) << error;
    sim::Episode world;
    ASSERT_TRUE(world.Reset(truth, config).ok());
    std::vector<Point> path{world.robot()};
    bool done = false;
    for (int step = 0; step < config.max_steps && !done; ++step) {
      const RosGrid grid = ToRos(world.belief(), kResolution, kOriginX, kOriginY);
      ASSERT_TRUE(core.OnMap(grid.view()).ok());
      const double x = kOriginX + (world.robot().x + 0.5) * kResolution;
      const double y = kOriginY + (world.robot().y + 0.5) * kResolution;
      CorePlan plan;
      const Status s = core.Plan(x, y, /*reached=*/step > 0, &plan);
      ASSERT_TRUE(s.ok()) << s.message();
      if (plan.kind == CorePlanKind::kDone) {
        done = true;
        break;
      }
      EXPECT_FALSE(plan.fallback);
      // Metres out are the target cell's centre in the map frame.
      const Point cell{int(std::floor((plan.x - kOriginX) / kResolution)),
                       int(std::floor((plan.y - kOriginY) / kResolution))};
      ASSERT_EQ(cell, plan.cell);
      const int node = NodeAt(world.observation(), cell);
      ASSERT_GE(node, 0) << "target (" << cell.x << ", " << cell.y << ") is not a node";
      sim::StepResult result;
      ASSERT_TRUE(world.Step(node, &result, sim::MoveRule::kAlongClearLine).ok());
      path.push_back(world.robot());
    }
    EXPECT_TRUE(done);
    EXPECT_EQ(path, reference.trajectory());
    EXPECT_EQ(world.done(), reference.done());
  }
}

TEST_F(ExplorationCoreTest, AnOutgrownMapPlansOnTheWholeMapWithTheLargeMapPlanner) {
  ExplorationCore core;
  std::string error;
  ASSERT_TRUE(core.Init(model_, {.planner = "ariadne", .sensor_range_m = 8.0}, &error).ok());
  // 0.1 m cells: the window is 64 m x 48 m. A known corridor 100 m long and
  // 3 m wide (wide enough for a row of the node lattice).
  RosGrid grid{std::vector<int8_t>(size_t(1000) * 100, -1), 1000, 100, 0.1, 0.0, 0.0};
  for (int y = 35; y < 65; ++y) {
    for (int x = 0; x < 1000; ++x) grid.data[size_t(y) * 1000 + x] = 0;
  }
  const Status fed = core.OnMap(grid.view());
  EXPECT_EQ(fed.code(), StatusCode::kOutOfRange) << fed.message();
  CorePlan plan;
  const Status s = core.Plan(50.05, 5.05, false, &plan);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(plan.kind, CorePlanKind::kTarget) << plan.reason;
  EXPECT_TRUE(plan.fallback);
  EXPECT_TRUE(core.whole_map());
  EXPECT_STREQ(core.planner_name(), "utility25");
  // The whole corridor is in the observation: nodes along all of its 1000 cells.
  EXPECT_EQ(core.map().view().width, 2048);
  int last_x = 0;
  for (const Point p : core.observation().node_coords()) last_x = std::max(last_x, p.x);
  EXPECT_GT(last_x - core.observation().node_coords()[0].x, 450);
  // Utility 25's own choice on the same observation.
  const ObservationConfig& observation = core.observation().config();
  auto utility =
      baselines::MakePlanner("utility25", nullptr, observation.max_nodes, observation.k, 1, &error);
  ASSERT_NE(utility, nullptr) << error;
  int next = -1;
  ASSERT_TRUE(utility->Plan(core.map().view(), core.observation(), &next).ok());
  EXPECT_EQ(plan.cell, core.observation().node_coords()[next]);
}

// Past the whole-map capacity the core names the setting and never says done.
TEST_F(ExplorationCoreTest, PastTheWholeMapCapacityItNeverSaysDone) {
  ExplorationCore core;
  std::string error;
  ASSERT_TRUE(core.Init(model_,
                        {.planner = "nearest", .sensor_range_m = 8.0, .large_map_cells = 700},
                        &error)
                  .ok())
      << error;
  // A known corridor of 900 cells, wider than the 700-cell whole-map window:
  // once the robot has visited what the window holds (the map does not change
  // here), the core must not say done, for the corridor goes on past it.
  RosGrid grid{std::vector<int8_t>(size_t(900) * 100, -1), 900, 100, 0.1, 0.0, 0.0};
  for (int y = 35; y < 65; ++y) {
    for (int x = 0; x < 900; ++x) grid.data[size_t(y) * 900 + x] = 0;
  }
  const Status fed = core.OnMap(grid.view());
  EXPECT_EQ(fed.code(), StatusCode::kOutOfRange);
  EXPECT_NE(std::string(fed.message()).find("large_map_cells"), std::string::npos) << fed.message();
  CorePlan plan;
  for (int step = 0; step < 200; ++step) {
    const double x = plan.kind == CorePlanKind::kTarget ? plan.x : 45.05;
    const double y = plan.kind == CorePlanKind::kTarget ? plan.y : 5.05;
    const Status s = core.Plan(x, y, step > 0, &plan);
    if (!s.ok()) {
      EXPECT_NE(std::string(s.message()).find("large_map_cells"), std::string::npos) << s.message();
      return;
    }
    ASSERT_NE(plan.kind, CorePlanKind::kDone) << "done at step " << step << ": " << plan.reason;
  }
  FAIL() << "200 plans and never the capacity's status";
}

// The scale-free model (a spaced lattice, key-node input).
Model ScaleFreeModel(std::vector<uint8_t>* bytes) {
  NetworkConfig network;
  network.embedding_dim = 16;
  network.heads = 2;
  network.encoder_layers = 1;
  network.feed_forward_dim = 32;
  std::string error;
  EXPECT_TRUE(model_io::BuildModelFile(network, sim::ScaleFreeObservation(), 80,
                                       model_io::InitTensors(network, NetworkRole::kPolicy, 5), {},
                                       model_io::Provenance{}, bytes, &error))
      << error;
  Model model;
  EXPECT_TRUE(model.Load(*bytes).ok());
  return model;
}

// A known corridor `length` cells of 0.1 m long and 3 m wide, the rest unknown.
RosGrid Corridor(int length) {
  RosGrid grid{std::vector<int8_t>(size_t(length) * 100, -1), length, 100, 0.1, 0.0, 0.0};
  for (int y = 35; y < 65; ++y) {
    for (int x = 0; x < length; ++x) grid.data[size_t(y) * length + x] = 0;
  }
  return grid;
}

// The scale-free model has no window: on a corridor longer than 640 cells
// it plans itself, on the whole map, with no fallback and no window status.
TEST_F(ExplorationCoreTest, AScaleFreeModelPlansOnTheWholeMapWithoutAFallback) {
  std::vector<uint8_t> bytes;
  const Model model = ScaleFreeModel(&bytes);
  ExplorationCore core;
  std::string error;
  const Status init = core.Init(model, {.planner = "ariadne", .sensor_range_m = 8.0}, &error);
  ASSERT_TRUE(init.ok()) << error;
  EXPECT_TRUE(core.scale_free());
  const Status fed = core.OnMap(Corridor(1000).view());
  EXPECT_TRUE(fed.ok()) << fed.message();
  CorePlan plan;
  const Status s = core.Plan(50.05, 5.05, false, &plan);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(plan.kind, CorePlanKind::kTarget) << plan.reason;
  EXPECT_FALSE(plan.fallback);
  EXPECT_STREQ(core.planner_name(), "ariadne");
  EXPECT_EQ(core.map().view().width, 2048);
  int first_x = 1 << 30, last_x = 0;
  for (const Point p : core.observation().node_coords()) {
    first_x = std::min(first_x, p.x);
    last_x = std::max(last_x, p.x);
  }
  EXPECT_GT(last_x - first_x, 900) << "the whole corridor is in the graph";
}

// Past the capacity the scale-free model too names the setting, never done.
TEST_F(ExplorationCoreTest, AScaleFreeModelPastTheCapacityNeverSaysDone) {
  std::vector<uint8_t> bytes;
  const Model model = ScaleFreeModel(&bytes);
  ExplorationCore core;
  std::string error;
  ASSERT_TRUE(core.Init(model,
                        {.planner = "ariadne", .sensor_range_m = 8.0, .large_map_cells = 700},
                        &error)
                  .ok())
      << error;
  const Status fed = core.OnMap(Corridor(900).view());
  EXPECT_EQ(fed.code(), StatusCode::kOutOfRange);
  EXPECT_NE(std::string(fed.message()).find("large_map_cells"), std::string::npos) << fed.message();
  CorePlan plan;
  for (int step = 0; step < 400; ++step) {
    const double x = plan.kind == CorePlanKind::kTarget ? plan.x : 45.05;
    const double y = plan.kind == CorePlanKind::kTarget ? plan.y : 5.05;
    const Status s = core.Plan(x, y, step > 0, &plan);
    if (!s.ok()) {
      EXPECT_NE(std::string(s.message()).find("large_map_cells"), std::string::npos) << s.message();
      return;
    }
    ASSERT_NE(plan.kind, CorePlanKind::kDone) << "done at step " << step << ": " << plan.reason;
  }
  FAIL() << "400 plans and never the capacity's status";
}

TEST_F(ExplorationCoreTest, BadCallsFailWithAStatusAndChangeNothing) {
  std::string error;
  ExplorationCore unknown, negative;
  EXPECT_FALSE(unknown.Init(model_, {.planner = "no_such_planner"}, &error).ok());
  EXPECT_NE(error.find("unknown planner"), std::string::npos) << error;
  EXPECT_FALSE(negative.Init(model_, {.planner = "nearest", .sensor_range_m = -1.0}, &error).ok());
  EXPECT_NE(error.find("sensor range"), std::string::npos) << error;
  ExplorationCore core;
  ASSERT_TRUE(core.Init(model_, {.planner = "nearest", .sensor_range_m = 8.0}, &error).ok())
      << error;
  CorePlan plan;
  EXPECT_EQ(core.Plan(1.0, 1.0, false, &plan).code(), StatusCode::kFailedPrecondition);
  // A room of known free space at 0.1 m, unknown around it.
  RosGrid grid{std::vector<int8_t>(size_t(640) * 480, -1), 640, 480, 0.1, 0.0, 0.0};
  for (int y = 100; y < 200; ++y) {
    for (int x = 100; x < 200; ++x) grid.data[size_t(y) * 640 + x] = 0;
  }
  ASSERT_TRUE(core.OnMap(grid.view()).ok());
  EXPECT_EQ(core.Plan(-5.0, 1.0, false, &plan).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(core.Plan(std::nan(""), 1.0, false, &plan).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(core.Plan(30.05, 30.05, false, &plan).code(),
            StatusCode::kInvalidArgument);  // Unknown.
  EXPECT_FALSE(core.started());
  const Status started = core.Plan(15.05, 15.05, false, &plan);
  ASSERT_TRUE(started.ok()) << started.message();
  EXPECT_TRUE(core.started());
  EXPECT_EQ(plan.kind, CorePlanKind::kTarget);
}

}  // namespace
}  // namespace ariadne::ros
