#include "trainer/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <cstdio>
#include <cstdlib>

#include "ariadne/observation_builder.h"
#include "trainer/privileged_features.h"

namespace ariadne::trainer {

ReplayBuffer::ReplayBuffer(int capacity, int max_nodes, int k, bool privileged)
    : capacity_(capacity),
      max_nodes_(max_nodes),
      k_(k),
      feature_dim_(kNodeFeatureDim + (privileged ? kPrivilegedFeatureDim : 0)) {
  const size_t slots = size_t(capacity) * 2;
  features_.assign(slots * max_nodes * feature_dim_, 0.0f);
  neighbors_.assign(slots * max_nodes * k, 0);
  counts_.assign(slots * max_nodes, 0);
  node_count_.assign(slots, 0);
  current_.assign(slots, 0);
  action_.assign(capacity, 0);
  reward_.assign(capacity, 0.0f);
  done_.assign(capacity, 0);
  critic_target_.assign(size_t(capacity) * k, 0.0f);
  policy_target_.assign(size_t(capacity) * k, 0.0f);
  has_policy_target_.assign(capacity, 0);
}

size_t ReplayBuffer::memory_bytes() const {
  return features_.size() * sizeof(float) + neighbors_.size() * sizeof(int16_t) + counts_.size() +
         (critic_target_.size() + policy_target_.size()) * sizeof(float) + size_t(capacity_) * 32;
}

void ReplayBuffer::Store(int slot, const GraphRecord& graph) {
  const int n = graph.node_count;
  float* features = features_.data() + size_t(slot) * max_nodes_ * feature_dim_;
  const bool privileged = feature_dim_ > kNodeFeatureDim;
  if (privileged && graph.privileged.size() != size_t(n) * kPrivilegedFeatureDim) {
    std::fprintf(stderr, "ReplayBuffer: a state without privileged features\n");  // A bug.
    std::abort();
  }
  for (int i = 0; i < n; ++i) {
    float* row = features + size_t(i) * feature_dim_;
    std::copy_n(graph.features.data() + size_t(i) * kNodeFeatureDim, kNodeFeatureDim, row);
    if (privileged) {
      std::copy_n(graph.privileged.data() + size_t(i) * kPrivilegedFeatureDim,
                  kPrivilegedFeatureDim, row + kNodeFeatureDim);
    }
  }
  std::copy_n(graph.neighbors.data(), size_t(n) * k_,
              neighbors_.data() + size_t(slot) * max_nodes_ * k_);
  std::copy_n(graph.counts.data(), n, counts_.data() + size_t(slot) * max_nodes_);
  node_count_[slot] = n;
  current_[slot] = graph.current;
}

int ReplayBuffer::Add(const EpisodeRecord& episode) {
  int added = 0;
  for (size_t t = 0; t < episode.steps.size(); ++t) {
    const GraphRecord& s = episode.states[t];
    const GraphRecord& next = episode.states[t + 1];
    const StepRecord& step = episode.steps[t];
    // An action the networks cannot take (trainer/episode_collector.h) teaches nothing.
    if (step.action <= 0 || step.action >= k_) continue;
    if (s.node_count > max_nodes_ || next.node_count > max_nodes_) continue;
    Store(2 * next_, s);
    Store(2 * next_ + 1, next);
    action_[next_] = step.action;
    reward_[next_] = step.reward;
    done_[next_] = step.done;
    has_policy_target_[next_] = !step.policy_target.empty();
    CopyTargets(step.critic_target, critic_target_.data() + size_t(next_) * k_);
    CopyTargets(step.policy_target, policy_target_.data() + size_t(next_) * k_);
    next_ = (next_ + 1) % capacity_;
    size_ = std::min(size_ + 1, capacity_);
    ++added;
  }
  return added;
}

void ReplayBuffer::CopyTargets(const std::vector<float>& from, float* to) const {
  for (int a = 0; a < k_; ++a) {
    to[a] = size_t(a) < from.size() ? from[size_t(a)] : std::numeric_limits<float>::quiet_NaN();
  }
}

void ReplayBuffer::AppendGraph(int slot, GraphBatch* batch) const {
  batch->Add(node_count_[slot], features_.data() + size_t(slot) * max_nodes_ * feature_dim_,
             neighbors_.data() + size_t(slot) * max_nodes_ * k_,
             counts_.data() + size_t(slot) * max_nodes_, k_, current_[slot]);
}

void ReplayBuffer::Sample(int count, std::mt19937_64& rng, TransitionBatch* out) const {
  out->state.Clear(feature_dim_, k_);
  out->next_state.Clear(feature_dim_, k_);
  out->action.clear();
  out->reward.clear();
  out->done.clear();
  out->critic_target.clear();
  out->policy_target.clear();
  out->any_policy_target = false;
  std::uniform_int_distribution<int> pick(0, size_ - 1);
  for (int i = 0; i < count; ++i) {
    const int t = pick(rng);
    AppendGraph(2 * t, &out->state);
    AppendGraph(2 * t + 1, &out->next_state);
    out->action.push_back(action_[t]);
    out->reward.push_back(reward_[t]);
    out->done.push_back(done_[t]);
    const float* critic = critic_target_.data() + size_t(t) * k_;
    out->critic_target.insert(out->critic_target.end(), critic, critic + k_);
    const float* policy = policy_target_.data() + size_t(t) * k_;
    out->policy_target.insert(out->policy_target.end(), policy, policy + k_);
    out->any_policy_target |= has_policy_target_[t] != 0;
  }
}

}  // namespace ariadne::trainer
