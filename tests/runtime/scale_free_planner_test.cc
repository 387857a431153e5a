// The learned Planner in the scale-free observation: a map capacity past the
// model's window, the policy's bounded input (planning/key_node_graph.h) and
// the refusals. An untrained network; what is checked is the plumbing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/model.h"
#include "ariadne/planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/lidar.h"
#include "ariadne/sim/map_generator.h"
#include "model_io/model_writer.h"

namespace ariadne {
namespace {

// A small network (k 20, the observation's) over `observation`, seed 5.
std::vector<uint8_t> ModelBytes(const ObservationConfig& observation) {
  NetworkConfig network;
  network.embedding_dim = 16;
  network.heads = 2;
  network.encoder_layers = 1;
  network.feed_forward_dim = 32;
  std::vector<uint8_t> bytes;
  std::string error;
  EXPECT_TRUE(model_io::BuildModelFile(network, observation, 80,
                                       model_io::InitTensors(network, NetworkRole::kPolicy, 5), {},
                                       model_io::Provenance{}, &bytes, &error))
      << error;
  return bytes;
}

// A robot exploring `truth` with a lidar: the belief and the scan's window.
struct Robot {
  const sim::GroundTruth& truth;
  std::vector<uint8_t> belief;
  explicit Robot(const sim::GroundTruth& t) : truth(t), belief(t.cells.size(), kCellUnknown) {}
  Window Scan(Point at) {
    return sim::ApplyLidarScan(truth, at, sim::LidarConfig{}, belief.data()).changed;
  }
  GridView view() const { return {belief.data(), truth.width, truth.height, truth.width}; }
};

// A window that holds the whole map is no window: the same weights plan the
// same moves with the same probabilities, bit for bit, on a paper map.
TEST(ScaleFreePlannerTest, AWindowOverTheWholeMapPlansAsTheWholeGraph) {
  ObservationConfig whole = sim::ScaleFreeObservation();
  whole.policy_window = whole.key_cluster_cells = whole.max_policy_nodes = 0;
  ObservationConfig wide = sim::ScaleFreeObservation();
  wide.policy_window = 640;
  wide.max_policy_nodes = int(wide.WindowNodeBound()) + 1;
  const std::vector<uint8_t> whole_bytes = ModelBytes(whole), wide_bytes = ModelBytes(wide);
  Model whole_model, wide_model;
  ASSERT_TRUE(whole_model.Load(whole_bytes).ok());
  ASSERT_TRUE(wide_model.Load(wide_bytes).ok());
  Planner a, b;
  ASSERT_TRUE(a.Init(whole_model, {.oscillation_guard = false}).ok());
  ASSERT_TRUE(b.Init(wide_model, {.oscillation_guard = false}).ok());
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 6});
  Robot robot(truth);
  robot.Scan(truth.start);
  ASSERT_TRUE(a.Reset(robot.view(), truth.start).ok());
  ASSERT_TRUE(b.Reset(robot.view(), truth.start).ok());
  int planned = 0;
  for (int step = 0; step < 30; ++step) {
    PlanResult pa, pb;
    ASSERT_TRUE(a.Plan(&pa).ok());
    ASSERT_TRUE(b.Plan(&pb).ok());
    ASSERT_EQ(pa.node, pb.node) << "step " << step;
    if (pa.done()) break;
    ASSERT_EQ(pa.log_probs.size(), pb.log_probs.size());
    for (size_t i = 0; i < pa.log_probs.size(); ++i) {
      EXPECT_EQ(pa.log_probs[i], pb.log_probs[i]) << "step " << step << " action " << i;
    }
    ++planned;
    const Window changed = robot.Scan(pa.target);
    ASSERT_TRUE(a.Update(robot.view(), pa.target, changed).ok());
    ASSERT_TRUE(b.Update(robot.view(), pb.target, changed).ok());
  }
  EXPECT_GT(planned, 10);
}

// The scale-free model on a floor four times its window, at a capacity of
// that floor: every plan is a node of the whole graph, in free space, and
// the network never sees more than max_policy_nodes.
TEST(ScaleFreePlannerTest, PlansOnAFloorLargerThanItsWindowAtTheCapacityGiven) {
  const ObservationConfig setting = sim::ScaleFreeObservation();
  const std::vector<uint8_t> bytes = ModelBytes(setting);
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  const sim::GroundTruth truth = sim::GenerateDungeonMap({1280, 960, sim::MapLevel::kComplex, 8});
  Planner planner;
  const PlannerConfig config{.map_width = 1280, .map_height = 960};
  ASSERT_GT(Planner::RequiredArenaBytes(model, config), 0u);
  const Status init = planner.Init(model, config);
  ASSERT_TRUE(init.ok()) << init.message();
  EXPECT_EQ(planner.observation().config().map_width, 1280);
  EXPECT_EQ(planner.observation().config().lattice_spacing, setting.lattice_spacing);
  Robot robot(truth);
  robot.Scan(truth.start);
  ASSERT_TRUE(planner.Reset(robot.view(), truth.start).ok());
  int planned = 0, windowed = 0;
  for (int step = 0; step < 150; ++step, ++planned) {
    PlanResult plan;
    const Status s = planner.Plan(&plan);
    ASSERT_TRUE(s.ok()) << "step " << step << ": " << s.message();
    if (plan.done()) break;
    const ObservationBuilder& obs = planner.observation();
    ASSERT_GE(plan.node, 0);
    ASSERT_LT(plan.node, obs.node_count());
    EXPECT_EQ(plan.target, obs.node_coords()[plan.node]);
    EXPECT_EQ(truth.at(plan.target.x, plan.target.y), kCellFree) << "step " << step;
    // Plans where part of the graph lay outside the policy's window.
    const Point at = obs.node_coords()[obs.current_node()];
    for (const Point p : obs.node_coords()) {
      if (std::max(std::abs(p.x - at.x), std::abs(p.y - at.y)) > setting.policy_window) {
        ++windowed;
        break;
      }
    }
    const Window changed = robot.Scan(plan.target);
    ASSERT_TRUE(planner.Update(robot.view(), plan.target, changed).ok()) << "step " << step;
  }
  EXPECT_GT(planned, 50);
  EXPECT_GT(windowed, 10) << "the graph outgrew the policy's window";
}

TEST(ScaleFreePlannerTest, RefusesACapacityTheModelCannotTakeNamingTheSetting) {
  const std::vector<uint8_t> published = ModelBytes(ObservationConfig{});
  Model model;
  ASSERT_TRUE(model.Load(published).ok());
  Planner planner;
  const PlannerConfig larger{.map_width = 1280, .map_height = 960};
  EXPECT_EQ(Planner::RequiredArenaBytes(model, larger), 0u);
  Status s = planner.Init(model, larger);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("lattice_spacing"), std::string::npos) << s.message();
  s = planner.Init(model, {.map_width = 1280});
  EXPECT_NE(std::string(s.message()).find("map_height"), std::string::npos) << s.message();

  // A scale-free model at a capacity: a larger grid is refused, naming it.
  const std::vector<uint8_t> scale_free = ModelBytes(sim::ScaleFreeObservation());
  Model sf;
  ASSERT_TRUE(sf.Load(scale_free).ok());
  Planner bounded;
  ASSERT_TRUE(bounded.Init(sf, {.map_width = 800, .map_height = 600}).ok());
  const sim::GroundTruth truth = sim::GenerateDungeonMap({1280, 960, sim::MapLevel::kEasy, 1});
  Robot robot(truth);
  robot.Scan(truth.start);
  s = bounded.Reset(robot.view(), truth.start);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("capacity"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace ariadne
