#include "ariadne/nearest_frontier_planner.h"

#include <new>

#include "arena.h"
#include "graph_search.h"

namespace ariadne {

NearestFrontierPlanner::NearestFrontierPlanner() = default;
NearestFrontierPlanner::~NearestFrontierPlanner() { internal::DestroyPlacedGraphSearch(&search_); }

size_t NearestFrontierPlanner::RequiredArenaBytes(int max_nodes, int k) {
  const size_t search = internal::PlacedGraphSearchBytes(max_nodes, k);
  return search == 0 ? 0 : internal::ArenaBytesFor(search);
}

Status NearestFrontierPlanner::Init(int max_nodes, int k, std::span<std::byte> arena) {
  const size_t need = RequiredArenaBytes(max_nodes, k);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "max_nodes and k must be >= 1");
  internal::DestroyPlacedGraphSearch(&search_);  // A second Init() starts over.
  owned_arena_.reset();
  internal::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(internal::AcquireArena(
      need, arena, &owned_arena_, "arena smaller than NearestFrontierPlanner::RequiredArenaBytes()",
      &cursor));
  const Status s = internal::PlaceGraphSearch(cursor, max_nodes, k, &search_);
  if (!s.ok()) internal::DestroyPlacedGraphSearch(&search_);
  return s;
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
