#include "ros/exploration_core.h"

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/policy_graph_planner.h"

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
  if (const Status s = builder_.Init(observation); !s.ok()) return fail(s, s.message());
  planner_ = baselines::MakePlanner(config.planner, &model, observation.max_nodes, observation.k,
                                    config.seed, error);
  if (planner_ == nullptr) return Status(StatusCode::kInvalidArgument, "planner set-up failed");
  fallback_ = baselines::MakePlanner("nearest", &model, observation.max_nodes, observation.k,
                                     config.seed, error);
  if (fallback_ == nullptr) return Status(StatusCode::kInvalidArgument, "fallback set-up failed");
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
  ARIADNE_ENSURE(planner_ != nullptr, kFailedPrecondition, "ExplorationCore used before Init()");
  Window changed;
  const Status status = adapter_.Update(grid, &changed);
  if (!changed.empty()) {
    pending_.Include({changed.x0, changed.y0});
    pending_.Include({changed.x1, changed.y1});
  }
  return status;
}

Status ExplorationCore::Plan(double x, double y, bool reached, CorePlan* plan) {
  ARIADNE_ENSURE(planner_ != nullptr, kFailedPrecondition, "ExplorationCore used before Init()");
  ARIADNE_ENSURE(plan != nullptr, kInvalidArgument, "plan must not be null");
  ARIADNE_ENSURE(adapter_.placed(), kFailedPrecondition, "no map with a known cell yet");
  const GridView view = adapter_.view();
  if (!started_) {
    Point start;
    ARIADNE_ENSURE(adapter_.ToCell(x, y, &start), kOutOfRange,
                   "robot position is not finite or outside the model's window");
    ARIADNE_RETURN_IF_ERROR(builder_.Reset(view, start));
    planner_->Reset();
    fallback_->Reset();
    started_ = true;
  } else {
    const int node = reached && target_node_ >= 0 ? target_node_ : builder_.current_node();
    ARIADNE_RETURN_IF_ERROR(builder_.Step(view, builder_.node_coords()[node], pending_));
  }
  pending_ = Window::Empty();
  target_node_ = -1;

  *plan = CorePlan{};
  if (builder_.total_utility() == 0) {
    plan->reason = ExplorationStateMessage(ExplorationState::kDoneNoFrontiers);
    return Status::Ok();
  }
  GraphPlanner& planner = adapter_.outgrown() ? *fallback_ : *planner_;
  int next = -1;
  const Status planned = planner.Plan(view, builder_, &next);
  if (planned.code() == StatusCode::kFailedPrecondition) {
    plan->reason = ExplorationStateMessage(ExplorationState::kDoneNoReachableFrontier);
    return Status::Ok();
  }
  ARIADNE_RETURN_IF_ERROR(planned);
  target_node_ = next;
  plan->kind = CorePlanKind::kTarget;
  plan->cell = builder_.node_coords()[next];
  plan->fallback = adapter_.outgrown();
  adapter_.ToMetres(plan->cell, &plan->x, &plan->y);
  return Status::Ok();
}

}  // namespace ariadne::ros
