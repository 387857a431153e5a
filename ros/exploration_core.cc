#include "ros/exploration_core.h"

#include "ariadne/baselines/planner_registry.h"

namespace ariadne::ros {

Status ExplorationCore::Init(const Model& model, const ExplorationCoreConfig& config,
                             std::string* error) {
  const auto fail = [&](Status status, const std::string& message) {
    *error = message;
    return status;
  };
  if (!model.loaded()) {
    return fail(Status(StatusCode::kFailedPrecondition, "model is not loaded"),
                "model is not loaded");
  }
  const ObservationConfig& observation = model.observation_config();
  MapAdapterConfig map;
  map.sensor_range_m = config.sensor_range_m;
  map.model_sensor_range = model.sensor_range();
  map.window_width = observation.map_width;
  map.window_height = observation.map_height;
  map.occupied_threshold = config.occupied_threshold;
  if (const Status s = adapter_.Init(map); !s.ok()) return fail(s, s.message());
  Status planned;
  if (config.planner == "ariadne") {
    planned = planner_.Init(model, {.seed = config.seed});
  } else {
    classical_ = baselines::MakePlanner(config.planner, &model, observation.max_nodes,
                                        observation.k, config.seed, error);
    if (classical_ == nullptr) {
      return Status(StatusCode::kInvalidArgument, "planner set-up failed");
    }
    planned = planner_.Init(*classical_, observation, {});
  }
  if (!planned.ok()) return fail(planned, planned.message());
  initialized_ = true;
  Reset();
  return Status::Ok();
}

void ExplorationCore::Reset() {
  adapter_.Reset();
  pending_ = Window::Empty();
  started_ = false;
  target_node_ = -1;
}

Status ExplorationCore::OnMap(const OccupancyGridView& grid) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "ExplorationCore used before Init()");
  Window changed;
  const Status status = adapter_.Update(grid, &changed);
  if (!changed.empty()) {
    pending_.Include({changed.x0, changed.y0});
    pending_.Include({changed.x1, changed.y1});
  }
  return status;
}

Status ExplorationCore::Plan(double x, double y, bool reached, CorePlan* plan) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "ExplorationCore used before Init()");
  ARIADNE_ENSURE(plan != nullptr, kInvalidArgument, "plan must not be null");
  ARIADNE_ENSURE(adapter_.placed(), kFailedPrecondition, "no map with a known cell yet");
  const GridView view = adapter_.view();
  if (!started_) {
    Point start;
    ARIADNE_ENSURE(adapter_.ToCell(x, y, &start), kOutOfRange,
                   "robot position is not finite or outside the model's window");
    ARIADNE_RETURN_IF_ERROR(planner_.Reset(view, start));
    started_ = true;
  } else {
    const ObservationBuilder& graph = planner_.observation();
    const int node = reached && target_node_ >= 0 ? target_node_ : graph.current_node();
    ARIADNE_RETURN_IF_ERROR(planner_.Update(view, graph.node_coords()[node], pending_));
  }
  pending_ = Window::Empty();
  target_node_ = -1;

  *plan = CorePlan{};
  PlanResult result;
  ARIADNE_RETURN_IF_ERROR(adapter_.outgrown() ? planner_.PlanNearestFrontier(&result)
                                              : planner_.Plan(&result));
  if (result.done()) {
    plan->reason = ExplorationStateMessage(result.exploration);
    return Status::Ok();
  }
  target_node_ = result.node;
  plan->kind = CorePlanKind::kTarget;
  plan->cell = result.target;
  plan->fallback = adapter_.outgrown();
  adapter_.ToMetres(plan->cell, &plan->x, &plan->y);
  return Status::Ok();
}

}  // namespace ariadne::ros
