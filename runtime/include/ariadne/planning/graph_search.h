// Single-source shortest paths over the viewpoint graph, shared by the graph
// planners (ariadne/baselines/) and the learned planner's nearest-frontier
// fallback: for the runtime and the planners built with it, not for robots.
//
// Dijkstra (1959) with a lazy binary min-heap in fixed memory: edges are the
// builder's directed neighbour lists, an edge's length is the Euclidean
// distance between its nodes in pixels (the square root of the exact integer
// squared distance, so correctly rounded). Ties are broken towards lower node
// indices: the heap pops the smallest (distance, node) pair first, and a node
// keeps the parent that first reached it with its final distance.
#ifndef ARIADNE_PLANNING_GRAPH_SEARCH_H_
#define ARIADNE_PLANNING_GRAPH_SEARCH_H_

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne::planning {

class GraphSearch {
 public:
  static constexpr double kUnreachable = std::numeric_limits<double>::infinity();

  GraphSearch();
  ~GraphSearch();
  GraphSearch(const GraphSearch&) = delete;
  GraphSearch& operator=(const GraphSearch&) = delete;

  static size_t RequiredArenaBytes(int max_nodes, int k);
  // Takes memory for graphs of up to `max_nodes` nodes with `k` neighbours per
  // node: from `arena` (at least RequiredArenaBytes(), outliving the search),
  // or else one allocation, the only one the search makes. May be called
  // again to resize.
  Status Init(int max_nodes, int k, std::span<std::byte> arena = {});

  // Shortest paths from `source` to every node of `observation`'s graph.
  // kFailedPrecondition before Init(), kCapacityExceeded for a larger graph,
  // kOutOfRange for a source that is not a node. The results below describe
  // the last successful run and stay valid until the next Run().
  Status Run(const ObservationBuilder& observation, int source);

  int source() const { return source_; }
  int node_count() const { return node_count_; }
  // Path length in pixels from the source, kUnreachable when there is no path.
  std::span<const double> distances() const { return {dist_, size_t(node_count_)}; }
  double distance(int node) const { return dist_[node]; }
  bool reachable(int node) const { return dist_[node] != kUnreachable; }
  // The node before `node` on its shortest path; -1 for the source and for
  // unreachable nodes.
  int parent(int node) const { return parent_[node]; }
  // The node after the source on the shortest path to `target`; -1 when
  // `target` is the source or unreachable.
  int FirstStep(int target) const;

 private:
  bool HeapLess(int a, int b) const;
  void HeapSwap(int a, int b);
  void Push(int node, double key);
  int Pop();

  int max_nodes_ = 0;
  int k_ = 0;
  int source_ = -1;
  int node_count_ = 0;
  int heap_size_ = 0;
  std::unique_ptr<std::byte[]> owned_arena_;
  double* dist_ = nullptr;
  int32_t* parent_ = nullptr;
  uint8_t* settled_ = nullptr;
  int32_t* heap_ = nullptr;  // max_nodes * k + 1 entries: one per relaxation.
  double* heap_key_ = nullptr;
};

class ArenaCursor;

// A GraphSearch constructed in an arena with its buffers behind it, as the
// planners keep theirs: PlacedGraphSearchBytes() to carve (0 for invalid
// sizes), PlaceGraphSearch() to construct and Init() it at `cursor` (*out
// stays null when that fails). The owner ends it with DestroyPlaced()
// (arena.h) before the arena goes.
size_t PlacedGraphSearchBytes(int max_nodes, int k);
Status PlaceGraphSearch(ArenaCursor& cursor, int max_nodes, int k, GraphSearch** out);

// For a planner whose arena holds one search and nothing else (nearest,
// utility): its RequiredArenaBytes(), and its Init(): ends any earlier
// search, takes `arena` (or one block into `owned`; `too_small` is the
// message for a smaller arena) and places the search there.
size_t SearchOnlyArenaBytes(int max_nodes, int k);
Status InitSearchOnlyArena(int max_nodes, int k, std::span<std::byte> arena,
                           std::unique_ptr<std::byte[]>* owned, const char* too_small,
                           GraphSearch** search);

// Nearest-frontier step (nearest_frontier_planner.h): runs `search` from the
// robot's node, writes the node with utility > 0 nearest along the graph
// (never the robot's own, ties to the lower index) to `target` and the
// first node of the path to it to `next_node`. kFailedPrecondition when no
// such node is reachable.
Status NearestFrontierStep(GraphSearch& search, const ObservationBuilder& observation,
                           int* next_node, int* target);

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_GRAPH_SEARCH_H_
