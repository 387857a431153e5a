// TARE's local planner on the viewpoint graph (Cao, Zhu, Choset, Zhang,
// "TARE: A Hierarchical Framework for Efficiently Exploring Complex 3D
// Environments", RSS 2021, Sec. V "local planning"), the "TARE Local" baseline
// of the ARiADNE paper. At every viewpoint:
//
//  1. Viewpoints are the nodes with utility > 0 that the robot can reach
//     (never its own node). A viewpoint covers the frontiers its utility
//     counts now (ObservationBuilder::ObservedFrontiers()); the frontiers to
//     cover are those that some viewpoint covers.
//  2. `iterations` randomised greedy set covers, as in TARE: each pick takes a
//     viewpoint among the `sample_range` ones that add the most uncovered
//     frontiers, uniformly at random (SplitMix64, seeded), until no viewpoint
//     adds `min_new_frontiers`. Iteration 0 is the deterministic greedy cover:
//     it always takes the viewpoint that adds most (equal gains go to the
//     nearer one along the graph, then to the lower index). With `reuse_previous`, the viewpoints
//     of the last decision's tour that still add `min_new_frontiers` are picked first, in tour
//     order, as TARE reuses its last selection.
//  3. Each cover is ordered by an open travelling-salesman path from the robot
//     over graph shortest-path lengths (Dijkstra, pixels; the graph is
//     directed, so is the matrix): nearest insertion, then 2-opt and Or-opt
//     (segments of 1 to 3, either direction) until no move shortens it.
//  4. The shortest path over the iterations wins (ties to the earlier one);
//     the robot moves one edge along the graph towards its first viewpoint.
//     When no viewpoint adds `min_new_frontiers` (small leftovers, or a
//     utility made only of frontiers that have since disappeared, a quirk of
//     the published update rule), the robot heads for the nearest node with
//     utility > 0 instead, as NearestFrontierPlanner does.
//
// Differs from TARE: there is no global layer (the whole map is the local
// horizon, as the ARiADNE paper runs it in its small maps); viewpoints are the
// graph's nodes instead of samples in a horizon, and coverage is the
// frontier cells of the published utility instead of surface and frontier
// points of a 3D cloud; the path is open (TARE closes it through the global
// path's boundary viewpoints), solved by local search instead of OR-Tools;
// and the robot executes one edge and re-plans, instead of following the path
// through a look-ahead point.
//
// Memory: Init() sizes every buffer from its arguments, in the caller's arena
// or one allocation (graph_planner.h); Plan() never allocates. About
// max_viewpoints x max_nodes doubles of distance rows (0.9 MiB at the
// defaults) and 8 bytes per entry of max_observations (2 MiB).
#ifndef ARIADNE_BASELINES_TARE_LOCAL_PLANNER_H_
#define ARIADNE_BASELINES_TARE_LOCAL_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/graph_planner.h"
#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne::planning {
class ArenaCursor;
class GraphSearch;
}  // namespace ariadne::planning

namespace ariadne::baselines {

// The defaults were chosen on the 500 dungeon-train maps (test-time done
// rule, 128 steps; mean trajectory length over seeds 1 to 4, which differ by
// about 3 pixels): TARE's own values (sample_range 5, min_new_frontiers 1,
// reuse_previous) give 1266, these 1247 (utility10: 1237). Larger minimums
// help a little up to 6 (1236, sample_range 3) and then fail badly (1417 at
// 8: the end of a corridor is about 7 frontier cells wide), so the minimum
// stays at the published rule's "a count of 2 or less is 0".
struct TareLocalConfig {
  // Set covers per decision (TARE's kLocalPathOptimizationItrMax), in [1, 64].
  int iterations = 10;
  // Candidates a random pick draws from (TARE's kGreedyViewPointSampleRange,
  // 5 there), in [1, 64].
  int sample_range = 2;
  // A viewpoint joins a cover only when it adds at least this many frontiers
  // (TARE's kMinAddFrontierPointNum), in [1, 1000]. With 3, groups of 2
  // frontiers or fewer, which the published utility rule drops to 0 anyway,
  // do not pull the robot; the nearest-utility fallback still finishes them.
  int min_new_frontiers = 3;
  // Pick the last tour's viewpoints first while they still add coverage, as
  // TARE does (1253 with it, 1249 without, at sample_range 3).
  bool reuse_previous = false;
  // Capacity: viewpoints in one cover, in [1, 1024]. A longer cover keeps its
  // first picks (the ones that cover most) and sets capped().
  int max_viewpoints = 128;
  // Capacity: (viewpoint, frontier) pairs per decision, in [1, 2^26]. When
  // the viewpoints observe more, those that cover least are left out and
  // capped() is set.
  int max_observations = 1 << 18;
  // Capacity: frontiers in the observation, in [1, 2^24]; the default is
  // every cell of the published 640 x 480 map down-sampled by 4. Plan()
  // fails with kCapacityExceeded above it.
  int max_frontiers = 160 * 120;

  // Checks the ranges above; the message names the field.
  Status Validate() const;
};

class TareLocalPlanner final : public GraphPlanner {
 public:
  TareLocalPlanner();
  ~TareLocalPlanner() override;
  TareLocalPlanner(const TareLocalPlanner&) = delete;
  TareLocalPlanner& operator=(const TareLocalPlanner&) = delete;

  // 0 for invalid sizes or an invalid `config`.
  static size_t RequiredArenaBytes(int max_nodes, int k, const TareLocalConfig& config = {});
  // Validates `config` and takes memory for graphs of up to `max_nodes` nodes
  // with `k` neighbours (the builder's ObservationConfig): from `arena` (at
  // least RequiredArenaBytes(), outliving the planner), or else one
  // allocation, the only one the planner makes. `seed` starts the random
  // picks (Reset() restarts it).
  Status Init(int max_nodes, int k, uint64_t seed, const TareLocalConfig& config = {},
              std::span<std::byte> arena = {});

  const char* name() const override { return "tare_local"; }
  // Back to the seed, and no previous tour.
  void Reset() override;

  // The neighbour of the current node to move to; `belief` is not read.
  // kFailedPrecondition before Init() and when no node with utility > 0 is
  // reachable; kCapacityExceeded for a graph or frontier list larger than
  // Init() allowed.
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;

  // Plan() within a local horizon, for the hierarchical planner
  // (tare_planner.h): viewpoints only among the nodes flagged in `horizon`
  // (one flag per node; empty: every node), and, when `exit_node` is a
  // reachable node (-1: none), the path ends there, TARE's joint of the local
  // path to the global one: it is last in every tour and its leg counts in
  // the length. kFailedPrecondition when no flagged node with utility > 0 is
  // reachable.
  Status PlanInHorizon(const ObservationBuilder& observation, std::span<const uint8_t> horizon,
                       int exit_node, int* next_node);

  const TareLocalConfig& config() const { return config_; }
  // Of the last successful Plan(): the chosen path's viewpoints in visiting
  // order (the robot's node not included; empty after the fallback to the
  // nearest node), its length in pixels from the robot, the node the robot
  // heads for, and whether a capacity above cut the problem down.
  std::span<const int32_t> last_tour() const { return {best_tour_, size_t(best_count_)}; }
  double last_tour_length() const { return best_length_; }
  int last_target() const { return last_target_; }
  bool capped() const { return capped_; }

 private:
  // Points the buffers at their parts of `cursor`'s block (null parts for a
  // counting cursor) and returns the bytes carved; the searches are placed
  // after them (PlaceGraphSearch).
  uint64_t CarveBuffers(planning::ArenaCursor& cursor, int max_nodes,
                        const TareLocalConfig& config);
  // Fills candidates, their frontier lists and the frontier -> viewpoint lists.
  void CollectViewpoints(const ObservationBuilder& observation);
  // One cover into cover_ / cover_count_; `randomised` false for the greedy one.
  void SelectCover(bool randomised);
  // The distance row of graph node `node` (Dijkstra from it), computed on
  // first use in this decision; `stamp` marks rows the current cover needs.
  Status RowOf(const ObservationBuilder& observation, int node, int stamp, const double** row);
  // Orders cover_ into tour_ (robot first) and returns the path length.
  double SolvePath(int m);
  void TwoOptAndOrOpt(int m);
  double PathLength(const int32_t* path, int m) const;
  double Dist(int a, int b) const { return matrix_[size_t(a) * matrix_side_ + b]; }
  bool InHorizon(int node) const { return horizon_.empty() || horizon_[node] != 0; }

  TareLocalConfig config_;
  int max_nodes_ = 0;
  int max_frontiers_ = 0;
  uint64_t seed_ = 0;
  uint64_t rng_state_ = 0;
  // First, so that it is freed last: the searches and buffers below live in it.
  std::unique_ptr<std::byte[]> owned_arena_;
  planning::GraphSearch* search_ = nullptr;      // From the robot.
  planning::GraphSearch* row_search_ = nullptr;  // From cover viewpoints.

  // Viewpoints of this decision (max_nodes_ each).
  int candidate_count_ = 0;
  int frontier_count_ = 0;
  int32_t* candidate_ = nullptr;     // Node of each candidate.
  int32_t* list_begin_ = nullptr;    // Offset of its frontier list in observed_.
  int32_t* list_size_ = nullptr;     // Frontiers it covers.
  int32_t* gain_ = nullptr;          // Frontiers it would add to the cover.
  uint8_t* chosen_ = nullptr;        // 1 once in the cover being built.
  int32_t* candidate_of_ = nullptr;  // Node -> candidate, -1 if none.
  int32_t* order_ = nullptr;         // Scratch for ranking candidates.
  // (viewpoint, frontier) pairs, both ways (max_observations each).
  int32_t* observed_ = nullptr;   // Frontier indices, by candidate.
  int32_t* observers_ = nullptr;  // Candidate indices, by frontier.
  // Frontiers (max_frontiers_ each, plus one).
  int32_t* observer_begin_ = nullptr;
  uint8_t* covered_ = nullptr;

  std::span<const uint8_t> horizon_;  // PlanInHorizon()'s flags, for this decision.

  // Covers and paths (max_viewpoints + 2 each: index 0 is the robot, the
  // last the exit).
  int cover_count_ = 0;
  int32_t* cover_ = nullptr;  // Candidate indices in pick order.
  int32_t* tour_ = nullptr;   // Positions into the matrix, robot first.
  int32_t* scratch_ = nullptr;
  double* forward_ = nullptr;   // Prefix lengths along tour_.
  double* backward_ = nullptr;  // The same, walked in reverse.
  double* nearest_ = nullptr;   // Nearest insertion keys.
  int matrix_side_ = 0;
  double* matrix_ = nullptr;        // (max_viewpoints + 2)^2 path lengths.
  int32_t* matrix_node_ = nullptr;  // Graph node of each matrix position.

  // Distance rows from cover viewpoints, cached within one decision.
  double* rows_ = nullptr;  // max_viewpoints x max_nodes_.
  int32_t* row_node_ = nullptr;
  int32_t* row_stamp_ = nullptr;
  int32_t* row_of_ = nullptr;  // Node -> row, -1 if none (max_nodes_).
  int row_count_ = 0;

  // The chosen path (graph nodes) and the last decision's, for reuse.
  int32_t* best_tour_ = nullptr;
  int best_count_ = 0;
  int32_t* previous_ = nullptr;
  int previous_count_ = 0;
  double best_length_ = 0.0;
  int last_target_ = -1;
  bool capped_ = false;
};

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_TARE_LOCAL_PLANNER_H_
