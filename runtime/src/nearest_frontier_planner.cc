#include "ariadne/nearest_frontier_planner.h"

#include <cmath>
#include <limits>
#include <new>

namespace ariadne {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

NearestFrontierPlanner::NearestFrontierPlanner() = default;
NearestFrontierPlanner::~NearestFrontierPlanner() = default;

Status NearestFrontierPlanner::Init(int max_nodes, int k) {
  ARIADNE_ENSURE(max_nodes >= 1 && k >= 1, kInvalidArgument, "max_nodes and k must be >= 1");
  const size_t heap_capacity = size_t(max_nodes) * k + 1;
  dist_.reset(new (std::nothrow) double[max_nodes]);
  parent_.reset(new (std::nothrow) int32_t[max_nodes]);
  settled_.reset(new (std::nothrow) uint8_t[max_nodes]);
  heap_.reset(new (std::nothrow) int32_t[heap_capacity]);
  heap_key_.reset(new (std::nothrow) double[heap_capacity]);
  ARIADNE_ENSURE(dist_ && parent_ && settled_ && heap_ && heap_key_, kCapacityExceeded,
                 "could not allocate the planner's buffers");
  max_nodes_ = max_nodes;
  k_ = k;
  return Status::Ok();
}

Status NearestFrontierPlanner::Plan(const ObservationBuilder& observation, int* next_node) {
  ARIADNE_ENSURE(max_nodes_ > 0, kFailedPrecondition, "NearestFrontierPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  const int n = observation.node_count();
  ARIADNE_ENSURE(n <= max_nodes_ && observation.config().k <= k_, kCapacityExceeded,
                 "graph larger than the planner's capacity");
  const auto coords = observation.node_coords();
  const auto utility = observation.utilities();
  const int source = observation.current_node();
  for (int i = 0; i < n; ++i) {
    dist_[i] = kInfinity;
    parent_[i] = -1;
    settled_[i] = 0;
  }
  // Dijkstra with a lazy binary min-heap on (distance, node).
  int heap_size = 0;
  auto less = [&](int a, int b) {
    return heap_key_[a] < heap_key_[b] || (heap_key_[a] == heap_key_[b] && heap_[a] < heap_[b]);
  };
  auto swap = [&](int a, int b) {
    std::swap(heap_[a], heap_[b]);
    std::swap(heap_key_[a], heap_key_[b]);
  };
  auto push = [&](int node, double key) {
    int i = heap_size++;
    heap_[i] = node;
    heap_key_[i] = key;
    while (i > 0 && less(i, (i - 1) / 2)) {
      swap(i, (i - 1) / 2);
      i = (i - 1) / 2;
    }
  };
  auto pop = [&]() {
    const int top = heap_[0];
    swap(0, --heap_size);
    for (int i = 0;;) {
      const int l = 2 * i + 1;
      const int r = l + 1;
      int m = i;
      if (l < heap_size && less(l, m)) m = l;
      if (r < heap_size && less(r, m)) m = r;
      if (m == i) break;
      swap(i, m);
      i = m;
    }
    return top;
  };
  dist_[source] = 0.0;
  push(source, 0.0);
  while (heap_size > 0) {
    const int u = pop();
    if (settled_[u]) continue;
    settled_[u] = 1;
    for (const int v : observation.neighbors(u)) {
      if (settled_[v]) continue;
      const double d =
          dist_[u] + std::hypot(double(coords[v].x - coords[u].x), double(coords[v].y - coords[u].y));
      if (d < dist_[v]) {
        dist_[v] = d;
        parent_[v] = u;
        push(v, d);
      }
    }
  }
  int target = -1;
  for (int i = 0; i < n; ++i) {
    if (i == source || utility[i] <= 0 || dist_[i] == kInfinity) continue;
    if (target < 0 || dist_[i] < dist_[target]) target = i;
  }
  last_target_ = target;
  ARIADNE_ENSURE(target >= 0, kFailedPrecondition, "no reachable node has utility > 0");
  last_target_distance_ = dist_[target];
  int step = target;
  while (parent_[step] != source) step = parent_[step];
  *next_node = step;
  return Status::Ok();
}

}  // namespace ariadne
