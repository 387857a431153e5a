// Critic targets from simulator rollouts (a lever of trainer/README.md): the simulator
// knows the ground truth, so each candidate action of a state is scored by
// cloning the episode, taking the action, and rolling a base planner out to
// the end of the episode. The label is the return from there (the rewards of
// ../shared/docs/reference-setting.md, gamma 1), i.e. the base planner's Q(s, a) under the
// true map. A critic that sees only the observation and regresses onto these
// learns their expectation given the observation: one step of policy
// improvement over the base planner (see ../shared/docs/training-headroom.md).
#ifndef ARIADNE_TRAINER_ROLLOUT_LABELER_H_
#define ARIADNE_TRAINER_ROLLOUT_LABELER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/graph_planner.h"
#include "ariadne/sim/episode.h"

namespace ariadne::trainer {

class RolloutLabeler {
 public:
  // `base` (which must outlive the labeler) rolls out after each action; `k`
  // is the network's action count.
  RolloutLabeler(GraphPlanner* base, int k) : base_(base), k_(k) {}
  void set_base(GraphPlanner* base) { base_ = base; }

  // q: k values; entry a is the return after taking action a of `state`'s
  // current node and following the base planner, NaN for actions the
  // networks mask. False with a message if a rollout failed.
  bool Label(const sim::Episode& state, std::vector<float>* q, std::string* error);

  int64_t rollouts() const { return rollouts_; }
  int64_t rollout_steps() const { return rollout_steps_; }

 private:
  GraphPlanner* base_;
  int k_;
  sim::Episode clone_;
  int64_t rollouts_ = 0;
  int64_t rollout_steps_ = 0;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_ROLLOUT_LABELER_H_
