// The one episode loop (conventions, "one truth per fact"): ask the planner for
// the next node, step the episode there, tell an observer, until the episode
// is finished. The tools (explore, eval), the benches, the planner tests and
// the trainer's rollouts all drive episodes through RunEpisode().
//
// The move rule follows the planner: a planner whose MovesAlongGraph() is true
// moves along an edge of the robot's node (MoveRule::kAlongEdge); one that
// moves off the graph (NBVP, a replayed action list) along a clear straight
// line (MoveRule::kAlongClearLine).
//
// RunEpisode() allocates nothing: the cost of a run is the planner's and the
// episode's (and the observer's).
#ifndef ARIADNE_SIM_EPISODE_RUNNER_H_
#define ARIADNE_SIM_EPISODE_RUNNER_H_

#include <cstdint>

#include "ariadne/graph_planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/status.h"

namespace ariadne::sim {

struct RunOptions {
  // Calls planner.Reset() before the first decision, as for a new episode.
  // Off to go on from a state the planner has already seen part of.
  bool reset_planner = true;
  // At most this many steps in this call; 0: until the episode is finished.
  int max_steps = 0;
};

// One decision of a run.
struct Decision {
  int step = 0;          // The step this decision makes: episode.steps() + 1 before the move.
  int from = -1;         // The robot's node before the move.
  int target = -1;       // The node the planner chose; -1 when Plan() failed.
  double plan_ms = 0.0;  // Wall time of the Plan() call, in milliseconds.
};

// Why RunEpisode() returned.
enum class RunStop : uint8_t {
  kFinished = 0,      // episode.finished(): done or at the episode's step limit.
  kNoTarget = 1,      // Plan() returned kFailedPrecondition: nothing left to explore.
  kStepBudget = 2,    // RunOptions::max_steps steps were made in this call.
  kObserver = 3,      // An observer callback returned false.
  kPlannerError = 4,  // Plan() failed otherwise; RunEpisode() returns its status.
  kStepError = 5,     // Episode::Step() refused the target or failed; its status is returned.
};

struct RunReport {
  RunStop stop = RunStop::kFinished;
  // Plan()'s status for kNoTarget and kPlannerError, Step()'s for kStepError, else ok.
  Status status;
  // The last decision of the run, the failed one included (for kNoTarget and
  // kPlannerError its target is -1); step 0 when no decision was made.
  Decision last;
  int steps = 0;  // Steps made in this call.
};

// Sees every decision of a run. The episode it is given is the runner's; a
// callback must not step or reset it. Returning false stops the run
// (RunStop::kObserver) right after the callback.
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;

  // The planner chose `decision.target`; `episode` is still in the state the
  // planner saw (the move has not been made).
  virtual bool OnDecision(const Episode& /*episode*/, const Decision& /*decision*/) { return true; }
  // The move of `decision` was made: `episode` is in the new state and
  // `result` is the step's reward, distance and flags.
  virtual bool OnStep(const Episode& /*episode*/, const Decision& /*decision*/,
                      const StepResult& /*result*/) {
    return true;
  }
};

// Runs `episode`, which must have been Reset(), with `planner` from its
// current state until it is finished, the planner finds nothing to explore,
// `options.max_steps` steps were made, or `observer` (may be null) stops it.
// Returns ok for those ends and the failing status when Plan() fails with
// another code than kFailedPrecondition or Step() fails; `report` (may be
// null) says which end it was. kFailedPrecondition before Reset(),
// kInvalidArgument for a negative max_steps.
Status RunEpisode(Episode& episode, GraphPlanner& planner, const RunOptions& options = {},
                  EpisodeObserver* observer = nullptr, RunReport* report = nullptr);

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_EPISODE_RUNNER_H_
