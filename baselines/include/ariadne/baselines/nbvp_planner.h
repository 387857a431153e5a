// Receding-horizon next-best-view exploration (Bircher, Kamel, Alexis,
// Oleynikova, Siegwart, "Receding Horizon 'Next-Best-View' Planner for 3D
// Exploration", ICRA 2016), in the 2D form the ARiADNE paper compares
// against (Cao et al., ICRA 2023, Sec. V): at every decision an RRT is grown
// in known free space from the robot, each vertex is scored by the gain of
// its branch, and the robot executes only the start of the best branch.
//
// The tree. Each attempt draws a point uniformly over the map (SplitMix64,
// seeded; the same seed gives the same decisions everywhere), finds the
// nearest vertex (Euclidean, ties to the oldest vertex), steers at most
// `max_edge_length` pixels towards the point, and keeps the new vertex when its
// cell is known free and the line from its parent is clear on the belief
// (the LineOfSightClear walk: occupied and unknown cells block). As in NBVP,
// the rest of the previous decision's best branch is put back first, vertex
// by vertex while each still connects, so that the robot keeps its plan
// unless the new map gives a reason to change it (nbvplanner links each
// kept vertex to its nearest vertex and skips those that fail; here the kept
// vertices stay a chain, cut at the first that fails). An iteration is a vertex
// added (re-inserted ones included), as in the authors' code (nbvplanner),
// not an attempt: most attempts fail while little of the map is known.
//
// The gain, as in NBVP (in nbvplanner's form, where C is the path length
// from the root):
//   Gain(v) = Gain(parent(v)) + Visible(v) * exp(-lambda * C(v)),   Gain(root) = 0,
// with C(v) the length of the tree path from the robot to v in the network's
// normalised units, pixels / cost_scale (640), and lambda = 10, the value the
// ARiADNE paper found best for this discount. Visible(v) is the number of
// current frontiers (ObservationBuilder::frontiers()) strictly within
// `gain_range` pixels of v with a clear line of sight from v: the 2D analogue
// of NBVP's visible unmapped volume, counted like a node's utility
// (../shared/docs/reference-setting.md, "Utility and features") but at the sampled vertex
// itself. It is not read off the nearest graph node: vertices lie between
// nodes, and node utilities carry the published update quirks (visited nodes
// at 0, counts of 2 or less dropped, nodes far from the robot not updated),
// which would hide or invent views. The best vertex is the one of highest
// Gain (ties to the oldest).
//
// Differences from Bircher et al.:
// - NBVP executes the best branch's first edge. Our episodes move the robot
//   between viewpoint-graph nodes, so Plan() takes the point `max_edge_length`
//   pixels along the best branch (its first edge when that is full length;
//   the branch's end when the branch is shorter) and returns the graph node
//   nearest to that point among the nodes the robot sees along a clear
//   straight line (never its own node; ties to the lowest index).
//   MovesAlongGraph() is false: the simulator must accept such a move
//   (sim::MoveRule::kAlongClearLine). The kept branch is the part past that
//   point, re-rooted at the node. Snapping the first edge's end itself made
//   the robot dither, because a re-inserted branch often starts a few pixels
//   from the node it snapped to.
// - N_max = `iterations` = 300 vertices per decision, the ARiADNE paper's
//   setting (15 in NBVP's default). As in NBVP's Algorithm 1 the tree keeps
//   growing past N_max while no vertex has gain, up to N_TOL =
//   `max_iterations`; with no gain then, Plan() reports that it found nothing
//   to explore. Growth also stops after `max_attempts` attempts (nbvplanner
//   gives up after 1000 failed attempts per vertex), which bounds the time of
//   a decision whatever the map.
// - No yaw, no 3D, no collision overshoot, and no RRT* rewiring (the ICRA
//   paper's tree is a plain RRT).
//
// Memory: Init() takes buffers for max_iterations + 1 vertices and for
// `max_nodes` graph nodes, in the caller's arena or one allocation
// (graph_planner.h); Plan() never allocates.
#ifndef ARIADNE_BASELINES_NBVP_PLANNER_H_
#define ARIADNE_BASELINES_NBVP_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/geometry.h"
#include "ariadne/graph_planner.h"
#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne::planning {
class ArenaCursor;
}  // namespace ariadne::planning

namespace ariadne::baselines {

struct NbvpConfig {
  // N_max: vertices added to the tree per decision, in [1, max_iterations].
  int iterations = 300;
  // N_TOL: vertices at most while no vertex has gain, in [iterations, 100000].
  int max_iterations = 3000;
  // Extension attempts per decision at most, in [max_iterations, 10^7].
  int max_attempts = 100000;
  // Steering distance in pixels, in [1, 1024], and how far along the best
  // branch the robot heads: about two spacings of the published 30 x 30
  // lattice (22 x 16.5 pixels). On 200 training maps 45, 60 and 90 explore
  // equally well (within 2 %); on 40, 30 takes 5 to 7 % longer paths.
  int max_edge_length = 45;
  // Frontiers strictly closer than this (pixels) and in sight count towards a
  // vertex's gain, in [1, 1024]. Tuned on 200 training maps (3 seeds each):
  // 50 gives 3 % shorter paths than 70, the published utility range d_s - 10,
  // and 1.4 % shorter than 40 (docs/results.md).
  int gain_range = 50;
  // The discount exp(-lambda * length / cost_scale): lambda in [0, 1000],
  // cost_scale (pixels) > 0.
  double lambda = 10.0;
  double cost_scale = 640.0;

  // Checks the ranges above; the message names the field.
  Status Validate() const;
};

class NbvpPlanner final : public GraphPlanner {
 public:
  NbvpPlanner();
  ~NbvpPlanner() override;
  NbvpPlanner(const NbvpPlanner&) = delete;
  NbvpPlanner& operator=(const NbvpPlanner&) = delete;

  // 0 for invalid sizes or an invalid `config`.
  static size_t RequiredArenaBytes(int max_nodes, const NbvpConfig& config = {});
  // Validates `config` and takes memory for graphs of up to `max_nodes` nodes:
  // from `arena` (at least RequiredArenaBytes(), outliving the planner), or
  // else one allocation, the only one the planner makes. `seed` starts the
  // sampling sequence (and Reset() restarts it).
  Status Init(int max_nodes, uint64_t seed, const NbvpConfig& config = {},
              std::span<std::byte> arena = {});

  const char* name() const override { return "nbvp"; }
  // Back to the seed, and no kept branch.
  void Reset() override;

  // `belief` is the grid `observation` was last built from (same size); the
  // robot stands on observation.current_node(). Writes a node the robot sees
  // along a clear line. kFailedPrecondition before Init(), on an empty graph,
  // when no vertex of the tree sees a frontier, or when the robot sees no other
  // node; kInvalidArgument for a null `next_node` or a belief that does not fit;
  // kCapacityExceeded for a graph above max_nodes.
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;

  bool MovesAlongGraph() const override { return false; }

  const NbvpConfig& config() const { return config_; }
  // Of the last Plan() that passed its argument checks: vertices of the tree
  // (root included), the best branch's gain (0 when it found nothing) and the
  // point max_edge_length along the best branch that the robot heads for
  // (valid when the gain is > 0).
  int tree_size() const { return vertex_count_; }
  double best_gain() const { return best_gain_; }
  Point lookahead() const { return lookahead_; }

 private:
  // Points the buffers at their parts of `cursor`'s block (null parts for a
  // counting cursor) and returns the bytes carved.
  uint64_t Carve(planning::ArenaCursor& cursor, int max_nodes, const NbvpConfig& config);
  // Appends a vertex at `p` under `parent` with its gain; returns its index.
  int AddVertex(Point p, int parent, const GridView& belief, const CellClassifier& classify,
                const ObservationBuilder& observation);
  // Frontiers strictly within gain_range of `p` with a clear line from `p`.
  int VisibleFrontiers(Point p, const GridView& belief, const CellClassifier& classify,
                       const ObservationBuilder& observation) const;
  // One attempt to extend the tree towards a random point.
  void Extend(const GridView& belief, const CellClassifier& classify,
              const ObservationBuilder& observation);
  // Index of the node nearest to `p` that `robot` sees, other than `current`; -1 if none.
  int NearestVisibleNode(Point p, Point robot, int current, const GridView& belief,
                         const CellClassifier& classify, const ObservationBuilder& observation);

  // First, so that it is freed last: the buffers below live in it.
  std::unique_ptr<std::byte[]> owned_arena_;
  NbvpConfig config_;
  int max_nodes_ = 0;
  int max_vertices_ = 0;
  uint64_t seed_ = 0;
  uint64_t rng_state_ = 0;

  // The tree, max_vertices_ long; vertex 0 is the robot.
  Point* position_ = nullptr;
  int32_t* parent_ = nullptr;
  double* cost_ = nullptr;  // Path length from the root, pixels.
  double* gain_ = nullptr;
  int vertex_count_ = 0;
  // The previous best branch past the lookahead point, root side first.
  Point* kept_ = nullptr;
  int kept_count_ = 0;
  // max_nodes_ keys (squared distance << 32 | node) for the snap to the graph.
  uint64_t* node_key_ = nullptr;

  double best_gain_ = 0.0;
  Point lookahead_;
};

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_NBVP_PLANNER_H_
