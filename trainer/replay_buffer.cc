#include "trainer/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <cstdio>
#include <cstdlib>

#include "ariadne/observation_builder.h"
#include "trainer/privileged_features.h"

namespace ariadne::trainer {

ReplayBuffer::ReplayBuffer(int capacity, int max_nodes, int k, bool privileged,
                           int64_t node_capacity)
    : capacity_(capacity),
      max_nodes_(max_nodes),
      k_(k),
      feature_dim_(kNodeFeatureDim + (privileged ? kPrivilegedFeatureDim : 0)),
      node_capacity_(node_capacity > 0 ? node_capacity : int64_t(capacity) * 2 * max_nodes) {
  if (node_capacity_ < 2 * int64_t(max_nodes)) {
    std::fprintf(stderr, "ReplayBuffer: %lld nodes cannot hold two graphs of %d\n",
                 (long long)node_capacity_, max_nodes);  // A bug of the caller.
    std::abort();
  }
  features_.assign(size_t(node_capacity_) * feature_dim_, 0.0f);
  neighbors_.assign(size_t(node_capacity_) * k, 0);
  counts_.assign(size_t(node_capacity_), 0);
  start_.assign(capacity, 0);
  state_nodes_.assign(capacity, 0);
  next_nodes_.assign(capacity, 0);
  state_current_.assign(capacity, 0);
  next_current_.assign(capacity, 0);
  action_.assign(capacity, 0);
  reward_.assign(capacity, 0.0f);
  done_.assign(capacity, 0);
  critic_target_.assign(size_t(capacity) * k, 0.0f);
  policy_target_.assign(size_t(capacity) * k, 0.0f);
  has_policy_target_.assign(capacity, 0);
}

size_t ReplayBuffer::memory_bytes() const {
  return features_.size() * sizeof(float) + neighbors_.size() * sizeof(int16_t) + counts_.size() +
         (critic_target_.size() + policy_target_.size()) * sizeof(float) + size_t(capacity_) * 40;
}

void ReplayBuffer::Store(int64_t at, const GraphRecord& graph) {
  const int n = graph.node_count;
  float* features = features_.data() + Row(at) * feature_dim_;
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
  std::copy_n(graph.neighbors.data(), size_t(n) * k_, neighbors_.data() + Row(at) * k_);
  std::copy_n(graph.counts.data(), n, counts_.data() + Row(at));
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
    // Both graphs contiguous in the arena: a pair that would run past its end
    // starts at the beginning of the next lap.
    const int64_t need = int64_t(s.node_count) + next.node_count;
    if (write_ % node_capacity_ + need > node_capacity_) {
      write_ += node_capacity_ - write_ % node_capacity_;
    }
    // The oldest transitions whose nodes the new ones overwrite (or whose ring
    // slot the new one takes) leave first.
    while (size_ > 0 && (size_ == capacity_ || start_[head_] < write_ + need - node_capacity_)) {
      head_ = (head_ + 1) % capacity_;
      --size_;
    }
    const int slot = (head_ + size_) % capacity_;
    start_[slot] = write_;
    Store(write_, s);
    Store(write_ + s.node_count, next);
    write_ += need;
    state_nodes_[slot] = s.node_count;
    next_nodes_[slot] = next.node_count;
    state_current_[slot] = s.current;
    next_current_[slot] = next.current;
    action_[slot] = step.action;
    reward_[slot] = step.reward;
    done_[slot] = step.done;
    has_policy_target_[slot] = !step.policy_target.empty();
    CopyTargets(step.critic_target, critic_target_.data() + size_t(slot) * k_);
    CopyTargets(step.policy_target, policy_target_.data() + size_t(slot) * k_);
    ++size_;
    ++added;
  }
  return added;
}

void ReplayBuffer::CopyTargets(const std::vector<float>& from, float* to) const {
  for (int a = 0; a < k_; ++a) {
    to[a] = size_t(a) < from.size() ? from[size_t(a)] : std::numeric_limits<float>::quiet_NaN();
  }
}

void ReplayBuffer::AppendGraph(int64_t at, int node_count, int current, GraphBatch* batch) const {
  batch->Add(node_count, features_.data() + Row(at) * feature_dim_,
             neighbors_.data() + Row(at) * k_, counts_.data() + Row(at), k_, current);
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
    const int t = (head_ + pick(rng)) % capacity_;
    AppendGraph(start_[t], state_nodes_[t], state_current_[t], &out->state);
    AppendGraph(start_[t] + state_nodes_[t], next_nodes_[t], next_current_[t], &out->next_state);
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
