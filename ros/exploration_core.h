// What the ROS node does between a map message and a waypoint, with no ROS in
// it (so the default build tests it): the map through MapAdapter, a Planner
// (planner.h: the observation and the robot's rules) over the learned policy
// or a classical planner of the registry, and the answer in metres.
//
// The graph API moves the robot from node to node; a robot drives there
// and is somewhere in between while it does. So Plan() says where the robot
// stands in graph terms: at the target of the last plan (it reached it), or
// still at the node it left (a periodic replan on a newer map, from there).
//
// When the known area outgrows the model's window the core says so and goes
// on with a classical planner on the whole map (large_map_planner, the best
// at scale in docs/results.md) over a spaced-lattice observation of up to
// large_map_cells a side, placed once like the window: never a policy fed a
// cropped map, and never "done" while the whole map has a reachable
// frontier. Past that capacity too, the status names the setting to raise.
// A scale-free model (a spaced lattice: ObservationConfig::ForMapOfSize())
// with planner "ariadne" has no window: it plans on the whole map from the
// start, up to large_map_cells a side, the same capacity rule applying.
#ifndef ARIADNE_ROS_EXPLORATION_CORE_H_
#define ARIADNE_ROS_EXPLORATION_CORE_H_

#include <cstdint>
#include <memory>
#include <string>

#include "ariadne/graph_planner.h"
#include "ariadne/model.h"
#include "ariadne/observation_builder.h"
#include "ariadne/planner.h"
#include "ariadne/status.h"
#include "ros/map_adapter.h"

namespace ariadne::ros {

struct ExplorationCoreConfig {
  std::string planner = "ariadne";  // A registry name (planner_registry.h).
  double sensor_range_m = 8.0;      // The robot's sensor range in metres.
  uint64_t seed = 1;                // The randomised planners' (nbvp, tare_local, tare).
  int occupied_threshold = 65;      // OccupancyGrid values at or above it are occupied.
  // Past the model's window: the planner, and the capacity (cells of the
  // model's scale a side) and viewpoint spacing of its whole-map observation.
  std::string large_map_planner = "utility25";
  int large_map_cells = 2048;
  int large_map_spacing = 20;
};

enum class CorePlanKind : uint8_t {
  kTarget = 0,  // Drive to (x, y).
  kDone = 1,    // Exploration is over; `reason` says why.
};

struct CorePlan {
  CorePlanKind kind = CorePlanKind::kDone;
  double x = 0.0, y = 0.0;  // Map-frame metres, the centre of the target cell.
  Point cell;               // The target in window cells.
  const char* reason = "";  // For kDone, a static message.
  bool fallback = false;    // The whole-map classical planner chose: the map outgrew the window.
};

class ExplorationCore {
 public:
  ExplorationCore() = default;
  ExplorationCore(const ExplorationCore&) = delete;
  ExplorationCore& operator=(const ExplorationCore&) = delete;

  // `model` gives the policy and its observation setting for "ariadne"; the
  // classical planners take the test setting of ariadne-eval, whatever the
  // model's. The model must be loaded and outlive the core. Takes all memory here; once per
  // core. On error *error says what is wrong.
  Status Init(const Model& model, const ExplorationCoreConfig& config, std::string* error);

  // A map message. Bad messages change nothing (MapAdapter::Update). kOutOfRange
  // when the known area no longer fits the model's window (planning goes on
  // on the whole map) or the whole-map capacity (planning goes on on the part
  // that fits, and the message says so).
  Status OnMap(const OccupancyGridView& grid);

  // The next target for the robot at map-frame (x, y). The first call starts
  // the exploration there (a known free cell). Later calls take the robot to
  // be at the last plan's target when `reached`, else still at the node it
  // left; either way the observation catches up with every map since. On
  // error nothing changes and the caller may retry with a newer map or pose.
  Status Plan(double x, double y, bool reached, CorePlan* plan);

  // Forgets the exploration and the map (a new run).
  void Reset();

  bool started() const { return active().started; }
  // Planning on the whole map: the model's window was outgrown, or the
  // scale-free model has none.
  bool whole_map() const { return whole_map_; }
  bool scale_free() const { return scale_free_; }
  // The map, observation and planner in use (the whole map's once outgrown).
  const MapAdapter& map() const { return active().adapter; }
  const ObservationBuilder& observation() const { return active().planner.observation(); }
  const char* planner_name() const { return active().planner.planner_name(); }

 private:
  // A map adapter and the Planner on its window, with where the robot stands.
  struct Planning {
    MapAdapter adapter;
    // The registry's planner when it is a classical one; before `planner`,
    // which plans with it, so that it is destroyed after.
    std::unique_ptr<GraphPlanner> classical;
    Planner planner;
    // Window cells changed since the observation last saw the map.
    Window pending = Window::Empty();
    bool started = false;
    int target_node = -1;  // The last plan's target.
  };
  const Planning& active() const { return whole_map_ ? large_ : window_; }
  Status PlanOn(Planning& planning, double x, double y, bool reached, CorePlan* plan);

  Planning window_;  // The model's window.
  Planning large_;   // The whole map, up to large_map_cells a side.
  bool initialized_ = false;
  bool whole_map_ = false;
  bool scale_free_ = false;  // The learned planner over a spaced lattice: large_ only.
};

}  // namespace ariadne::ros

#endif  // ARIADNE_ROS_EXPLORATION_CORE_H_
