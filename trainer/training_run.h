// One training run of ariadne-train: the warm start, then SAC with episode
// collection, evaluation, logs, curves and checkpoints, until the time or
// the episode budget is spent; then the model file.
//
// With one thread every step happens in order on the calling thread and the
// run is a pure function of (config, seed, maps). With more, threads - 1
// workers collect episodes with the latest policy while the calling thread
// learns from each episode as it arrives (as the published trainer's
// workers do), which no longer fixes the order. Distributed (mpirun, see
// trainer/mpi_collection.h), the learner also takes the episodes of
// collector ranks, each of which runs RunCollection().
#ifndef ARIADNE_TRAINER_TRAINING_RUN_H_
#define ARIADNE_TRAINER_TRAINING_RUN_H_

#include <cstdint>
#include <string>

#include "trainer/remote_collection.h"
#include "trainer/train_config.h"

namespace ariadne::trainer {

struct TrainOptions {
  TrainConfig config;
  std::string out_model;       // The model file written at the end.
  std::string resume;          // A checkpoint to go on from; empty: a fresh run.
  std::string init_model;      // Weights to start from (no warm start); ignored on resume.
  std::string checkpoint;      // Where checkpoints go; empty: out_model + ".ckpt".
  std::string log_csv;         // Empty: out_model with .csv for its extension.
  std::string curve_png;       // Empty: out_model with .png for its extension.
  std::string train_maps;      // DungeonMaps training folder; empty: generated maps only.
  std::string eval_maps;       // Dev maps for the greedy evaluation; empty: none.
  double hours = 0.0;          // Wall-time budget of this run; 0: the config's.
  int max_episodes = -1;       // -1: the config's; 0: no limit.
  int checkpoint_seconds = 0;  // Between checkpoints; 0: the config's.
  uint64_t seed = 1;
  int threads = 1;
  // A collector rank that has sent this many episodes on one snapshot (so
  // its weights are at least as many versions behind the learner's) waits
  // for a newer one.
  int max_staleness = 8;
  bool quiet = false;  // No progress lines.
};

enum class TrainOutcome { kOk = 0, kFailed = 1, kBadInput = 2 };

// `options` with the empty output paths set to their defaults (checkpoint,
// log, curve beside out_model).
TrainOptions WithDefaultPaths(const TrainOptions& options);
// The model of the best dev evaluation, written beside out_model.
std::string BestModelPath(const std::string& out_model);

// Runs the training; a message in `error` for anything but kOk. `remote`:
// the collector ranks' episodes, beside the local workers' (null: none).
TrainOutcome RunTraining(const TrainOptions& options, std::string* error,
                         LearnerLink* remote = nullptr);
// A collector rank: collects with options.threads workers on the snapshots
// `link` brings and sends the episodes back until the learner says stop.
// Writes no file.
TrainOutcome RunCollection(const TrainOptions& options, CollectorLink& link, std::string* error);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_TRAINING_RUN_H_
