// The interface every graph planner implements, learned (PolicyGraphPlanner,
// "ariadne") or classical (ariadne/baselines/): given an observation someone
// else keeps (and the belief it was built from), pick the node the robot
// moves to next. A robot runs one through Planner (planner.h), which owns the
// observation and the deployment rules.
//
// Memory, one contract for every planner (and for Planner, ObservationBuilder
// and AttentionNetwork): `static size_t RequiredArenaBytes(...)` with Init()'s
// sizing arguments (0 when they are invalid), and
// `Init(..., std::span<std::byte> arena = {})`, which takes all memory from
// the caller's arena of at least that size (any alignment), or, when it is
// empty, in one allocation of that size; kCapacityExceeded for a smaller
// arena. Nothing is allocated after Init().
#ifndef ARIADNE_GRAPH_PLANNER_H_
#define ARIADNE_GRAPH_PLANNER_H_

#include <cstdint>
#include <span>

#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne {

class GraphPlanner {
 public:
  virtual ~GraphPlanner() = default;

  // A short stable name ("nearest", "utility10", ...), as tools accept it.
  virtual const char* name() const = 0;

  // Restarts per-episode state (random generators go back to their seed).
  virtual void Reset() {}

  // Writes the node to move to next. Graph planners return a neighbour of the
  // current node (not itself); a planner that moves off the graph (NBVP)
  // returns a node the robot sees along a clear straight line and says so in
  // MovesAlongGraph(). kFailedPrecondition when it finds nothing to explore.
  virtual Status Plan(const GridView& belief, const ObservationBuilder& observation,
                      int* next_node) = 0;

  virtual bool MovesAlongGraph() const { return true; }

  // The action distribution of the last Plan() call that ran one (the learned
  // policy's k log-probabilities and its mask over the current node's
  // neighbour list), valid until the next Plan(); empty for a planner
  // without one.
  virtual std::span<const float> log_probs() const { return {}; }
  virtual std::span<const uint8_t> action_mask() const { return {}; }
};

}  // namespace ariadne

#endif  // ARIADNE_GRAPH_PLANNER_H_
