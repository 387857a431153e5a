// The replay buffer of transitions (s, a, r, done, s') in fixed memory:
// capacity x 2 graph slots of max_nodes nodes each, taken once at
// construction, oldest transitions overwritten first.
#ifndef ARIADNE_TRAINER_REPLAY_BUFFER_H_
#define ARIADNE_TRAINER_REPLAY_BUFFER_H_

#include <cstdint>
#include <random>
#include <vector>

#include "trainer/episode_record.h"
#include "trainer/graph_batch.h"

namespace ariadne::trainer {

// A sampled batch, as the learner takes it.
struct TransitionBatch {
  GraphBatch state;
  GraphBatch next_state;
  std::vector<int32_t> action;
  std::vector<float> reward;
  std::vector<uint8_t> done;
  // graphs x k each, NaN where a transition has none (StepRecord's): the
  // critic targets reach only the critics, the policy targets only imitation.
  std::vector<float> critic_target;
  std::vector<float> policy_target;
  bool any_policy_target = false;
};

class ReplayBuffer {
 public:
  // With `privileged`, every node also keeps its privileged features
  // (privileged_features.h) after the observation's, and sampled batches have
  // kNodeFeatureDim + kPrivilegedFeatureDim columns; the episodes added must
  // carry them.
  ReplayBuffer(int capacity, int max_nodes, int k, bool privileged = false);
  int feature_dim() const { return feature_dim_; }

  // Adds every transition of `episode` whose action the networks can take and
  // whose graphs fit max_nodes; returns how many.
  int Add(const EpisodeRecord& episode);
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  size_t memory_bytes() const;
  // `count` transitions drawn uniformly with replacement.
  void Sample(int count, std::mt19937_64& rng, TransitionBatch* out) const;

 private:
  void Store(int slot, const GraphRecord& graph);
  void AppendGraph(int slot, GraphBatch* batch) const;
  // k values of `from` into `to`, NaN past its end (empty: all NaN).
  void CopyTargets(const std::vector<float>& from, float* to) const;

  int capacity_, max_nodes_, k_, feature_dim_;
  int size_ = 0;
  int next_ = 0;
  // Graph slot 2 t holds transition t's state, 2 t + 1 its next state.
  std::vector<float> features_;
  std::vector<int16_t> neighbors_;
  std::vector<uint8_t> counts_;
  std::vector<int32_t> node_count_, current_;
  std::vector<int32_t> action_;
  std::vector<float> reward_;
  std::vector<uint8_t> done_;
  std::vector<float> critic_target_, policy_target_;  // capacity x k each.
  std::vector<uint8_t> has_policy_target_;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_REPLAY_BUFFER_H_
