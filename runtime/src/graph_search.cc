#include "ariadne/planning/graph_search.h"

#include <cmath>
#include <new>
#include <utility>

#include "ariadne/planning/arena.h"

namespace ariadne::planning {

GraphSearch::GraphSearch() = default;
GraphSearch::~GraphSearch() = default;

namespace {

// The search's buffers, in the order Init() carves them.
uint64_t CarveBuffers(ArenaCursor& cursor, int max_nodes, int k, double** dist, int32_t** parent,
                      uint8_t** settled, int32_t** heap, double** heap_key) {
  const uint64_t heap_capacity = uint64_t(max_nodes) * uint64_t(k) + 1;
  *dist = cursor.Take<double>(size_t(max_nodes));
  *parent = cursor.Take<int32_t>(size_t(max_nodes));
  *settled = cursor.Take<uint8_t>(size_t(max_nodes));
  *heap = cursor.Take<int32_t>(heap_capacity);
  *heap_key = cursor.Take<double>(heap_capacity);
  return cursor.used();
}

}  // namespace

size_t GraphSearch::RequiredArenaBytes(int max_nodes, int k) {
  if (max_nodes < 1 || k < 1) return 0;
  ArenaCursor counter;
  double* d;
  int32_t* i;
  uint8_t* u;
  return ArenaBytesFor(CarveBuffers(counter, max_nodes, k, &d, &i, &u, &i, &d));
}

Status GraphSearch::Init(int max_nodes, int k, std::span<std::byte> arena) {
  ARIADNE_ENSURE(max_nodes >= 1 && k >= 1, kInvalidArgument, "max_nodes and k must be >= 1");
  max_nodes_ = 0;
  owned_arena_.reset();
  ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(AcquireArena(RequiredArenaBytes(max_nodes, k), arena, &owned_arena_,
                                       "arena smaller than GraphSearch::RequiredArenaBytes()",
                                       &cursor));
  CarveBuffers(cursor, max_nodes, k, &dist_, &parent_, &settled_, &heap_, &heap_key_);
  max_nodes_ = max_nodes;
  k_ = k;
  source_ = -1;
  node_count_ = 0;
  return Status::Ok();
}

size_t PlacedGraphSearchBytes(int max_nodes, int k) {
  const size_t buffers = GraphSearch::RequiredArenaBytes(max_nodes, k);
  const uint64_t bytes = PlacedBytes<GraphSearch>() + AlignUp(buffers);
  return buffers == 0 || bytes > SIZE_MAX ? 0 : size_t(bytes);
}

Status PlaceGraphSearch(ArenaCursor& cursor, int max_nodes, int k, GraphSearch** out) {
  const size_t buffers = GraphSearch::RequiredArenaBytes(max_nodes, k);
  ARIADNE_ENSURE(buffers > 0, kInvalidArgument, "max_nodes and k must be >= 1");
  *out = Place<GraphSearch>(cursor);
  const Status s = (*out)->Init(max_nodes, k, {cursor.Take(buffers), buffers});
  if (!s.ok()) DestroyPlaced(out);
  return s;
}

size_t SearchOnlyArenaBytes(int max_nodes, int k) {
  const size_t search = PlacedGraphSearchBytes(max_nodes, k);
  return search == 0 ? 0 : ArenaBytesFor(search);
}

Status InitSearchOnlyArena(int max_nodes, int k, std::span<std::byte> arena,
                           std::unique_ptr<std::byte[]>* owned, const char* too_small,
                           GraphSearch** search) {
  const size_t need = SearchOnlyArenaBytes(max_nodes, k);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "max_nodes and k must be >= 1");
  DestroyPlaced(search);  // A second Init() starts over.
  owned->reset();
  ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(AcquireArena(need, arena, owned, too_small, &cursor));
  return PlaceGraphSearch(cursor, max_nodes, k, search);
}

bool GraphSearch::HeapLess(int a, int b) const {
  return heap_key_[a] < heap_key_[b] || (heap_key_[a] == heap_key_[b] && heap_[a] < heap_[b]);
}

void GraphSearch::HeapSwap(int a, int b) {
  std::swap(heap_[a], heap_[b]);
  std::swap(heap_key_[a], heap_key_[b]);
}

void GraphSearch::Push(int node, double key) {
  int i = heap_size_++;
  heap_[i] = node;
  heap_key_[i] = key;
  while (i > 0 && HeapLess(i, (i - 1) / 2)) {
    HeapSwap(i, (i - 1) / 2);
    i = (i - 1) / 2;
  }
}

int GraphSearch::Pop() {
  const int top = heap_[0];
  HeapSwap(0, --heap_size_);
  for (int i = 0;;) {
    const int l = 2 * i + 1;
    const int r = l + 1;
    int m = i;
    if (l < heap_size_ && HeapLess(l, m)) m = l;
    if (r < heap_size_ && HeapLess(r, m)) m = r;
    if (m == i) break;
    HeapSwap(i, m);
    i = m;
  }
  return top;
}

Status GraphSearch::Run(const ObservationBuilder& observation, int source) {
  ARIADNE_ENSURE(max_nodes_ > 0, kFailedPrecondition, "GraphSearch used before Init()");
  const int n = observation.node_count();
  ARIADNE_ENSURE(n <= max_nodes_ && observation.config().k <= k_, kCapacityExceeded,
                 "graph larger than the planner's capacity");
  ARIADNE_ENSURE(source >= 0 && source < n, kOutOfRange, "search source is not a node");
  const auto coords = observation.node_coords();
  for (int i = 0; i < n; ++i) {
    dist_[i] = kUnreachable;
    parent_[i] = -1;
    settled_[i] = 0;
  }
  node_count_ = n;
  source_ = source;
  heap_size_ = 0;
  dist_[source] = 0.0;
  Push(source, 0.0);
  while (heap_size_ > 0) {
    const int u = Pop();
    if (settled_[u]) continue;
    settled_[u] = 1;
    for (const int v : observation.neighbors(u)) {
      if (settled_[v]) continue;
      const double d = dist_[u] + std::sqrt(double(SquaredDistance(coords[v], coords[u])));
      if (d < dist_[v]) {
        dist_[v] = d;
        parent_[v] = u;
        Push(v, d);
      }
    }
  }
  return Status::Ok();
}

int GraphSearch::FirstStep(int target) const {
  if (target == source_ || !reachable(target)) return -1;
  int step = target;
  while (parent_[step] != source_) step = parent_[step];
  return step;
}

Status NearestFrontierStep(GraphSearch& search, const ObservationBuilder& observation,
                           int* next_node, int* target) {
  const int source = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(search.Run(observation, source));
  const auto utility = observation.utilities();
  const auto dist = search.distances();
  int best = -1;
  for (int i = 0; i < observation.node_count(); ++i) {
    if (i == source || utility[i] <= 0 || !search.reachable(i)) continue;
    if (best < 0 || dist[i] < dist[best]) best = i;
  }
  ARIADNE_ENSURE(best >= 0, kFailedPrecondition, "no reachable node has utility > 0");
  *target = best;
  *next_node = search.FirstStep(best);
  return Status::Ok();
}

}  // namespace ariadne::planning
