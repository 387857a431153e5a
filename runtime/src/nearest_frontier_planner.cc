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
  const int source = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(search_->Run(observation, source));
  const auto utility = observation.utilities();
  const auto dist = search_->distances();
  int target = -1;
  for (int i = 0; i < observation.node_count(); ++i) {
    if (i == source || utility[i] <= 0 || !search_->reachable(i)) continue;
    if (target < 0 || dist[i] < dist[target]) target = i;
  }
  ARIADNE_ENSURE(target >= 0, kFailedPrecondition, "no reachable node has utility > 0");
  last_target_ = target;
  last_target_distance_ = dist[target];
  *next_node = search_->FirstStep(target);
  return Status::Ok();
}

}  // namespace ariadne
