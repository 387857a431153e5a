// Training configurations. A TrainConfig names its three choices (what the
// policy learns from: SacConfig::policy_objective; where labels come from:
// label_source; what the critics see: SacConfig::critic_input) and the
// numbers of each; Validate() refuses combinations that make no sense.
//
// The named configurations are one table (TrainConfigTable()): each entry
// derives from another and says what it changes. `paper` is the published
// setting (../shared/docs/reference-setting.md, "Training"); the others are
// the ones that made the shipped model, and `smoke`. Experiments that did not
// help are recorded in docs/training.md as `--set` overrides with their
// measured outcome, not kept here.
#ifndef ARIADNE_TRAINER_TRAIN_CONFIG_H_
#define ARIADNE_TRAINER_TRAIN_CONFIG_H_

#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/sim/map_generator.h"
#include "trainer/discrete_sac.h"

namespace ariadne::trainer {

// Where the labels of collected decisions come from (StepRecord's targets).
enum class LabelSource {
  kNone,
  // Simulator rollouts of base_planner after each action (rollout_labeler.h),
  // on label_fraction of the decisions: critic targets, and policy targets
  // when the policy objective imitates.
  kRollouts,
  // DAgger (Ross, Gordon and Bagnell, AISTATS 2011): `expert` is asked at
  // every decision of the policy's own episode; its choice is a policy
  // target only.
  kExpert,
};

enum class ObservationSetting {
  kPublished,  // ObservationConfig's defaults: the paper's window.
  kScaleFree,  // sim::ScaleFreeObservation(): maps of any size.
};

struct TrainConfig {
  std::string name;
  NetworkConfig network;
  SacConfig sac;
  // Replay and schedule (published: 10,000 steps, learning from 2,000, 8
  // iterations after each finished episode).
  int replay_capacity = 10000;
  int warmup_steps = 2000;
  int updates_per_episode = 8;
  // Maps: the DungeonMaps training folder and generated maps of `levels`,
  // drawn with probability generated_fraction.
  std::vector<sim::MapLevel> levels{sim::MapLevel::kEasy, sim::MapLevel::kMedium,
                                    sim::MapLevel::kComplex};
  double generated_fraction = 0.0;
  // Behaviour-cloning warm start (0 episodes: off): `expert` runs
  // clone_episodes episodes whose transitions fill the replay, each taken
  // action a policy target and its return-to-go a critic target; then
  // clone_iterations steps of -log pi(expert action).
  std::string expert = "tare_local";
  // The expert (warm start and DAgger) on maps of another size than the
  // paper's ("": `expert` everywhere): the best classical planner at each
  // scale differs (docs/results.md: TARE Local on the paper's maps, Utility 25
  // from 4x up).
  std::string large_map_expert;
  int clone_episodes = 0;
  int clone_iterations = 0;
  LabelSource label_source = LabelSource::kNone;
  // kRollouts: the share of decisions labelled, and the planner that rolls
  // out ("policy": the current policy, greedy; else a classical planner).
  double label_fraction = 0.0;
  std::string base_planner = "utility10";
  // kRollouts: a label keeps only the taken action's value unless another
  // action beats it by this return (CollectOptions::label_margin; 0: off).
  double label_margin = 0.0;
  // Collection acts greedily (argmax) in place of sampling the policy: the
  // labelled states are then the states the evaluated (greedy) policy visits.
  bool collect_greedy = false;
  // The critics learn every taken action's return-to-go in the collected
  // episode (Monte Carlo: no bootstrapping from their own targets), where no
  // label gives its targets; the published target is r + V(s').
  bool monte_carlo_critic = false;
  // The observation the model is trained in and records.
  ObservationSetting observation = ObservationSetting::kPublished;
  // Operations.
  int eval_interval_episodes = 100;  // Greedy evaluation on the dev maps.
  int eval_maps = 10;
  // The critic probe (critic_probe.h): one `expert` episode on each of the
  // first critic_probe_maps dev maps, a quarter of its decisions labelled
  // with base_planner's rollouts, measured at every evaluation (0: off).
  int critic_probe_maps = 0;
  int checkpoint_interval_seconds = 600;
  double default_hours = 24.0;
  int max_episodes = 0;  // 0: until the time is up.

  // True when the fields make a coherent run; else false with a message that
  // names the fields.
  bool Validate(std::string* error) const;
  // `observation` on a 640 x 480 training map.
  ObservationConfig Observation() const;
  // Every field as JSON (the model file's provenance, the checkpoint's record
  // of the run), and back: FromJson needs every field and refuses unknown ones.
  std::string ToJson() const;
  static bool FromJson(const std::string& json, TrainConfig* out, std::string* error);
};

// A named configuration: `base`'s (empty: TrainConfig's defaults) with `changes`.
struct NamedTrainConfig {
  const char* name;
  const char* base;
  const char* summary;  // One line: what it is for and what differs from its base.
  void (*changes)(TrainConfig&);
};

// The named configurations, each after the one it derives from.
const std::vector<NamedTrainConfig>& TrainConfigTable();
// The table's names, in its order.
std::vector<std::string> TrainConfigNames();
// False for an unknown name.
bool TrainConfigByName(const std::string& name, TrainConfig* out);

// Sets one field from `assignment`, "path=value" with path a ToJson() key
// ("label_source", "sac.policy_learning_rate", "levels" as a comma list).
// False with a message for an unknown field or a value of the wrong type.
bool ApplyOverride(const std::string& assignment, TrainConfig* config, std::string* error);

// The fields (ToJson() paths) whose values differ between two configs'
// JSON, each as "path: a -> b"; a field only one of them has counts too.
std::vector<std::string> ConfigDifferences(const std::string& json_a, const std::string& json_b);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_TRAIN_CONFIG_H_
