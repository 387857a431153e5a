// The exploration core behind a C++17 interface of standard types only, for
// ariadne_node.cc: ROS 1's message headers do not compile as C++20 (they
// name std::allocator<void>::rebind, which C++20 removed), and the runtime's
// headers need C++20. So the node's ROS side includes only this header.
#ifndef ARIADNE_ROS_NODE_BRIDGE_H_
#define ARIADNE_ROS_NODE_BRIDGE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ariadne::ros {

struct BridgeConfig {
  std::string model_path;
  std::string planner = "ariadne";
  double sensor_range_m = 8.0;
  uint64_t seed = 1;
  int occupied_threshold = 65;
  std::string large_map_planner = "utility25";  // ExplorationCoreConfig's.
  int large_map_cells = 2048;
};

// A nav_msgs/OccupancyGrid's fields (see OccupancyGridView).
struct BridgeGrid {
  const int8_t* data = nullptr;
  size_t size = 0;
  int width = 0, height = 0;
  double resolution = 0.0, origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;
};

struct BridgePlan {
  bool done = false;
  double x = 0.0, y = 0.0;  // The waypoint, map-frame metres (not done).
  std::string reason;       // Why done.
  bool fallback = false;
};

// The graph for RViz, in map-frame metres.
struct BridgeGraph {
  std::vector<double> node_x, node_y;
  std::vector<int> utility;
  std::vector<int> edges;  // Pairs of node indices.
  std::vector<double> frontier_x, frontier_y;
};

class NodeBridge {
 public:
  NodeBridge();
  ~NodeBridge();

  // "" when ready, else what is wrong.
  std::string Init(const BridgeConfig& config);
  // "" when the map was taken; else the reason. *warning: when the known area
  // no longer fits the model's window or the whole-map capacity, which and
  // how planning goes on (the map was taken); else empty.
  std::string OnMap(const BridgeGrid& grid, std::string* warning);
  // ExplorationCore::Plan(); "" on success.
  std::string Plan(double x, double y, bool reached, BridgePlan* plan);
  bool started() const;
  double cell_size() const;
  std::string planner_name() const;
  void Graph(BridgeGraph* graph) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ariadne::ros

#endif  // ARIADNE_ROS_NODE_BRIDGE_H_
