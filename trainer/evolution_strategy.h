// Evolution strategies with antithetic pairs (Salimans et al., 2017) on a part
// of the policy, on the whole-episode objective. A greedy policy's
// mean length over a fixed set of maps is a deterministic function of its
// weights, so two policies compared on the same maps differ by the weights
// alone (common random numbers), and a pair theta + s e, theta - s e cancels
// what the maps share.
//
// Only the tensors whose names start with one of the tuned prefixes move
// (e.g. the decoder and the pointer). Each tuned tensor is perturbed in units
// of its own root-mean-square at the start, so that one sigma means the same
// relative change for a bias and a weight matrix. The noise of pair p of
// iteration t is drawn again from (seed, t, p) when the update needs it:
// nothing of it is stored.
#ifndef ARIADNE_TRAINER_EVOLUTION_STRATEGY_H_
#define ARIADNE_TRAINER_EVOLUTION_STRATEGY_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "trainer/adam.h"
#include "trainer/trainable_network.h"

namespace ariadne::trainer {

struct EvolutionSettings {
  std::vector<std::string> tuned_prefixes{"decoder.", "pointer."};
  int pairs = 8;                 // Antithetic pairs per iteration.
  double sigma = 0.03;           // Perturbation, in each tensor's start RMS.
  double learning_rate = 0.003;  // Adam's, in the same units.
};

class AntitheticEs {
 public:
  // `center`: the policy's flat weights in `layout`. False with a message when
  // no tensor matches the prefixes or a setting is out of range.
  bool Init(const ParameterLayout& layout, std::vector<float> center,
            const EvolutionSettings& settings, uint64_t seed, std::string* error);

  // The weights of pair `pair`'s member `sign` (+1 or -1) in this iteration.
  std::vector<float> Member(int pair, int sign) const;
  // One ascent step from the pairs' scores: score[p] is how much better
  // member +1 of pair p did than member -1 (any scale: shorter is better
  // means score = (cost(-) - cost(+)) / a common cost). Scores of size
  // settings.pairs; the iteration then advances.
  void Update(std::span<const double> scores);

  const std::vector<float>& center() const { return center_; }
  int64_t iteration() const { return iteration_; }
  size_t tuned_count() const { return tuned_.size(); }
  // The L2 norm of the last step, in RMS units (0 before the first).
  double last_step_norm() const { return last_step_norm_; }

  // For checkpoints: the state besides the settings and the seed.
  struct State {
    std::vector<float> center, scales, first_moment, second_moment;
    int64_t iteration = 0, adam_steps = 0;
  };
  State state() const;
  // False with a message when `state` does not fit the layout and settings of Init().
  bool Restore(const State& state, std::string* error);

 private:
  // Fills noise_ with pair `pair`'s unit Gaussian draws of this iteration.
  void DrawNoise(int pair, std::vector<float>* noise) const;

  EvolutionSettings settings_;
  uint64_t seed_ = 0;
  std::vector<float> center_;
  std::vector<uint32_t> tuned_;  // Indices into center_ of the tuned weights.
  std::vector<float> scales_;    // Per tuned weight: its tensor's start RMS.
  Adam adam_;
  int64_t iteration_ = 0;
  double last_step_norm_ = 0.0;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_EVOLUTION_STRATEGY_H_
