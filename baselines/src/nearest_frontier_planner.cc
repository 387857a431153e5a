#include "ariadne/nearest_frontier_planner.h"

#include <new>

#include "graph_search.h"

namespace ariadne {

NearestFrontierPlanner::NearestFrontierPlanner() = default;
NearestFrontierPlanner::~NearestFrontierPlanner() = default;

Status NearestFrontierPlanner::Init(int max_nodes, int k) {
  search_.reset(new (std::nothrow) internal::GraphSearch);
  ARIADNE_ENSURE(search_ != nullptr, kCapacityExceeded, "could not allocate the planner");
  return search_->Init(max_nodes, k);
}

Status NearestFrontierPlanner::Plan(const GridView& /*belief*/,
                                    const ObservationBuilder& observation, int* next_node) {
  ARIADNE_ENSURE(search_ != nullptr, kFailedPrecondition,
                 "NearestFrontierPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  last_target_ = -1;
  int target = -1;
  ARIADNE_RETURN_IF_ERROR(internal::NearestFrontierStep(*search_, observation, next_node, &target));
  last_target_ = target;
  last_target_distance_ = search_->distance(target);
  return Status::Ok();
}

}  // namespace ariadne
