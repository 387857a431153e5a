// One run of ariadne-evolve: antithetic evolution strategies
// (trainer/evolution_strategy.h) on the whole-episode objective, from a model
// file. Each iteration draws maps_per_iteration maps from each training
// folder, so that every folder (a map size, say) weighs alike, runs the
// centre and both members of every pair on each of them greedily, as the
// simulator evaluates "ariadne" (the policy behind the oscillation guard),
// and scores a pair by its members' cost difference relative to the centre's
// cost, averaged over the maps. The cost of an episode is its length, twice
// its length when it ended unfinished.
//
// The run is a pure function of (model, maps, settings, seed) for any thread
// count: the maps of iteration t are drawn from (seed, t) and every episode
// is deterministic. It writes OUT (the centre), OUT with .best.ariadne (the
// best evaluation so far), OUT.ckpt and OUT with .csv (one `iteration` row per
// iteration, one `eval` row per evaluation folder and evaluation).
#ifndef ARIADNE_TRAINER_EVOLUTION_RUN_H_
#define ARIADNE_TRAINER_EVOLUTION_RUN_H_

#include <cstdint>
#include <string>
#include <vector>

#include "trainer/evolution_strategy.h"

namespace ariadne::trainer {

struct EvolutionOptions {
  std::string init_model;  // The start: a model file (its network, observation and critic).
  std::string out_model;
  std::string resume;  // A checkpoint of the same settings; empty: from init_model.
  // Folders of .png maps of any size the model's observation takes; each
  // gives maps_per_iteration maps to every iteration.
  std::vector<std::string> train_maps;
  // Folders whose mean lengths select the best model (each relative to the
  // start's, averaged over the folders); none: no evaluation.
  std::vector<std::string> eval_maps;
  EvolutionSettings settings;
  int maps_per_iteration = 24;  // From each training folder.
  int eval_interval = 5;        // Iterations between evaluations.
  double hours = 1.0;           // Wall time of this run.
  int max_iterations = 0;       // In all, over resumes; 0: until the time is up.
  int checkpoint_seconds = 600;
  uint64_t seed = 1;
  int threads = 1;
  bool quiet = false;
};

enum class EvolutionOutcome { kOk = 0, kFailed = 1, kBadInput = 2 };

EvolutionOutcome RunEvolution(const EvolutionOptions& options, std::string* error);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_EVOLUTION_RUN_H_
