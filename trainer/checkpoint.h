// Training checkpoints: the learnt state (weights of the policy, both critics
// and their targets, every optimiser's moments, the temperature), the
// counters and the random generator, but not the replay buffer, so that a
// checkpoint stays small enough to commit now and then. Written
// atomically (a temporary file renamed over the old one), so a run killed at
// any moment leaves the previous checkpoint or the new one, never half of one.
#ifndef ARIADNE_TRAINER_CHECKPOINT_H_
#define ARIADNE_TRAINER_CHECKPOINT_H_

#include <cstdint>
#include <string>

#include "trainer/discrete_sac.h"
#include "trainer/train_config.h"

namespace ariadne::trainer {

struct TrainingProgress {
  int64_t episodes = 0;    // SAC episodes collected (the warm start's not counted).
  int64_t decisions = 0;   // Decisions of those episodes.
  int64_t iterations = 0;  // SAC gradient iterations.
  double seconds = 0.0;    // Wall time spent training, over all runs.
  bool clone_done = false; // The behaviour-cloning warm start is behind us.
  // The lowest mean dev length of the greedy evaluations so far (OUT.best.ariadne).
  double best_eval_length = 1e300;
};

struct Checkpoint {
  std::string config_name;
  std::string config_json;
  uint64_t seed = 0;
  TrainingProgress progress;
  std::string rng;  // The run's std::mt19937_64, as its stream operator writes it.
};

// Writes `checkpoint` and `sac`'s state to `path` atomically.
bool WriteCheckpoint(const std::string& path, const Checkpoint& checkpoint, const DiscreteSac& sac,
                     std::string* error);

// Reads a checkpoint of `config` into `checkpoint` and `sac`, whose network
// must have the checkpoint's sizes. False with a message for an unreadable,
// truncated, corrupt (checksum) or foreign file, one of another format, one
// whose configuration differs from `config` in any field (the message lists
// them), one whose counters are out of range, or one whose sizes do not
// match `sac`.
bool ReadCheckpoint(const std::string& path, const TrainConfig& config, Checkpoint* checkpoint,
                    DiscreteSac* sac, std::string* error);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_CHECKPOINT_H_
