#include "trainer/rollout_labeler.h"

#include <limits>

#include "ariadne/sim/episode_runner.h"

namespace ariadne::trainer {
namespace {

// Sums the rewards of a rollout.
class ReturnObserver final : public sim::EpisodeObserver {
 public:
  bool OnStep(const sim::Episode&, const sim::Decision&, const sim::StepResult& result) override {
    total += result.reward;
    return true;
  }
  double total = 0.0;
};

}  // namespace

bool RolloutLabeler::Label(const sim::Episode& state, std::vector<float>* q, std::string* error) {
  q->assign(k_, std::numeric_limits<float>::quiet_NaN());
  const ObservationBuilder& obs = state.observation();
  const auto list = obs.neighbors(obs.current_node());
  for (int a = 1; a < int(list.size()) && a < k_; ++a) {
    if (list[a] == 0) continue;  // Masked by the networks (the published quirk).
    Status s = clone_.CopyFrom(state);
    sim::StepResult first;
    if (s.ok()) s = clone_.Step(list[a], &first);
    ReturnObserver observer;
    if (s.ok() && !clone_.finished()) {
      const int before = clone_.steps();
      s = sim::RunEpisode(clone_, *base_, {}, &observer);
      rollout_steps_ += clone_.steps() - before;
    }
    if (!s.ok()) {
      *error = std::string("rollout of ") + base_->name() + ": " + s.message();
      return false;
    }
    (*q)[a] = float(first.reward + observer.total);
    ++rollouts_;
  }
  return true;
}

}  // namespace ariadne::trainer
