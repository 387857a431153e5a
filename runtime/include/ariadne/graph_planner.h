// The interface every graph planner implements, learned (PolicyGraphPlanner,
// "ariadne") or classical (baselines/): given an observation someone else
// keeps (and the belief it was built from), pick the node the robot moves to
// next. A robot uses Planner (planner.h) instead, which owns the observation.
//
// Memory, for every planner: Init() takes all of it, sized by its arguments,
// and nothing is allocated after. The runtime's planners and their parts
// (Planner, PolicyGraphPlanner, ObservationBuilder, AttentionNetwork) also
// run in a caller's arena: `static size_t RequiredArenaBytes(...)` with
// Init()'s sizing arguments, and `Init(..., std::span<std::byte> arena = {})`,
// where an empty arena means one allocation of that size inside Init(). The
// classical baselines, which no firmware links, allocate inside Init() only.
#ifndef ARIADNE_GRAPH_PLANNER_H_
#define ARIADNE_GRAPH_PLANNER_H_

#include <cstdint>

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
};

}  // namespace ariadne

#endif  // ARIADNE_GRAPH_PLANNER_H_
