// The critics' error on held-out rollout returns, so that a critic-based run
// that fails says whether its critic could tell the actions apart. SAC's
// policy follows the critics' differences between the actions of a state; a
// probe labels decisions of held-out episodes with the return of every action
// (a rollout of a classical planner after it, rollout_labeler.h) once, and
// measures the first critic against them at every evaluation.
#ifndef ARIADNE_TRAINER_CRITIC_PROBE_H_
#define ARIADNE_TRAINER_CRITIC_PROBE_H_

#include <memory>
#include <string>
#include <vector>

#include "ariadne/sim/episode.h"
#include "trainer/discrete_sac.h"
#include "trainer/replay_buffer.h"

namespace ariadne::trainer {

struct CriticProbeStats {
  int states = 0;  // Labelled decisions with two or more labelled actions.
  // RMS over their labelled actions of (Q_a - mean Q) - (G_a - mean G), the
  // means over the state's labelled actions: the differences the policy
  // follows, with what the actions share taken away.
  double centered_rmse = 0.0;
  // Share of those states whose highest-Q labelled action has the highest
  // rollout return (ties count).
  double best_agreement = 0.0;
  // Mean of Q_a - G_a over the labelled actions: the value's offset (SAC's
  // soft Q also counts the entropy bonus the returns lack).
  double value_bias = 0.0;
  // What a critic that knew nothing of the actions would score: the RMS of
  // G_a - mean G (its centred error when it gives every action the same
  // value), and the expected agreement of a best action picked at random.
  double label_spread = 0.0;
  double chance_agreement = 0.0;
};

// One episode of `actor_name` on each map, a `label_fraction` of its
// decisions labelled with rollouts of `base_name`, each transition with the
// graphs the critics take (`collect` says which), into `out`, which must
// have room for them all. False with a message when a planner or an episode
// failed or the probe does not fit.
bool CollectCriticProbe(const std::vector<std::shared_ptr<const sim::GroundTruth>>& maps,
                        const std::string& actor_name, const std::string& base_name,
                        double label_fraction, const sim::EpisodeConfig& episode, bool privileged,
                        bool ground_truth_critic, uint64_t seed, ReplayBuffer* out,
                        std::string* error);

// The first critic of `sac` on the probe's labelled decisions.
CriticProbeStats MeasureCritic(const ReplayBuffer& probe, DiscreteSac& sac);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_CRITIC_PROBE_H_
