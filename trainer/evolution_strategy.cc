#include "trainer/evolution_strategy.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace ariadne::trainer {

bool AntitheticEs::Init(const ParameterLayout& layout, std::vector<float> center,
                        const EvolutionSettings& settings, uint64_t seed, std::string* error) {
  if (center.size() != layout.total()) {
    *error = "the weights have " + std::to_string(center.size()) + " values, the network " +
             std::to_string(layout.total());
    return false;
  }
  if (settings.pairs < 1 || !(settings.sigma > 0.0) || !(settings.learning_rate > 0.0)) {
    *error = "pairs must be at least 1 and sigma and the learning rate above 0";
    return false;
  }
  settings_ = settings;
  seed_ = seed;
  center_ = std::move(center);
  tuned_.clear();
  scales_.clear();
  for (int t = 0; t < layout.tensor_count(); ++t) {
    const std::string name = layout.spec(t).name;
    bool tuned = false;
    for (const std::string& prefix : settings.tuned_prefixes) {
      tuned = tuned || name.rfind(prefix, 0) == 0;
    }
    if (!tuned) continue;
    double squares = 0.0;
    for (size_t i = layout.offset(t); i < layout.offset(t) + layout.size(t); ++i) {
      squares += double(center_[i]) * center_[i];
    }
    // A tensor at zero (a fresh bias) still moves: by 1e-2 as if it were its RMS.
    const float rms = float(std::max(std::sqrt(squares / double(layout.size(t))), 1e-2));
    for (size_t i = layout.offset(t); i < layout.offset(t) + layout.size(t); ++i) {
      tuned_.push_back(uint32_t(i));
      scales_.push_back(rms);
    }
  }
  if (tuned_.empty()) {
    *error = "no tensor of the policy starts with a tuned prefix";
    return false;
  }
  adam_ = Adam(tuned_.size(), settings.learning_rate);
  iteration_ = 0;
  last_step_norm_ = 0.0;
  return true;
}

void AntitheticEs::DrawNoise(int pair, std::vector<float>* noise) const {
  // SplitMix64-style mixing, so that nearby (iteration, pair) give unrelated streams.
  uint64_t z = seed_ + 0x9e3779b97f4a7c15ull * uint64_t(iteration_ * 4096 + pair + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  std::mt19937_64 rng(z ^ (z >> 31));
  std::normal_distribution<float> normal(0.0f, 1.0f);
  noise->resize(tuned_.size());
  for (float& v : *noise) v = normal(rng);
}

std::vector<float> AntitheticEs::Member(int pair, int sign) const {
  std::vector<float> noise;
  DrawNoise(pair, &noise);
  std::vector<float> weights = center_;
  const float step = float(sign * settings_.sigma);
  for (size_t j = 0; j < tuned_.size(); ++j) weights[tuned_[j]] += step * scales_[j] * noise[j];
  return weights;
}

void AntitheticEs::Update(std::span<const double> scores) {
  // The antithetic estimate of the gradient of the expected score in RMS
  // units: sum_p score_p e_p / (2 pairs sigma), each score already the
  // difference of a pair. Adam descends: it gets the negated estimate.
  std::vector<float> loss_gradient(tuned_.size(), 0.0f), noise;
  for (int p = 0; p < settings_.pairs; ++p) {
    if (scores[p] == 0.0) continue;
    DrawNoise(p, &noise);
    const float w = float(scores[p] / (2.0 * settings_.pairs * settings_.sigma));
    for (size_t j = 0; j < tuned_.size(); ++j) loss_gradient[j] -= w * noise[j];
  }
  std::vector<float> step(tuned_.size(), 0.0f);
  adam_.Step(step, loss_gradient);
  double squares = 0.0;
  for (size_t j = 0; j < tuned_.size(); ++j) {
    center_[tuned_[j]] += scales_[j] * step[j];
    squares += double(step[j]) * step[j];
  }
  last_step_norm_ = std::sqrt(squares);
  ++iteration_;
}

AntitheticEs::State AntitheticEs::state() const {
  return {center_, scales_, adam_.first_moment(), adam_.second_moment(), iteration_, adam_.steps()};
}

bool AntitheticEs::Restore(const State& state, std::string* error) {
  if (state.center.size() != center_.size() || state.scales.size() != tuned_.size() ||
      state.first_moment.size() != tuned_.size() || state.second_moment.size() != tuned_.size()) {
    *error = "the checkpoint's weights do not fit this network and its tuned tensors";
    return false;
  }
  center_ = state.center;
  scales_ = state.scales;
  adam_.first_moment() = state.first_moment;
  adam_.second_moment() = state.second_moment;
  adam_.set_steps(state.adam_steps);
  iteration_ = state.iteration;
  return true;
}

}  // namespace ariadne::trainer
