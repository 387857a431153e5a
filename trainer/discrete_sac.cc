#include "trainer/discrete_sac.h"

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "trainer/parameters.h"
#include "trainer/privileged_features.h"
#include "trainer/sac_losses.h"

namespace ariadne::trainer {

namespace {

NetworkConfig CriticNetwork(NetworkConfig network, const SacConfig& config) {
  if (config.privileged_critic()) network.input_dim += kPrivilegedFeatureDim;
  return network;
}

}  // namespace

DiscreteSac::DiscreteSac(const NetworkConfig& network, const SacConfig& config, uint64_t seed)
    : network_(network),
      critic_network_(CriticNetwork(network, config)),
      config_(config),
      policy_net_(network, NetworkRole::kPolicy),
      critic1_net_(critic_network_, NetworkRole::kCritic),
      critic2_net_(critic_network_, NetworkRole::kCritic),
      target_net_(critic_network_, NetworkRole::kCritic) {
  state_.policy = InitParameters(network, NetworkRole::kPolicy, seed);
  state_.critic1 = InitParameters(critic_network_, NetworkRole::kCritic, seed);
  state_.critic2 =
      InitParameters(critic_network_, NetworkRole::kCritic, seed + 0x9e3779b97f4a7c15ull);
  state_.target1 = state_.critic1;
  state_.target2 = state_.critic2;
  state_.policy_adam = Adam(state_.policy.size(), config.policy_learning_rate);
  state_.critic1_adam = Adam(state_.critic1.size(), config.critic_learning_rate);
  state_.critic2_adam = Adam(state_.critic2.size(), config.critic_learning_rate);
  state_.alpha_adam = Adam(1, config.alpha_learning_rate);
  state_.clone_adam = Adam(state_.policy.size(), config.clone_learning_rate);
  state_.log_alpha = {float(config.initial_log_alpha)};
}

void DiscreteSac::CriticValues(const TransitionBatch& batch, std::vector<float>* q,
                               std::vector<uint8_t>* mask) {
  const GraphBatch& states = batch.has_critic_graphs() ? batch.critic_state : batch.state;
  Split(states, omp_get_max_threads(), &critic_states_);
  q->resize(size_t(states.graphs()) * network_.k);
  critic1_net_.Forward(state_.critic1, critic_states_, *q);
  *mask = critic1_net_.mask();
}

double DiscreteSac::alpha() const { return std::exp(double(state_.log_alpha[0])); }

void DiscreteSac::SplitStates(const GraphBatch& states, const GraphBatch* next_states) {
  const int parts = omp_get_max_threads();
  Split(states, parts, &states_);
  if (next_states != nullptr) Split(*next_states, parts, &next_states_);
}

void DiscreteSac::CriticStep(DataParallelNetwork& net, std::vector<float>& params, Adam& adam,
                             const SplitBatch& states, std::span<const float> q,
                             std::span<const float> target, std::span<const uint8_t> use,
                             SacStats* stats) {
  d_out_.resize(q.size());
  stats->critic_loss += 0.5 * CriticLoss<float>(q, target, use, d_out_);
  grad_.assign(params.size(), 0.0f);
  net.Backward(params, states, d_out_, grad_);
  stats->critic_grad_norm =
      std::max(stats->critic_grad_norm, ClipGradientNorm(grad_, config_.critic_clip_norm));
  adam.Step(params, grad_);
}

SacStats DiscreteSac::Learn(const TransitionBatch& batch) {
  return config_.policy_objective == PolicyObjective::kImitationOnly ? ImitationStep(batch)
                                                                     : Update(batch);
}

SacStats DiscreteSac::Update(const TransitionBatch& batch, bool update_policy) {
  SacStats stats;
  const int k = network_.k;
  const int graphs = batch.state.graphs();
  const size_t outputs = size_t(graphs) * k;
  const float alpha = float(this->alpha());
  logp_.resize(outputs);
  q1_.resize(outputs);
  q2_.resize(outputs);
  SplitStates(batch.state, &batch.next_state);
  // The critics' graphs: the policy's, or the truth's (ground_truth_graph.h),
  // whose robot's node lists the policy's actions in the policy's order.
  const bool truth = batch.has_critic_graphs();
  if (truth) {
    const int parts = omp_get_max_threads();
    Split(batch.critic_state, parts, &critic_states_);
    Split(batch.critic_next_state, parts, &critic_next_states_);
  }
  const SplitBatch& critic_states = truth ? critic_states_ : states_;
  const SplitBatch& critic_next_states = truth ? critic_next_states_ : next_states_;
  policy_net_.Forward(state_.policy, states_, logp_);
  // The state's mask, kept: the policy's next-state pass below overwrites it.
  // The truth's graph masks the same actions (its node 0 is the policy's).
  state_mask_ = policy_net_.mask();
  const std::vector<uint8_t>& mask = state_mask_;
  critic1_net_.Forward(state_.critic1, critic_states, q1_);
  critic2_net_.Forward(state_.critic2, critic_states, q2_);
  // Backward costs about twice the forward pass: 3x for each trained network.
  stats.flops = 3.0 * (policy_net_.forward_flops() + 2.0 * critic1_net_.forward_flops());

  // Policy: follow min(Q1, Q2).
  q_min_.resize(outputs);
  for (size_t i = 0; i < outputs; ++i) q_min_[i] = std::min(q1_[i], q2_[i]);
  d_out_.resize(outputs);
  stats.policy_loss = PolicyLoss<float>(logp_, q_min_, mask, k, alpha, d_out_);
  if (config_.policy_objective == PolicyObjective::kSacAndLabelImitation &&
      batch.any_policy_target) {
    const float temperature = float(config_.label_imitation_temperature);
    for (int b = 0; b < graphs; ++b) {
      const size_t row = size_t(b) * k;
      const float* label = batch.policy_target.data() + row;
      if (std::all_of(label, label + k, [](float v) { return std::isnan(v); })) continue;
      LabelImitationLoss<float>(logp_.data() + row, label, k, temperature, size_t(graphs),
                                d_out_.data() + row);
    }
  }
  if (update_policy) {
    grad_.assign(state_.policy.size(), 0.0f);
    policy_net_.Backward(state_.policy, states_, d_out_, grad_);
    stats.policy_grad_norm = ClipGradientNorm(grad_, config_.policy_clip_norm);
    state_.policy_adam.Step(state_.policy, grad_);
  }
  double negative_entropy = 0.0;
  for (int b = 0; b < graphs; ++b) {
    negative_entropy += NegativeEntropy(logp_.data() + size_t(b) * k, mask.data() + size_t(b) * k, k);
  }
  negative_entropy /= graphs;
  stats.entropy = -negative_entropy;

  // Critic targets: r + gamma (1 - done) V(s') under the updated policy and
  // the target critics, on the taken action; or the rollout labels.
  next_logp_.resize(outputs);
  next_q1_.resize(outputs);
  next_q2_.resize(outputs);
  policy_net_.Forward(state_.policy, next_states_, next_logp_);
  target_net_.Forward(state_.target1, critic_next_states, next_q1_);
  target_net_.Forward(state_.target2, critic_next_states, next_q2_);
  stats.flops += policy_net_.forward_flops() + 2.0 * target_net_.forward_flops();
  const std::vector<uint8_t>& next_mask = policy_net_.mask();
  std::vector<float>& target = target_;
  target.assign(outputs, 0.0f);
  use_.assign(outputs, 0);
  double taken_q = 0.0;
  for (int b = 0; b < graphs; ++b) {
    const size_t row = size_t(b) * k;
    taken_q += q1_[row + batch.action[b]];
    const float* label = batch.critic_target.data() + row;
    bool labelled = false;
    for (int a = 0; a < k; ++a) {
      if (!mask[row + a] && !std::isnan(label[a])) {
        target[row + a] = label[a];
        use_[row + a] = 1;
        labelled = true;
      }
    }
    if (labelled) continue;
    for (int a = 0; a < k; ++a) {
      next_q1_[row + a] = std::min(next_q1_[row + a], next_q2_[row + a]);
    }
    const float value = SoftValue(next_logp_.data() + row, next_q1_.data() + row,
                                  next_mask.data() + row, k, alpha);
    target[row + batch.action[b]] =
        batch.reward[b] + float(config_.gamma) * (batch.done[b] ? 0.0f : value);
    use_[row + batch.action[b]] = 1;
  }
  stats.mean_q = taken_q / graphs;
  CriticStep(critic1_net_, state_.critic1, state_.critic1_adam, critic_states, q1_, target, use_,
             &stats);
  CriticStep(critic2_net_, state_.critic2, state_.critic2_adam, critic_states, q2_, target, use_,
             &stats);

  // Temperature: -log_alpha (sum pi log pi + target entropy), before the policy step's pi.
  const double target_entropy = config_.target_entropy_scale * std::log(double(k));
  const float alpha_grad = float(-(negative_entropy + target_entropy));
  if (update_policy) state_.alpha_adam.Step(state_.log_alpha, std::span<const float>(&alpha_grad, 1));
  stats.alpha = this->alpha();

  ++iterations_;
  if (iterations_ % config_.target_update_interval == 0) {
    state_.target1 = state_.critic1;
    state_.target2 = state_.critic2;
  }
  return stats;
}

double DiscreteSac::CloneStep(const GraphBatch& states, std::span<const int32_t> expert_actions) {
  const size_t outputs = size_t(states.graphs()) * network_.k;
  logp_.resize(outputs);
  d_out_.resize(outputs);
  SplitStates(states, nullptr);
  policy_net_.Forward(state_.policy, states_, logp_);
  const double loss = CloneLoss<float>(logp_, expert_actions, network_.k, d_out_);
  grad_.assign(state_.policy.size(), 0.0f);
  policy_net_.Backward(state_.policy, states_, d_out_, grad_);
  ClipGradientNorm(grad_, config_.policy_clip_norm);
  state_.clone_adam.Step(state_.policy, grad_);
  return loss;
}

SacStats DiscreteSac::ImitationStep(const TransitionBatch& batch) {
  SacStats stats;
  const int k = network_.k;
  const int graphs = batch.state.graphs();
  const size_t outputs = size_t(graphs) * k;
  logp_.resize(outputs);
  SplitStates(batch.state, nullptr);
  policy_net_.Forward(state_.policy, states_, logp_);
  stats.flops = 3.0 * policy_net_.forward_flops();
  const std::vector<uint8_t>& mask = policy_net_.mask();
  d_out_.assign(outputs, 0.0f);
  const float temperature = float(config_.label_imitation_temperature);
  double negative_entropy = 0.0;
  for (int b = 0; b < graphs; ++b) {
    const size_t row = size_t(b) * k;
    negative_entropy += NegativeEntropy(logp_.data() + row, mask.data() + row, k);
    const float* label = batch.policy_target.data() + row;
    if (std::all_of(label, label + k, [](float v) { return std::isnan(v); })) continue;
    stats.policy_loss += LabelImitationLoss<float>(logp_.data() + row, label, k, temperature,
                                                   size_t(graphs), d_out_.data() + row);
  }
  stats.entropy = -negative_entropy / graphs;
  grad_.assign(state_.policy.size(), 0.0f);
  policy_net_.Backward(state_.policy, states_, d_out_, grad_);
  stats.policy_grad_norm = ClipGradientNorm(grad_, config_.policy_clip_norm);
  state_.policy_adam.Step(state_.policy, grad_);
  stats.alpha = alpha();
  ++iterations_;
  return stats;
}

}  // namespace ariadne::trainer
