// The losses of discrete soft actor-critic as the published ARiADNE trainer
// computes them (../shared/docs/reference-setting.md, "Training"; Christodoulou 2019), on
// batches of graphs x k network outputs. Each returns the loss and writes its
// gradient with respect to the network output it trains; masked actions
// (mask 1) take no part. Templated so the gradient tests run in double.
#ifndef ARIADNE_TRAINER_SAC_LOSSES_H_
#define ARIADNE_TRAINER_SAC_LOSSES_H_

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>

namespace ariadne::trainer {

// Policy: mean_b sum_a pi_a (alpha log pi_a - Q_a), Q from the critics (held
// fixed). d / d log pi_a = pi_a (alpha (log pi_a + 1) - Q_a) / B.
template <typename T>
T PolicyLoss(std::span<const T> logp, std::span<const T> q, std::span<const uint8_t> mask, int k,
             T alpha, std::span<T> d_logp) {
  const size_t graphs = logp.size() / k;
  T loss = 0;
  for (size_t i = 0; i < logp.size(); ++i) {
    d_logp[i] = 0;
    if (mask[i]) continue;
    const T pi = std::exp(logp[i]);
    loss += pi * (alpha * logp[i] - q[i]);
    d_logp[i] = pi * (alpha * (logp[i] + 1) - q[i]) / T(graphs);
  }
  return loss / T(graphs);
}

// Behaviour cloning: mean_b -log pi(expert action).
template <typename T>
T CloneLoss(std::span<const T> logp, std::span<const int32_t> action, int k, std::span<T> d_logp) {
  const size_t graphs = action.size();
  T loss = 0;
  for (size_t i = 0; i < d_logp.size(); ++i) d_logp[i] = 0;
  for (size_t b = 0; b < graphs; ++b) {
    loss -= logp[b * k + action[b]];
    d_logp[b * k + action[b]] = -T(1) / T(graphs);
  }
  return loss / T(graphs);
}

// Soft imitation of one graph's labels: -sum_a p*_a log pi_a with
// p* = softmax(label / temperature) over the actions whose label is a number.
// Writes d / d log pi (scaled by 1 / graphs) into d_logp and returns the loss.
template <typename T>
T LabelImitationLoss(const T* logp, const float* label, int k, T temperature, size_t graphs,
                     T* d_logp) {
  T top = -std::numeric_limits<T>::infinity();
  for (int a = 0; a < k; ++a) {
    if (!std::isnan(label[a])) top = std::max(top, T(label[a]) / temperature);
  }
  T sum = 0;
  for (int a = 0; a < k; ++a) {
    if (!std::isnan(label[a])) sum += std::exp(T(label[a]) / temperature - top);
  }
  T loss = 0;
  for (int a = 0; a < k; ++a) {
    d_logp[a] = 0;
    if (std::isnan(label[a])) continue;
    const T target = std::exp(T(label[a]) / temperature - top) / sum;
    loss -= target * logp[a];
    d_logp[a] = -target / T(graphs);
  }
  return loss / T(graphs);
}

// Critic: mean squared error of Q(s, a) against `target` over the entries
// with weight 1 in `use` (the taken action, or every rollout-labelled action),
// as torch's MSELoss (mean over the entries used).
template <typename T>
T CriticLoss(std::span<const T> q, std::span<const T> target, std::span<const uint8_t> use,
             std::span<T> d_q) {
  size_t count = 0;
  for (const uint8_t u : use) count += u;
  T loss = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    d_q[i] = 0;
    if (!use[i] || count == 0) continue;
    const T e = q[i] - target[i];
    loss += e * e;
    d_q[i] = 2 * e / T(count);
  }
  return count == 0 ? T(0) : loss / T(count);
}

// The soft state value sum_a pi_a (Q_a - alpha log pi_a) of one graph's k actions.
template <typename T>
T SoftValue(const T* logp, const T* q, const uint8_t* mask, int k, T alpha) {
  T value = 0;
  for (int a = 0; a < k; ++a) {
    if (!mask[a]) value += std::exp(logp[a]) * (q[a] - alpha * logp[a]);
  }
  return value;
}

// sum_a pi_a log pi_a of one graph (the negative entropy the published
// temperature loss uses).
template <typename T>
T NegativeEntropy(const T* logp, const uint8_t* mask, int k) {
  T sum = 0;
  for (int a = 0; a < k; ++a) {
    if (!mask[a]) sum += std::exp(logp[a]) * logp[a];
  }
  return sum;
}

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_SAC_LOSSES_H_
