// The world of the closed-loop ROS test (replay_node.cc): a DungeonMaps
// ground truth or a robot's map_server map (a .yaml, at its own resolution
// and origin) explored by the simulator as ariadne-explore does (the training
// done rule, no step limit worth the name), its belief handed out as an
// OccupancyGrid at a real resolution, the robot moved to each waypoint along
// a straight line. A C++17 interface of standard types, for the same
// reason as ros/node_bridge.h.
#ifndef ARIADNE_TESTS_ROS_REPLAY_WORLD_H_
#define ARIADNE_TESTS_ROS_REPLAY_WORLD_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ariadne::ros::testing {

class ReplayWorld {
 public:
  ReplayWorld();
  ~ReplayWorld();

  // Loads the map and senses from its start; "" or what went wrong.
  // `resolution`: metres per map cell; a .yaml map is read at its own
  // resolution and origin and `resolution` is not used. `model_path`, when
  // not empty: a DungeonMaps map's graph is that model's observation (as
  // ariadne-explore --planner ariadne lays it), else the test setting's.
  std::string Load(const std::string& map_path, double resolution,
                   const std::string& model_path = "");
  int width() const;
  int height() const;
  double resolution() const { return resolution_; }
  // Map-frame metres of the grid's cell (0, 0) corner.
  double origin_x() const { return origin_x_; }
  double origin_y() const { return origin_y_; }
  // The belief as OccupancyGrid data: -1 unknown, 0 free, 100 occupied,
  // row-major from the map-frame origin (0, 0).
  void Belief(std::vector<int8_t>* data) const;
  // The robot, map-frame metres (the centre of its cell).
  void Robot(double* x, double* y) const;
  // Drives to the graph node under map-frame (x, y) and senses there; "" or
  // what went wrong (no node there, no clear line to it).
  std::string MoveTo(double x, double y);
  int steps() const;
  double trajectory_length() const;  // In map cells, as ariadne-explore reports it.
  bool done() const;                 // The training done rule: no utility left (not on_floor()).
  // True for a robot's floor (a .yaml): no world graph, so no done rule;
  // the caller judges explored() instead.
  bool on_floor() const;
  double explored() const;  // The share of free cells known.

 private:
  std::string DriveTo(int x, int y);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double resolution_ = 0.1;
  double origin_x_ = 0.0;
  double origin_y_ = 0.0;
};

}  // namespace ariadne::ros::testing

#endif  // ARIADNE_TESTS_ROS_REPLAY_WORLD_H_
