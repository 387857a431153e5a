// Utility-based frontier exploration on the viewpoint graph, after the
// next-best-view rule of Gonzalez-Banos and Latombe ("Navigation strategies for
// exploring indoor environments", IJRR 2002): target the node maximising
//
//   g(i) = u(i) * exp(-lambda * C(i)),
//
// u(i) the node's utility (frontiers it observes, observation_builder.h) and
// C(i) its graph path length from the robot's node in the network's
// normalised units: pixels / ObservationConfig::coord_scale, i.e. pixels / 640
// in the published setting. Only reachable nodes with u > 0 qualify, never the
// robot's own node; ties go to the lowest node index. The robot moves one edge
// along the shortest path (Dijkstra over Euclidean edge lengths) and re-plans
// at every viewpoint. The ARiADNE paper compares lambda = 1, 10 and 25
// ("utility1", "utility10", "utility25").
//
// Differs from Gonzalez-Banos and Latombe: candidates are the graph's
// viewpoints rather than samples near the frontier, the gain is the number of
// frontier cells in range and sight rather than the unknown area a view would
// reveal, and C is a shortest path in the graph rather than a path in free
// space.
#ifndef ARIADNE_BASELINES_UTILITY_PLANNER_H_
#define ARIADNE_BASELINES_UTILITY_PLANNER_H_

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

class UtilityPlanner final : public GraphPlanner {
 public:
  // `lambda` >= 0 (checked by Init()); `name` must be a string with static
  // lifetime ("utility10").
  UtilityPlanner(double lambda, const char* name);
  ~UtilityPlanner() override;

  const char* name() const override { return name_; }
  double lambda() const { return lambda_; }

  // 0 for invalid sizes.
  static size_t RequiredArenaBytes(int max_nodes, int k);
  // Takes memory for graphs of up to `max_nodes` nodes with `k` neighbours:
  // from `arena` (at least RequiredArenaBytes(), outliving the planner), or
  // else one allocation, the only one the planner makes.
  // kInvalidArgument for a negative or non-finite lambda.
  Status Init(int max_nodes, int k, std::span<std::byte> arena = {});

  // The neighbour of the current node to move to; `belief` is not read.
  // kFailedPrecondition before Init() and when no node with utility > 0 is
  // reachable, kCapacityExceeded for a graph larger than Init() allowed.
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;

  // The last Plan()'s target (-1 when it found none) and its score g.
  int last_target() const { return last_target_; }
  double last_score() const { return last_score_; }

 private:
  // First, so that it is freed last: search_ lives in it.
  std::unique_ptr<std::byte[]> owned_arena_;
  planning::GraphSearch* search_ = nullptr;  // Constructed in the arena.
  double lambda_;
  const char* name_;
  int last_target_ = -1;
  double last_score_ = 0.0;
};

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_UTILITY_PLANNER_H_
