// The policy's bounded input on a map of any size: the observation's graph
// seen from the robot, every node near it and a rarefied summary of the rest,
// as ARiADNE's follow-ups do (ARiADNE-ROS-Planner's key nodes; Cao et al.,
// RAL 2024, graph rarefaction). ObservationConfig::policy_window names it.
//
//   window   every node within policy_window cells of the robot (a square, in
//            both axes), in the observation's order, with the edges among
//            them; the robot's whole neighbour list, so that its actions are
//            the observation's own.
//   key      outside the window, the nodes with utility grouped by squares of
//            key_cluster_cells anchored at cell (0, 0) (so they do not move
//            as the robot or the map does): per square one key node, the
//            member nearest the robot along the graph, carrying the sum of
//            its members' utilities.
//   path     each key node's shortest path back to the nodes already in the
//            view, rarefied to one node every key_cluster_cells of path
//            length, linked in a chain: the path's shape and length are in
//            the nodes' coordinates.
//
// Key nodes join nearest first (path length, then node index); one whose chain
// does not fit max_policy_nodes is left out, and a farther one may still fit.
// The window holds at most WindowNodeBound() nodes, so the view holds at most
// max_policy_nodes whatever the map's size. A key or path node is never in
// the robot's neighbour list: the policy's action is a neighbour of the robot
// on the full graph.
//
// Memory: everything at Init() (a graph search over the observation's
// capacity, and the view's tables); Build() allocates nothing.
#ifndef ARIADNE_PLANNING_KEY_NODE_GRAPH_H_
#define ARIADNE_PLANNING_KEY_NODE_GRAPH_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/observation_builder.h"
#include "ariadne/observation_config.h"
#include "ariadne/planning/graph_search.h"
#include "ariadne/status.h"

namespace ariadne::planning {

class KeyNodeGraph {
 public:
  enum class Role : uint8_t { kWindow = 0, kKey = 1, kPath = 2 };
  // One square's nodes with utility: the member nearest the robot, the sum.
  struct Group {
    int32_t key;
    int64_t utility;
  };

  KeyNodeGraph();
  ~KeyNodeGraph();
  KeyNodeGraph(const KeyNodeGraph&) = delete;
  KeyNodeGraph& operator=(const KeyNodeGraph&) = delete;

  // For the window of `setting` (a model's observation setting, policy_window
  // > 0) over observations of up to `max_nodes` nodes, which alone size the
  // arena; 0 when the window is invalid or absent.
  static size_t RequiredArenaBytes(const ObservationConfig& setting, int max_nodes);
  Status Init(const ObservationConfig& setting, int max_nodes, std::span<std::byte> arena = {});

  // The view of `observation`'s graph (its config's window settings, k and
  // feature scales must be Init()'s, its graph within max_nodes). Views below stay
  // valid until the next Build().
  Status Build(const ObservationBuilder& observation);

  int node_count() const { return node_count_; }
  // The robot's node in the view.
  int current() const { return current_; }
  // The observation's node each view node stands for.
  std::span<const int32_t> source_nodes() const { return {source_, size_t(node_count_)}; }
  std::span<const Role> roles() const { return {role_, size_t(node_count_)}; }
  // node_count() x kNodeFeatureDim, as ObservationBuilder::FillNodeFeatures:
  // a key node's utility is its square's sum, a path node's 0.
  std::span<const float> features() const {
    return {features_, size_t(node_count_) * kNodeFeatureDim};
  }
  // node_count() x k, row i holding neighbor_counts()[i] view indices, the
  // node itself first; the layout GraphInput takes.
  const int32_t* neighbor_table() const { return neighbors_; }
  const uint8_t* neighbor_counts() const { return counts_; }
  // The square groups (key nodes) that had no room.
  int dropped_keys() const { return dropped_keys_; }

 private:
  bool InWindow(Point p) const;
  int Add(int source, Role role);
  void Link(int a, int b);
  bool CollectWindow(const ObservationBuilder& observation);  // False past capacity_.
  int CollectGroups(const ObservationBuilder& observation);
  void AddKeyNodes(int groups);
  void FillFeatures(const ObservationBuilder& observation);

  ObservationConfig config_;
  std::unique_ptr<std::byte[]> owned_arena_;
  GraphSearch* search_ = nullptr;
  int graph_capacity_ = 0;  // Init()'s max_nodes.
  int capacity_ = 0;        // The view's nodes: config_.max_policy_nodes.

  int32_t* view_of_ = nullptr;      // Observation capacity: view index, or -1.
  int32_t* source_ = nullptr;       // capacity_.
  Role* role_ = nullptr;            // capacity_.
  int32_t* key_utility_ = nullptr;  // capacity_: the square's sum for key nodes.
  float* features_ = nullptr;       // capacity_ x kNodeFeatureDim.
  int32_t* neighbors_ = nullptr;    // capacity_ x k.
  uint8_t* counts_ = nullptr;       // capacity_.
  int32_t* members_ = nullptr;      // Observation capacity: the nodes to group.
  Group* groups_ = nullptr;         // Observation capacity.
  int32_t* chain_ = nullptr;        // Observation capacity: one key node's path.

  Point robot_{};
  int node_count_ = 0;
  int current_ = 0;
  int dropped_keys_ = 0;
};

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_KEY_NODE_GRAPH_H_
