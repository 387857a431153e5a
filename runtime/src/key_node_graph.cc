#include "ariadne/planning/key_node_graph.h"

#include <algorithm>
#include <cstdlib>

#include "ariadne/planning/arena.h"

namespace ariadne::planning {
namespace {

// The arena's parts, in carving order; a counting cursor sizes it.
template <typename Carve>
void CarveAll(int64_t graph, int64_t view, int64_t k, Carve&& carve) {
  carve(graph * int64_t(sizeof(int32_t)));  // view_of_
  carve(view * int64_t(sizeof(int32_t)));   // source_
  carve(view * int64_t(sizeof(uint8_t)));   // role_
  carve(view * int64_t(sizeof(int32_t)));   // key_utility_
  carve(view * kNodeFeatureDim * int64_t(sizeof(float)));
  carve(view * k * int64_t(sizeof(int32_t)));  // neighbors_
  carve(view * int64_t(sizeof(uint8_t)));      // counts_
  carve(graph * int64_t(sizeof(int32_t)));     // members_
  carve(graph * int64_t(sizeof(KeyNodeGraph::Group)));
  carve(graph * int64_t(sizeof(int32_t)));  // chain_
}

}  // namespace

KeyNodeGraph::KeyNodeGraph() = default;

KeyNodeGraph::~KeyNodeGraph() { DestroyPlaced(&search_); }

size_t KeyNodeGraph::RequiredArenaBytes(const ObservationConfig& setting, int max_nodes) {
  if (setting.policy_window <= 0 || !setting.ValidatePolicyWindow().ok() || max_nodes < 1 ||
      max_nodes > 1 << 20) {
    return 0;
  }
  uint64_t carved = PlacedGraphSearchBytes(max_nodes, setting.k);
  if (carved == 0) return 0;
  CarveAll(max_nodes, setting.max_policy_nodes, setting.k,
           [&](int64_t bytes) { carved += AlignUp(uint64_t(bytes)); });
  return ArenaBytesFor(carved);
}

Status KeyNodeGraph::Init(const ObservationConfig& setting, int max_nodes,
                          std::span<std::byte> arena) {
  ARIADNE_ENSURE(search_ == nullptr, kFailedPrecondition, "KeyNodeGraph::Init called twice");
  ARIADNE_RETURN_IF_ERROR(setting.ValidatePolicyWindow());
  ARIADNE_ENSURE(setting.policy_window > 0, kInvalidArgument,
                 "KeyNodeGraph needs a policy_window > 0");
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 20, kInvalidArgument,
                 "max_nodes must be in [1, 2^20]");
  const size_t need = RequiredArenaBytes(setting, max_nodes);
  ARIADNE_ENSURE(need > 0, kCapacityExceeded,
                 "the key-node graph of this max_nodes does not fit an arena");
  ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(AcquireArena(need, arena, &owned_arena_,
                                       "arena smaller than KeyNodeGraph::RequiredArenaBytes()",
                                       &cursor));
  ARIADNE_RETURN_IF_ERROR(PlaceGraphSearch(cursor, max_nodes, setting.k, &search_));
  std::byte* part[10];
  int i = 0;
  CarveAll(max_nodes, setting.max_policy_nodes, setting.k,
           [&](int64_t bytes) { part[i++] = cursor.Take(uint64_t(bytes)); });
  view_of_ = reinterpret_cast<int32_t*>(part[0]);
  source_ = reinterpret_cast<int32_t*>(part[1]);
  role_ = reinterpret_cast<Role*>(part[2]);
  key_utility_ = reinterpret_cast<int32_t*>(part[3]);
  features_ = reinterpret_cast<float*>(part[4]);
  neighbors_ = reinterpret_cast<int32_t*>(part[5]);
  counts_ = reinterpret_cast<uint8_t*>(part[6]);
  members_ = reinterpret_cast<int32_t*>(part[7]);
  groups_ = reinterpret_cast<Group*>(part[8]);
  chain_ = reinterpret_cast<int32_t*>(part[9]);
  std::fill_n(view_of_, max_nodes, -1);
  config_ = setting;
  graph_capacity_ = max_nodes;
  capacity_ = setting.max_policy_nodes;
  return Status::Ok();
}

bool KeyNodeGraph::InWindow(Point p) const {
  return std::abs(p.x - robot_.x) <= config_.policy_window &&
         std::abs(p.y - robot_.y) <= config_.policy_window;
}

int KeyNodeGraph::Add(int source, Role role) {
  const int v = node_count_++;
  view_of_[source] = v;
  source_[v] = source;
  role_[v] = role;
  key_utility_[v] = 0;
  neighbors_[size_t(v) * config_.k] = v;
  counts_[v] = 1;
  return v;
}

// Both ways; a full list gives up its last entry (never the node itself).
// The robot's list is never touched: it holds the policy's actions.
void KeyNodeGraph::Link(int a, int b) {
  for (const auto& [from, to] : {std::pair{a, b}, std::pair{b, a}}) {
    if (from == current_) continue;
    int32_t* row = neighbors_ + size_t(from) * config_.k;
    if (counts_[from] < config_.k) {
      row[counts_[from]++] = to;
    } else if (config_.k > 1) {
      row[config_.k - 1] = to;
    }
  }
}

bool KeyNodeGraph::CollectWindow(const ObservationBuilder& observation) {
  const std::span<const Point> coords = observation.node_coords();
  const int robot = observation.current_node();
  const std::span<const int32_t> robot_list = observation.neighbors(robot);
  // Mark the robot's neighbours first, so that they join in index order too.
  for (const int32_t j : robot_list) view_of_[j] = -2;
  for (int i = 0; i < observation.node_count(); ++i) {
    if (view_of_[i] == -2 || InWindow(coords[i])) {
      // WindowNodeBound() < capacity_ for nodes on the lattice; a graph off
      // it is refused rather than written past the tables.
      if (node_count_ == capacity_) return false;
      Add(i, Role::kWindow);
    }
  }
  current_ = view_of_[robot];
  // Edges among window nodes, in the observation's order.
  for (int v = 0; v < node_count_; ++v) {
    int32_t* row = neighbors_ + size_t(v) * config_.k;
    int count = 0;
    for (const int32_t j : observation.neighbors(source_[v])) {
      if (view_of_[j] >= 0) row[count++] = view_of_[j];
    }
    counts_[v] = uint8_t(count);
  }
  return true;
}

// Groups the reachable nodes with utility outside the view by square into
// groups_, nearest first; returns how many there are.
int KeyNodeGraph::CollectGroups(const ObservationBuilder& observation) {
  const std::span<const Point> coords = observation.node_coords();
  const std::span<const int32_t> utility = observation.utilities();
  const int side = config_.key_cluster_cells;
  const auto square = [&](int32_t i) {
    return int64_t(coords[i].y / side) << 32 | int64_t(coords[i].x / side);
  };
  int members = 0;
  for (int i = 0; i < observation.node_count(); ++i) {
    if (view_of_[i] < 0 && utility[i] > 0 && search_->reachable(i)) members_[members++] = i;
  }
  // By square, then along the graph from the robot: a square's first member
  // is its key node.
  // Heap sort: no recursion, so the stack of a Plan() has a bound
  // (tests/runtime/budgets_test.cc); the order is total, so it is unique.
  const auto by_square = [&](int32_t a, int32_t b) {
    const int64_t sa = square(a), sb = square(b);
    if (sa != sb) return sa < sb;
    const double da = search_->distance(a), db = search_->distance(b);
    return da != db ? da < db : a < b;
  };
  std::make_heap(members_, members_ + members, by_square);
  std::sort_heap(members_, members_ + members, by_square);
  int groups = 0;
  for (int m = 0; m < members; ++m) {
    if (m == 0 || square(members_[m]) != square(members_[m - 1])) {
      groups_[groups++] = Group{members_[m], 0};
    }
    groups_[groups - 1].utility += utility[members_[m]];
  }
  const auto nearest = [&](const Group& a, const Group& b) {
    const double da = search_->distance(a.key), db = search_->distance(b.key);
    return da != db ? da < db : a.key < b.key;
  };
  std::make_heap(groups_, groups_ + groups, nearest);
  std::sort_heap(groups_, groups_ + groups, nearest);
  return groups;
}

void KeyNodeGraph::AddKeyNodes(int groups) {
  const double spacing = config_.key_cluster_cells;
  for (int g = 0; g < groups; ++g) {
    const int key = groups_[g].key;
    if (view_of_[key] >= 0) continue;  // On a nearer key node's path.
    // The path back to the view, keeping the key node, then one node every
    // `spacing` of path length; it ends at a node already in the view.
    int kept = 0;
    double last = search_->distance(key);
    chain_[kept++] = key;
    int node = search_->parent(key);
    while (view_of_[node] < 0) {
      if (last - search_->distance(node) >= spacing) {
        chain_[kept++] = node;
        last = search_->distance(node);
      }
      node = search_->parent(node);
    }
    if (node_count_ + kept > capacity_) {
      ++dropped_keys_;
      continue;
    }
    int previous = view_of_[node];
    for (int c = kept - 1; c >= 0; --c) {
      const int v = Add(chain_[c], c == 0 ? Role::kKey : Role::kPath);
      Link(previous, v);
      previous = v;
    }
    key_utility_[previous] = int32_t(std::min<int64_t>(groups_[g].utility, INT32_MAX));
  }
}

void KeyNodeGraph::FillFeatures(const ObservationBuilder& observation) {
  const std::span<const Point> coords = observation.node_coords();
  const std::span<const int32_t> utility = observation.utilities();
  const std::span<const uint8_t> guidepost = observation.guidepost();
  for (int v = 0; v < node_count_; ++v) {
    const int i = source_[v];
    const int32_t u = role_[v] == Role::kWindow ? utility[i] : key_utility_[v];
    float* f = features_ + size_t(v) * kNodeFeatureDim;
    // As ObservationBuilder::FillNodeFeatures, so that a window holding the
    // whole graph gives the observation's features bit for bit.
    f[0] = float(coords[i].x - robot_.x) / config_.coord_scale;
    f[1] = float(coords[i].y - robot_.y) / config_.coord_scale;
    f[2] = float(u) / config_.utility_scale;
    f[3] = float(guidepost[i]);
  }
}

Status KeyNodeGraph::Build(const ObservationBuilder& observation) {
  ARIADNE_ENSURE(search_ != nullptr, kFailedPrecondition, "KeyNodeGraph used before Init()");
  const ObservationConfig& o = observation.config();
  ARIADNE_ENSURE(o.policy_window == config_.policy_window &&
                     o.key_cluster_cells == config_.key_cluster_cells &&
                     o.max_policy_nodes == config_.max_policy_nodes && o.k == config_.k &&
                     o.coord_scale == config_.coord_scale &&
                     o.utility_scale == config_.utility_scale,
                 kInvalidArgument, "observation's policy window settings differ from Init()'s");
  ARIADNE_ENSURE(observation.node_count() <= graph_capacity_, kCapacityExceeded,
                 "observation is larger than the KeyNodeGraph's capacity");
  const int n = observation.node_count();
  ARIADNE_ENSURE(n > 0, kFailedPrecondition, "observation has no graph yet");
  const int robot = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(search_->Run(observation, robot));
  for (int v = 0; v < node_count_; ++v) view_of_[source_[v]] = -1;
  node_count_ = 0;
  dropped_keys_ = 0;
  robot_ = observation.node_coords()[robot];
  if (!CollectWindow(observation)) {
    for (int i = 0; i < n; ++i) view_of_[i] = -1;
    node_count_ = 0;
    return Status(StatusCode::kCapacityExceeded,
                  "policy window holds more nodes than max_policy_nodes (nodes off the lattice)");
  }
  AddKeyNodes(CollectGroups(observation));
  FillFeatures(observation);
  return Status::Ok();
}

}  // namespace ariadne::planning
