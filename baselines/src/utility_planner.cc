#include "ariadne/baselines/utility_planner.h"

#include <cmath>
#include <new>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/graph_search.h"

namespace ariadne::baselines {

UtilityPlanner::UtilityPlanner(double lambda, const char* name) : lambda_(lambda), name_(name) {}
UtilityPlanner::~UtilityPlanner() { planning::DestroyPlaced(&search_); }

size_t UtilityPlanner::RequiredArenaBytes(int max_nodes, int k) {
  return planning::SearchOnlyArenaBytes(max_nodes, k);
}

Status UtilityPlanner::Init(int max_nodes, int k, std::span<std::byte> arena) {
  ARIADNE_ENSURE(std::isfinite(lambda_) && lambda_ >= 0.0, kInvalidArgument,
                 "lambda must be finite and >= 0");
  return planning::InitSearchOnlyArena(max_nodes, k, arena, &owned_arena_,
                                       "arena smaller than UtilityPlanner::RequiredArenaBytes()",
                                       &search_);
}

Status UtilityPlanner::Plan(const GridView& /*belief*/, const ObservationBuilder& observation,
                            int* next_node) {
  ARIADNE_ENSURE(search_ != nullptr, kFailedPrecondition, "UtilityPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  last_target_ = -1;
  const int source = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(search_->Run(observation, source));
  const auto utility = observation.utilities();
  const auto dist = search_->distances();
  const double scale = observation.config().coord_scale;
  int target = -1;
  double best = 0.0;
  for (int i = 0; i < observation.node_count(); ++i) {
    if (i == source || utility[i] <= 0 || !search_->reachable(i)) continue;
    const double g = utility[i] * std::exp(-lambda_ * dist[i] / scale);
    if (target < 0 || g > best) {
      target = i;
      best = g;
    }
  }
  ARIADNE_ENSURE(target >= 0, kFailedPrecondition, "no reachable node has utility > 0");
  last_target_ = target;
  last_score_ = best;
  *next_node = search_->FirstStep(target);
  return Status::Ok();
}

}  // namespace ariadne::baselines
