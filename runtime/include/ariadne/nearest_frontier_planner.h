// Nearest-frontier exploration on the viewpoint graph (Yamauchi, "A
// frontier-based approach for autonomous exploration", CIRA 1997), in the form
// the ARiADNE paper compares against: target the node with utility > 0 that
// is nearest along the graph (Dijkstra over Euclidean edge lengths, never the
// robot's own node, ties to the lowest node index) and move one edge along the
// shortest path to it. Differs from Yamauchi: targets are viewpoints that see
// frontiers, not frontier cells, and the robot re-plans at every viewpoint.
#ifndef ARIADNE_NEAREST_FRONTIER_PLANNER_H_
#define ARIADNE_NEAREST_FRONTIER_PLANNER_H_

#include <cstdint>
#include <memory>

#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne {

class NearestFrontierPlanner {
 public:
  NearestFrontierPlanner();
  ~NearestFrontierPlanner();

  // Takes memory for graphs of up to `max_nodes` nodes with `k` neighbours; the
  // only allocation the planner makes.
  Status Init(int max_nodes, int k);

  // The neighbour of the current node to move to. kFailedPrecondition when no
  // node with utility > 0 is reachable.
  Status Plan(const ObservationBuilder& observation, int* next_node);

  // Graph path length (pixels) from the current node to the last target.
  double last_target_distance() const { return last_target_distance_; }
  int last_target() const { return last_target_; }

 private:
  int max_nodes_ = 0;
  int k_ = 0;
  std::unique_ptr<double[]> dist_;
  std::unique_ptr<int32_t[]> parent_;
  std::unique_ptr<uint8_t[]> settled_;
  std::unique_ptr<int32_t[]> heap_;
  std::unique_ptr<double[]> heap_key_;
  double last_target_distance_ = 0.0;
  int last_target_ = -1;
};

}  // namespace ariadne

#endif  // ARIADNE_NEAREST_FRONTIER_PLANNER_H_
