// Nearest-frontier exploration on the viewpoint graph (Yamauchi, "A
// frontier-based approach for autonomous exploration", CIRA 1997), in the form
// the ARiADNE paper compares against: target the node with utility > 0 that
// is nearest along the graph (Dijkstra over Euclidean edge lengths, never the
// robot's own node, ties to the lowest node index) and move one edge along the
// shortest path to it. Differs from Yamauchi: targets are viewpoints that see
// frontiers, not frontier cells, and the robot re-plans at every viewpoint.
#ifndef ARIADNE_BASELINES_NEAREST_FRONTIER_PLANNER_H_
#define ARIADNE_BASELINES_NEAREST_FRONTIER_PLANNER_H_

#include <cstddef>
#include <memory>
#include <span>

#include "ariadne/graph_planner.h"
#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne::planning {
class GraphSearch;
}  // namespace ariadne::planning

namespace ariadne::baselines {

class NearestFrontierPlanner final : public GraphPlanner {
 public:
  NearestFrontierPlanner();
  ~NearestFrontierPlanner() override;

  const char* name() const override { return "nearest"; }

  // 0 for invalid sizes.
  static size_t RequiredArenaBytes(int max_nodes, int k);
  // Takes memory for graphs of up to `max_nodes` nodes with `k` neighbours:
  // from `arena` (at least RequiredArenaBytes(), outliving the planner), or
  // else one allocation, the only one the planner makes.
  Status Init(int max_nodes, int k, std::span<std::byte> arena = {});

  // The neighbour of the current node to move to; `belief` is not read.
  // kFailedPrecondition before Init() and when no node with utility > 0 is
  // reachable, kCapacityExceeded for a graph larger than Init() allowed.
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;

  // The last Plan()'s target (-1 when it found none) and its graph path
  // length in pixels from the robot's node.
  int last_target() const { return last_target_; }
  double last_target_distance() const { return last_target_distance_; }

 private:
  // First, so that it is freed last: search_ lives in it.
  std::unique_ptr<std::byte[]> owned_arena_;
  planning::GraphSearch* search_ = nullptr;  // Constructed in the arena.
  int last_target_ = -1;
  double last_target_distance_ = 0.0;
};

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_NEAREST_FRONTIER_PLANNER_H_
