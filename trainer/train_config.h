// Named training configurations: `paper` (the published sizes and values,
// reference-setting.md "Training"), `fast` (a smaller network and faster
// learning rates, with the levers on, sized to learn in hours on 2 cores) and
// `fast-pi` (the `fast` network trained by approximate policy iteration:
// a longer clone, every decision rollout-labelled, greedy collection),
// `fast-dagger` (the same clone, then DAgger with the expert), the
// fine-tuning rounds on a model given with --init, `fast-dagger-ft` (DAgger)
// and `fast-pi-ft` (rollouts with the model as its own base planner), and
// `smoke` (a tiny run that exercises everything in under 5 minutes).
#ifndef ARIADNE_TRAINER_TRAIN_CONFIG_H_
#define ARIADNE_TRAINER_TRAIN_CONFIG_H_

#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/sim/map_generator.h"
#include "trainer/discrete_sac.h"

namespace ariadne::trainer {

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
  // Lever: behaviour-cloning warm start from a classical planner's episodes
  // (0 episodes: off). Their transitions also fill the replay buffer, with
  // the expert's return-to-go as the label of the taken action.
  std::string expert = "tare_local";
  int clone_episodes = 0;
  int clone_iterations = 0;
  // Lever: rollout-labelled critic targets for this share of decisions (0: off).
  // base_planner "policy" rolls out the current policy (greedy), else a
  // classical planner by name.
  double label_fraction = 0.0;
  std::string base_planner = "utility10";
  // Rollout labels keep only the taken action's unless another action beats
  // it by this return (CollectOptions::label_margin; 0: off).
  double label_margin = 0.0;
  // Collection acts greedily (argmax) in place of sampling the policy: the
  // labelled states are then the states the evaluated policy visits (DAgger).
  bool collect_greedy = false;
  // Lever DAgger: every collected decision is labelled with the expert's
  // choice (episode_collector.h), in place of rollout labels.
  bool dagger = false;
  // The policy learns by label imitation alone (DiscreteSac::ImitationStep):
  // no critic or temperature updates, in the warm start nor after it. Needs
  // label_imitation_temperature > 0; the model file's critic stays untrained.
  bool imitation_only = false;
  // Operations.
  int eval_interval_episodes = 100;  // Greedy evaluation on the dev maps.
  int eval_maps = 10;
  int checkpoint_interval_seconds = 600;
  double default_hours = 24.0;
  int max_episodes = 0;  // 0: until the time is up.

  // The config as JSON, for logs and the model file's provenance.
  std::string ToJson() const;
};

// The names TrainConfigByName() takes.
std::vector<std::string> TrainConfigNames();
// False for an unknown name.
bool TrainConfigByName(const std::string& name, TrainConfig* out);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_TRAIN_CONFIG_H_
