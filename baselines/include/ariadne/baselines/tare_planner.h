// TARE's hierarchy on the viewpoint graph, "tare" (Cao, Zhu, Choset, Zhang,
// "TARE: A Hierarchical Framework for Efficiently Exploring Complex 3D
// Environments", RSS 2021, Sec. IV): a global layer over coarse subspaces
// above TARE's local planner (tare_local_planner.h), as TARE plans in large
// worlds. At every viewpoint:
//
//  1. Subspaces are squares of `subspace_cells` anchored at cell (0, 0). One
//     is exploring when a node in it that the robot can reach has utility
//     (TARE's "exploring" status; the others are unexplored or explored,
//     which the global layer passes over alike).
//  2. The local horizon is the square of half side `horizon_cells` around the
//     robot, as TARE's local planning horizon moves with it.
//  3. The global tour: an open path from the robot over the exploring
//     subspaces outside the horizon, each stood for by its member nearest
//     the robot along the graph; the first leg of each is its graph distance
//     from the robot, the others straight lines between the members (TARE
//     plans these over its coarse keypose graph); nearest insertion, then
//     2-opt until no move shortens it.
//  4. TARE Local in the horizon (TareLocalPlanner::PlanInHorizon()), its path
//     ending at the tour's first subspace, as TARE joins the local path to the
//     global one. With nothing to cover in the horizon, the robot heads along
//     the graph for that first subspace. The tour's first subspace stays the
//     target while it is in the tour.
//  5. While the global tour is not empty, the robot goes on to the local
//     target of the last plan until it has no utility left, and plans anew
//     only then, as TARE follows its local path.
//
// On the paper's maps (640 x 480) the default horizon holds every node, the
// tour is empty and every move is TARE Local's.
//
// Memory: all at Init() (graph_planner.h); Plan() never allocates.
#ifndef ARIADNE_BASELINES_TARE_PLANNER_H_
#define ARIADNE_BASELINES_TARE_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/baselines/tare_local_planner.h"
#include "ariadne/graph_planner.h"
#include "ariadne/status.h"

namespace ariadne::planning {
class GraphSearch;
}  // namespace ariadne::planning

namespace ariadne::baselines {

struct TareConfig {
  TareLocalConfig local;
  // Half side of the local horizon around the robot, in cells: eight lidar
  // ranges, so that the paper's maps lie in it whole. On 4 floors of 4x the
  // area (seeds 1, 10, 11, 12) 320 gave 13464.3, 480 13305.6 and 640 12354.3
  // (TARE Local 11726.9).
  int horizon_cells = 640;
  // Side of a global subspace, in cells: two lidar ranges.
  int subspace_cells = 160;
  // Capacity: exploring subspaces in the global tour (the nearest are kept).
  int max_subspaces = 256;

  Status Validate() const;
};

class TarePlanner final : public GraphPlanner {
 public:
  TarePlanner();
  ~TarePlanner() override;
  TarePlanner(const TarePlanner&) = delete;
  TarePlanner& operator=(const TarePlanner&) = delete;

  static size_t RequiredArenaBytes(int max_nodes, int k, const TareConfig& config = {});
  Status Init(int max_nodes, int k, uint64_t seed, const TareConfig& config = {},
              std::span<std::byte> arena = {});

  const char* name() const override { return "tare"; }
  void Reset() override {
    local_.Reset();
    committed_ = -1;
    target_ = -1;
    tour_count_ = 0;
    followed_target_ = false;
  }
  // kFailedPrecondition when no node with utility > 0 is reachable.
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;

  // Of the last Plan() that planned (see last_plan_followed_target()): the
  // global tour's subspace members in visiting order.
  std::span<const int32_t> last_global_tour() const {
    return {tour_node_ + 1, size_t(tour_count_)};
  }
  // True when the last Plan() only went on towards the local target of an
  // earlier one (step 5 above), planning nothing.
  bool last_plan_followed_target() const { return followed_target_; }

 private:
  int64_t SubspaceOf(Point p) const;  // (y << 32 | x) of the subspace grid.
  int CollectSubspaces(const ObservationBuilder& observation);
  int HoldGlobalTarget(const ObservationBuilder& observation);
  void SolveTour(const ObservationBuilder& observation, int m);

  TareConfig config_;
  int max_nodes_ = 0;
  // First, so that it is freed last.
  std::unique_ptr<std::byte[]> owned_arena_;
  planning::GraphSearch* search_ = nullptr;
  TareLocalPlanner local_;
  uint8_t* horizon_ = nullptr;    // max_nodes: 1 for nodes in the local horizon.
  int32_t* members_ = nullptr;    // max_nodes: nodes with utility outside it.
  int32_t* tour_node_ = nullptr;  // max_subspaces + 1: the robot, then the tour.
  int32_t* scratch_ = nullptr;    // max_subspaces + 1.
  int tour_count_ = 0;
  int64_t committed_ = -1;  // The global target's subspace, (y << 32 | x); -1: none.
  int target_ = -1;         // The local target the robot is on its way to; -1: none.
  bool followed_target_ = false;
};

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_TARE_PLANNER_H_
