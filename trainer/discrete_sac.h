// Discrete soft actor-critic as the published ARiADNE trainer runs it
// (../shared/docs/reference-setting.md, "Training"; Christodoulou, "Soft Actor-Critic for
// Discrete Action Settings", 2019): a policy, two critics with target copies
// refreshed every `target_update_interval` iterations, an auto-tuned
// temperature, Adam and gradient clipping by norm. One Update() is one
// gradient iteration on one sampled batch, in the published order: policy,
// critics, temperature.
//
// A transition's critic targets (rollout returns, an expert's return-to-go)
// replace the bootstrapped target of the actions they cover; its policy
// targets are read only by label imitation (TransitionBatch keeps the two
// apart, so neither reaches the other's loss).
#ifndef ARIADNE_TRAINER_DISCRETE_SAC_H_
#define ARIADNE_TRAINER_DISCRETE_SAC_H_

#include <cstdint>
#include <span>
#include <vector>

#include "ariadne/model.h"
#include "trainer/adam.h"
#include "trainer/data_parallel_network.h"
#include "trainer/replay_buffer.h"
#include "trainer/trainable_network.h"

namespace ariadne::trainer {

// What the policy learns from.
enum class PolicyObjective {
  kSac,  // The published SAC policy loss: follow min(Q1, Q2).
  // SAC's loss, plus on transitions with policy targets the soft argmax of
  // those targets at label_imitation_temperature (not published).
  kSacAndLabelImitation,
  // Label imitation alone (ImitationStep): no critic or temperature is
  // trained; the model file's critic stays at its initialisation.
  kImitationOnly,
};

// What the critics see.
enum class CriticInput {
  kObservation,  // The policy's node features, as published.
  // Privileged (Cao et al., RAL 2024): kPrivilegedFeatureDim ground-truth
  // features per node after the observation's (privileged_features.h);
  // batches then carry both, and the policy reads the first ones.
  kObservationAndPrivileged,
  // Ground truth (Cao et al., RAL 2024, as its code does): the critics see
  // the graph of the true map (ground_truth_graph.h) in place of the
  // observation's, with the same four input columns.
  kGroundTruth,
};

struct SacConfig {
  int batch_size = 128;  // 256 in the paper's text, 128 in its code.
  double policy_learning_rate = 1e-5;
  double critic_learning_rate = 1e-5;
  double alpha_learning_rate = 1e-4;
  double initial_log_alpha = -2.0;
  // Target entropy = target_entropy_scale * log(k): 0.05 in the code, 0.01 in the text.
  double target_entropy_scale = 0.05;
  double gamma = 1.0;
  int target_update_interval = 64;
  double policy_clip_norm = 100.0;
  double critic_clip_norm = 20000.0;
  // Behaviour cloning (not published): its own Adam, faster than the SAC policy's.
  double clone_learning_rate = 1e-4;
  PolicyObjective policy_objective = PolicyObjective::kSac;
  // Label imitation (kSacAndLabelImitation, kImitationOnly): on transitions
  // with policy targets the policy learns -sum_a p*_a log pi_a with
  // p* = softmax(target / this temperature) over the targeted actions.
  double label_imitation_temperature = 0.0;
  CriticInput critic_input = CriticInput::kObservation;
  bool privileged_critic() const { return critic_input == CriticInput::kObservationAndPrivileged; }
  bool ground_truth_critic() const { return critic_input == CriticInput::kGroundTruth; }
  // A critic the runtime cannot feed (its inputs need the true map): it is
  // not written to model files, and a model file's critic cannot start it.
  bool critic_needs_truth() const { return critic_input != CriticInput::kObservation; }
};

struct SacStats {
  double policy_loss = 0.0;
  double critic_loss = 0.0;  // Mean of the two critics'.
  double alpha = 0.0;
  double entropy = 0.0;      // Mean policy entropy over the batch (nats).
  double mean_q = 0.0;       // Mean Q of the taken actions (first critic).
  double policy_grad_norm = 0.0;
  double critic_grad_norm = 0.0;
  double flops = 0.0;        // Floating-point operations of the iteration (2 per multiply-add).
};

class DiscreteSac {
 public:
  DiscreteSac(const NetworkConfig& network, const SacConfig& config, uint64_t seed);

  // One iteration of the configured policy objective: Update() for the SAC
  // objectives, ImitationStep() for kImitationOnly.
  SacStats Learn(const TransitionBatch& batch);
  // With update_policy false only the critics learn (the warm start fits them
  // to the expert's returns while the policy clones the expert).
  SacStats Update(const TransitionBatch& batch, bool update_policy = true);
  // Behaviour cloning: one Adam step of the policy on -log pi(expert action).
  // Returns the loss.
  double CloneStep(const GraphBatch& states, std::span<const int32_t> expert_actions);
  // Label imitation alone: one Adam step of the policy (its SAC optimiser) on
  // the label imitation loss of the batch's policy targets, the critics
  // and the temperature untouched. Returns the loss and the entropy.
  SacStats ImitationStep(const TransitionBatch& batch);

  // The first critic's Q values (graphs x k) of the batch's states, on the
  // critics' graphs, and its mask (1: an action the networks cannot take).
  // Learns nothing.
  void CriticValues(const TransitionBatch& batch, std::vector<float>* q,
                    std::vector<uint8_t>* mask);

  const NetworkConfig& network() const { return network_; }
  const SacConfig& config() const { return config_; }
  int64_t iterations() const { return iterations_; }
  double alpha() const;

  // The learnt state, for model files and checkpoints.
  struct State {
    std::vector<float> policy, critic1, critic2, target1, target2;
    Adam policy_adam, critic1_adam, critic2_adam, alpha_adam, clone_adam;
    std::vector<float> log_alpha{0.0f};
  };
  State& state() { return state_; }
  const State& state() const { return state_; }
  void set_iterations(int64_t iterations) { iterations_ = iterations; }

 private:
  void CriticStep(DataParallelNetwork& net, std::vector<float>& params, Adam& adam,
                  const SplitBatch& states, std::span<const float> q, std::span<const float> target,
                  std::span<const uint8_t> use, SacStats* stats);
  // Cuts the batch's states (and next states) into one part an OpenMP thread.
  void SplitStates(const GraphBatch& states, const GraphBatch* next_states);

  NetworkConfig network_;
  NetworkConfig critic_network_;  // network_ with the privileged features' input columns added.
  SacConfig config_;
  State state_;
  int64_t iterations_ = 0;
  DataParallelNetwork policy_net_, critic1_net_, critic2_net_, target_net_;
  // Per-iteration scratch, reused.
  SplitBatch states_, next_states_, critic_states_, critic_next_states_;
  std::vector<float> logp_, q1_, q2_, q_min_, next_logp_, next_q1_, next_q2_, grad_, d_out_,
      target_;
  std::vector<uint8_t> use_, state_mask_;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_DISCRETE_SAC_H_
