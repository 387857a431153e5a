#include "ros/exploration_core.h"

#include "ariadne/baselines/planner_registry.h"

namespace ariadne::ros {
namespace {

constexpr const char* kWindowOutgrown =
    "known area outgrew the model's window; planning on the whole map with large_map_planner";
constexpr const char* kCapacityOutgrown =
    "known area outgrew the whole-map capacity (large_map_cells); planning on the part that "
    "fits: raise large_map_cells";

}  // namespace

Status ExplorationCore::Init(const Model& model, const ExplorationCoreConfig& config,
                             std::string* error) {
  const auto fail = [&](Status status, const std::string& message) {
    *error = message;
    return status;
  };
  ARIADNE_ENSURE(!initialized_, kFailedPrecondition, "ExplorationCore::Init called twice");
  if (!model.loaded()) {
    return fail(Status(StatusCode::kFailedPrecondition, "model is not loaded"),
                "model is not loaded");
  }
  if (config.large_map_planner == "ariadne") {
    return fail(Status(StatusCode::kInvalidArgument, "large_map_planner must be classical"),
                "large_map_planner must be a classical planner: the model sees its window only");
  }
  if (config.large_map_cells < 64 || config.large_map_cells > 32767 ||
      config.large_map_spacing < 1 || config.large_map_spacing > config.large_map_cells) {
    return fail(Status(StatusCode::kInvalidArgument, "large map setting out of range"),
                "large_map_cells must be in [64, 32767] and large_map_spacing in [1, "
                "large_map_cells]");
  }
  // The model's setting for its policy; the classical planners take the test
  // setting of ariadne-eval and ariadne-explore, whatever the model's.
  const ObservationConfig observation =
      config.planner == "ariadne" ? model.observation_config() : ObservationConfig{};
  const ObservationConfig whole = observation.WithSpacedLattice(
      config.large_map_cells, config.large_map_cells, config.large_map_spacing);
  MapAdapterConfig map;
  map.sensor_range_m = config.sensor_range_m;
  map.model_sensor_range = model.sensor_range();
  map.window_width = observation.map_width;
  map.window_height = observation.map_height;
  map.occupied_threshold = config.occupied_threshold;
  if (const Status s = window_.adapter.Init(map); !s.ok()) return fail(s, s.message());
  scale_free_ = config.planner == "ariadne" && observation.lattice_spacing > 0;
  map.window_width = map.window_height = config.large_map_cells;
  map.align_cells = scale_free_ ? observation.lattice_spacing : config.large_map_spacing;
  if (const Status s = large_.adapter.Init(map); !s.ok()) return fail(s, s.message());

  Status planned;
  if (scale_free_) {
    // A model with a spaced lattice plans on the whole map itself, from the
    // first message, up to the capacity: no window and no fallback.
    const Status s = large_.planner.Init(model, {.map_width = config.large_map_cells,
                                                 .map_height = config.large_map_cells,
                                                 .seed = config.seed});
    if (!s.ok())
      return fail(s, std::string("the scale-free model at large_map_cells: ") + s.message());
    whole_map_ = true;
    initialized_ = true;
    Reset();
    return Status::Ok();
  }
  if (config.planner == "ariadne") {
    planned = window_.planner.Init(model, {.seed = config.seed});
  } else {
    window_.classical = baselines::MakePlanner(config.planner, &model, observation.max_nodes,
                                               observation.k, config.seed, error);
    if (window_.classical == nullptr) {
      return Status(StatusCode::kInvalidArgument, "planner set-up failed");
    }
    planned = window_.planner.Init(*window_.classical, observation, {});
  }
  if (!planned.ok()) return fail(planned, planned.message());
  large_.classical = baselines::MakePlanner(config.large_map_planner, nullptr, whole.max_nodes,
                                            whole.k, config.seed, error);
  if (large_.classical == nullptr) {
    return Status(StatusCode::kInvalidArgument, "large map planner set-up failed");
  }
  if (const Status s = large_.planner.Init(*large_.classical, whole, {}); !s.ok()) {
    return fail(s, s.message());
  }
  initialized_ = true;
  Reset();
  return Status::Ok();
}

void ExplorationCore::Reset() {
  for (Planning* p : {&window_, &large_}) {
    p->adapter.Reset();
    p->pending = Window::Empty();
    p->started = false;
    p->target_node = -1;
  }
  whole_map_ = scale_free_;
}

Status ExplorationCore::OnMap(const OccupancyGridView& grid) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "ExplorationCore used before Init()");
  Status statuses[2];
  // The same message to both: a bad one is refused by both alike.
  for (int i = scale_free_ ? 1 : 0; i < 2; ++i) {
    Planning* p = i == 0 ? &window_ : &large_;
    Window changed;
    statuses[i] = p->adapter.Update(grid, &changed);
    if (!changed.empty()) {
      p->pending.Include({changed.x0, changed.y0});
      p->pending.Include({changed.x1, changed.y1});
    }
  }
  if (statuses[1].code() == StatusCode::kOutOfRange) {
    return Status(StatusCode::kOutOfRange, kCapacityOutgrown);
  }
  if (!statuses[1].ok() || scale_free_) return statuses[1];
  if (statuses[0].code() == StatusCode::kOutOfRange) {
    return Status(StatusCode::kOutOfRange, kWindowOutgrown);
  }
  return statuses[0];
}

Status ExplorationCore::Plan(double x, double y, bool reached, CorePlan* plan) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "ExplorationCore used before Init()");
  ARIADNE_ENSURE(plan != nullptr, kInvalidArgument, "plan must not be null");
  // Once the window is outgrown, the whole map for good: the robot starts there anew.
  if (!whole_map_ && window_.adapter.outgrown()) whole_map_ = true;
  return PlanOn(whole_map_ ? large_ : window_, x, y, reached, plan);
}

Status ExplorationCore::PlanOn(Planning& p, double x, double y, bool reached, CorePlan* plan) {
  ARIADNE_ENSURE(p.adapter.placed(), kFailedPrecondition, "no map with a known cell yet");
  const GridView view = p.adapter.view();
  if (!p.started) {
    Point start;
    ARIADNE_ENSURE(p.adapter.ToCell(x, y, &start), kOutOfRange,
                   "robot position is not finite or outside the map's window");
    ARIADNE_RETURN_IF_ERROR(p.planner.Reset(view, start));
    p.started = true;
  } else {
    const ObservationBuilder& graph = p.planner.observation();
    const int node = reached && p.target_node >= 0 ? p.target_node : graph.current_node();
    ARIADNE_RETURN_IF_ERROR(p.planner.Update(view, graph.node_coords()[node], p.pending));
  }
  p.pending = Window::Empty();
  p.target_node = -1;

  *plan = CorePlan{};
  PlanResult result;
  ARIADNE_RETURN_IF_ERROR(p.planner.Plan(&result));
  if (result.done()) {
    // Past the capacity the map may hold frontiers the observation does not.
    ARIADNE_ENSURE(!p.adapter.outgrown(), kOutOfRange, kCapacityOutgrown);
    plan->reason = ExplorationStateMessage(result.exploration);
    return Status::Ok();
  }
  p.target_node = result.node;
  plan->kind = CorePlanKind::kTarget;
  plan->cell = result.target;
  plan->fallback = whole_map_ && !scale_free_;
  p.adapter.ToMetres(plan->cell, &plan->x, &plan->y);
  return Status::Ok();
}

}  // namespace ariadne::ros
