// The interface every exploration planner implements, learned or classical
// (issue #4): given the current observation (and the belief it was built
// from), pick the node the robot moves to next. Planners take all their memory
// in Init-like calls and never allocate in Plan().
#ifndef ARIADNE_EXPLORATION_PLANNER_H_
#define ARIADNE_EXPLORATION_PLANNER_H_

#include <cstdint>

#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/status.h"

namespace ariadne {

class ExplorationPlanner {
 public:
  virtual ~ExplorationPlanner() = default;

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

#endif  // ARIADNE_EXPLORATION_PLANNER_H_
