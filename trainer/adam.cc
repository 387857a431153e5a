#include "trainer/adam.h"

#include <cmath>

namespace ariadne::trainer {

void Adam::Step(std::span<float> params, std::span<const float> grad) {
  ++steps_;
  const double correction1 = 1.0 - std::pow(beta1_, double(steps_));
  const double correction2 = 1.0 - std::pow(beta2_, double(steps_));
  const float step = float(learning_rate_ / correction1);
  const float b1 = float(beta1_), b2 = float(beta2_);
  const float root2 = float(std::sqrt(correction2)), eps = float(eps_);
  for (size_t i = 0; i < params.size(); ++i) {
    m_[i] = b1 * m_[i] + (1.0f - b1) * grad[i];
    v_[i] = b2 * v_[i] + (1.0f - b2) * grad[i] * grad[i];
    params[i] -= step * m_[i] / (std::sqrt(v_[i]) / root2 + eps);
  }
}

double ClipGradientNorm(std::span<float> grad, double max_norm) {
  double sum = 0.0;
  for (const float g : grad) sum += double(g) * g;
  const double norm = std::sqrt(sum);
  const double coefficient = max_norm / (norm + 1e-6);
  if (coefficient < 1.0) {
    for (float& g : grad) g = float(g * coefficient);
  }
  return norm;
}

}  // namespace ariadne::trainer
