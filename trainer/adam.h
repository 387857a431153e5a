// Adam (Kingma and Ba, 2015) as torch.optim.Adam with its defaults (betas
// 0.9 / 0.999, eps 1e-8, no weight decay), over one flat parameter vector,
// and gradient clipping by global norm as torch.nn.utils.clip_grad_norm_.
#ifndef ARIADNE_TRAINER_ADAM_H_
#define ARIADNE_TRAINER_ADAM_H_

#include <cstdint>
#include <span>
#include <vector>

namespace ariadne::trainer {

class Adam {
 public:
  Adam() = default;
  Adam(size_t size, double learning_rate) : learning_rate_(learning_rate), m_(size), v_(size) {}

  // One update of `params` with `grad`.
  void Step(std::span<float> params, std::span<const float> grad);

  double learning_rate() const { return learning_rate_; }
  int64_t steps() const { return steps_; }
  // The moments, for checkpoints.
  std::vector<float>& first_moment() { return m_; }
  std::vector<float>& second_moment() { return v_; }
  const std::vector<float>& first_moment() const { return m_; }
  const std::vector<float>& second_moment() const { return v_; }
  void set_steps(int64_t steps) { steps_ = steps; }

 private:
  double learning_rate_ = 1e-3;
  double beta1_ = 0.9, beta2_ = 0.999, eps_ = 1e-8;
  int64_t steps_ = 0;
  std::vector<float> m_, v_;
};

// Scales `grad` so that its L2 norm is at most `max_norm`; returns the norm before.
double ClipGradientNorm(std::span<float> grad, double max_norm);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_ADAM_H_
