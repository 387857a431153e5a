#include "graph_search.h"

#include <cmath>
#include <new>
#include <utility>

namespace ariadne::internal {

GraphSearch::GraphSearch() = default;
GraphSearch::~GraphSearch() = default;

Status GraphSearch::Init(int max_nodes, int k) {
  ARIADNE_ENSURE(max_nodes >= 1 && k >= 1, kInvalidArgument, "max_nodes and k must be >= 1");
  const size_t heap_capacity = size_t(max_nodes) * k + 1;
  dist_.reset(new (std::nothrow) double[max_nodes]);
  parent_.reset(new (std::nothrow) int32_t[max_nodes]);
  settled_.reset(new (std::nothrow) uint8_t[max_nodes]);
  heap_.reset(new (std::nothrow) int32_t[heap_capacity]);
  heap_key_.reset(new (std::nothrow) double[heap_capacity]);
  max_nodes_ = 0;
  ARIADNE_ENSURE(dist_ && parent_ && settled_ && heap_ && heap_key_, kCapacityExceeded,
                 "could not allocate the graph search buffers");
  max_nodes_ = max_nodes;
  k_ = k;
  source_ = -1;
  node_count_ = 0;
  return Status::Ok();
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

}  // namespace ariadne::internal
