// Collection: runs exploration episodes with a planner acting (the current
// policy, sampled, or a classical expert) and records what the learner needs,
// optionally with rollout-labelled Q values (trainer/rollout_labeler.h).
#ifndef ARIADNE_TRAINER_EPISODE_COLLECTOR_H_
#define ARIADNE_TRAINER_EPISODE_COLLECTOR_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ariadne/graph_planner.h"
#include "ariadne/model.h"
#include "ariadne/sim/episode.h"
#include "trainer/episode_record.h"

namespace ariadne::trainer {

class RolloutLabeler;

// Policy weights as a runtime model file, so that episodes run the exact
// inference code a robot runs. Immutable once built; shared by workers.
class PolicySnapshot {
 public:
  // False with a message if the weights do not make a valid model.
  bool Build(const NetworkConfig& network, const ObservationConfig& observation, int sensor_range,
             std::span<const float> policy, uint64_t version, std::string* error);
  // The policy of this snapshot (which must outlive it) alone, greedy or
  // sampling with a generator seeded by `seed`: its own choices, loops
  // included, as collection labels them. `max_nodes`: the graph capacity of
  // the map it acts on (0: the model's own).
  std::unique_ptr<GraphPlanner> MakeActor(bool greedy, uint64_t seed, std::string* error,
                                          int max_nodes = 0) const;
  // The snapshot as the simulator evaluates "ariadne" (greedy, behind the
  // oscillation guard: planner_registry.h's MakeLearnedPlanner()).
  std::unique_ptr<GraphPlanner> MakeEvaluatedPlanner(std::string* error, int max_nodes = 0) const;
  uint64_t version() const { return version_; }
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  const Model& model() const { return model_; }

 private:
  std::vector<uint8_t> bytes_;
  Model model_;
  uint64_t version_ = 0;
};

// The index of `node` in `observation`'s list for the current node that the
// networks would act with, or -1 when the networks cannot take it (not in
// the first k entries, the node itself, or node 0: the published mask).
int ActionIndex(const ObservationBuilder& observation, int node);

struct CollectOptions {
  sim::EpisodeConfig episode;
  // Share of decisions whose actions are all rollout-labelled (needs a
  // labeler): their critic targets, and their policy targets too when
  // rollouts_teach_policy.
  double label_fraction = 0.0;
  bool rollouts_teach_policy = false;
  // Conservative improvement: a labelled decision keeps only its taken
  // action's label (imitation then keeps the actor's choice) unless another
  // action's rollout return beats it by at least this much (0: off). Most
  // decisions are near-ties under the true map; a soft target over the tied
  // actions would spread the policy where the rollouts show no gain.
  double label_margin = 0.0;
  // DAgger (Ross et al., AISTATS 2011): at every decision of the actor's
  // episode this planner (which must outlive the call) is asked too, and its
  // choice becomes the policy target: 0 for its action, NaN for the others,
  // which label imitation turns into cloning on the actor's own states.
  // Null: off.
  GraphPlanner* expert = nullptr;
  // Record every state's privileged (ground-truth) features for the critic.
  bool privileged = false;
  // Record every state's graph on the true map for the critics
  // (ground_truth_graph.h): EpisodeRecord::critic_states.
  bool ground_truth_critic = false;
};

// Runs one episode on `truth` with `actor` and records it. `labeler` may be
// null. `seed` drives the labelling draws. False with a message if the
// episode could not start or a planner failed.
bool CollectEpisode(const sim::GroundTruth& truth, GraphPlanner& actor,
                    const CollectOptions& options, RolloutLabeler* labeler, uint64_t seed,
                    EpisodeRecord* out, std::string* error);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_EPISODE_COLLECTOR_H_
