#include "ariadne/baselines/nearest_frontier_planner.h"

#include <new>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/graph_search.h"

namespace ariadne::baselines {

NearestFrontierPlanner::NearestFrontierPlanner() = default;
NearestFrontierPlanner::~NearestFrontierPlanner() { planning::DestroyPlaced(&search_); }

size_t NearestFrontierPlanner::RequiredArenaBytes(int max_nodes, int k) {
  return planning::SearchOnlyArenaBytes(max_nodes, k);
}

Status NearestFrontierPlanner::Init(int max_nodes, int k, std::span<std::byte> arena) {
  return planning::InitSearchOnlyArena(
      max_nodes, k, arena, &owned_arena_,
      "arena smaller than NearestFrontierPlanner::RequiredArenaBytes()", &search_);
}

Status NearestFrontierPlanner::Plan(const GridView& /*belief*/,
                                    const ObservationBuilder& observation, int* next_node) {
  ARIADNE_ENSURE(search_ != nullptr, kFailedPrecondition,
                 "NearestFrontierPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  last_target_ = -1;
  int target = -1;
  ARIADNE_RETURN_IF_ERROR(planning::NearestFrontierStep(*search_, observation, next_node, &target));
  last_target_ = target;
  last_target_distance_ = search_->distance(target);
  return Status::Ok();
}

}  // namespace ariadne::baselines
