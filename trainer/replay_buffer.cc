#include "trainer/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "ariadne/observation_builder.h"
#include "trainer/privileged_features.h"

namespace ariadne::trainer {

ReplayBuffer::Arena::Arena(int max_nodes_in, int64_t capacity_in, int k_in, int feature_dim_in)
    : max_nodes(max_nodes_in), capacity(capacity_in), k(k_in), feature_dim(feature_dim_in) {
  if (max_nodes > 0 && capacity < 2 * int64_t(max_nodes)) {
    std::fprintf(stderr, "ReplayBuffer: %lld nodes cannot hold two graphs of %d\n",
                 (long long)capacity, max_nodes);  // A bug of the caller.
    std::abort();
  }
  features.assign(size_t(capacity) * feature_dim, 0.0f);
  neighbors.assign(size_t(capacity) * k, 0);
  counts.assign(size_t(capacity), 0);
}

int64_t ReplayBuffer::Arena::Next(int64_t need) const {
  const int64_t row = write % capacity;
  return row + need > capacity ? write + capacity - row : write;
}

void ReplayBuffer::Arena::Store(int64_t at, const GraphRecord& graph) {
  const int n = graph.node_count;
  float* out = features.data() + Row(at) * feature_dim;
  const bool privileged = feature_dim > kNodeFeatureDim;
  if (privileged && graph.privileged.size() != size_t(n) * kPrivilegedFeatureDim) {
    std::fprintf(stderr, "ReplayBuffer: a state without privileged features\n");  // A bug.
    std::abort();
  }
  for (int i = 0; i < n; ++i) {
    float* row = out + size_t(i) * feature_dim;
    std::copy_n(graph.features.data() + size_t(i) * kNodeFeatureDim, kNodeFeatureDim, row);
    if (privileged) {
      std::copy_n(graph.privileged.data() + size_t(i) * kPrivilegedFeatureDim,
                  kPrivilegedFeatureDim, row + kNodeFeatureDim);
    }
  }
  std::copy_n(graph.neighbors.data(), size_t(n) * k, neighbors.data() + Row(at) * k);
  std::copy_n(graph.counts.data(), n, counts.data() + Row(at));
}

void ReplayBuffer::Arena::Append(int64_t at, int node_count, int current, GraphBatch* batch) const {
  batch->Add(node_count, features.data() + Row(at) * feature_dim, neighbors.data() + Row(at) * k,
             counts.data() + Row(at), k, current);
}

size_t ReplayBuffer::Arena::memory_bytes() const {
  return features.size() * sizeof(float) + neighbors.size() * sizeof(int16_t) + counts.size();
}

ReplayBuffer::ReplayBuffer(int capacity, int max_nodes, int k, bool privileged,
                           int64_t node_capacity, int critic_max_nodes,
                           int64_t critic_node_capacity)
    : capacity_(capacity),
      k_(k),
      policy_(max_nodes, node_capacity > 0 ? node_capacity : int64_t(capacity) * 2 * max_nodes, k,
              kNodeFeatureDim + (privileged ? kPrivilegedFeatureDim : 0)),
      critic_graphs_(critic_max_nodes > 0),
      critic_(critic_max_nodes,
              critic_max_nodes <= 0      ? 0
              : critic_node_capacity > 0 ? critic_node_capacity
                                         : int64_t(capacity) * 2 * critic_max_nodes,
              k, kNodeFeatureDim) {
  policy_pairs_.assign(capacity, {});
  if (critic_graphs_) critic_pairs_.assign(capacity, {});
  action_.assign(capacity, 0);
  reward_.assign(capacity, 0.0f);
  done_.assign(capacity, 0);
  critic_target_.assign(size_t(capacity) * k, 0.0f);
  policy_target_.assign(size_t(capacity) * k, 0.0f);
  has_policy_target_.assign(capacity, 0);
}

size_t ReplayBuffer::memory_bytes() const {
  return policy_.memory_bytes() + critic_.memory_bytes() +
         (critic_target_.size() + policy_target_.size()) * sizeof(float) +
         size_t(capacity_) * (sizeof(Pair) * (critic_graphs_ ? 2 : 1) + 10);
}

ReplayBuffer::Pair ReplayBuffer::StorePair(Arena& arena, int64_t at, const GraphRecord& s,
                                           const GraphRecord& next) {
  arena.Store(at, s);
  arena.Store(at + s.node_count, next);
  arena.write = at + s.node_count + next.node_count;
  return {at, s.node_count, next.node_count, s.current, next.current};
}

int ReplayBuffer::Add(const EpisodeRecord& episode) {
  int added = 0;
  for (size_t t = 0; t < episode.steps.size(); ++t) {
    const GraphRecord& s = episode.states[t];
    const GraphRecord& next = episode.states[t + 1];
    const StepRecord& step = episode.steps[t];
    // An action the networks cannot take (trainer/episode_collector.h) teaches nothing.
    if (step.action <= 0 || step.action >= k_) continue;
    if (s.node_count > policy_.max_nodes || next.node_count > policy_.max_nodes) continue;
    const GraphRecord* critic_s = critic_graphs_ ? &episode.critic_states[t] : nullptr;
    const GraphRecord* critic_next = critic_graphs_ ? &episode.critic_states[t + 1] : nullptr;
    if (critic_graphs_ &&
        (critic_s->node_count > critic_.max_nodes || critic_next->node_count > critic_.max_nodes)) {
      continue;
    }
    const int64_t need = int64_t(s.node_count) + next.node_count;
    const int64_t at = policy_.Next(need);
    const int64_t critic_need =
        critic_graphs_ ? int64_t(critic_s->node_count) + critic_next->node_count : 0;
    const int64_t critic_at = critic_graphs_ ? critic_.Next(critic_need) : 0;
    // The oldest transitions whose nodes the new one overwrites in either
    // arena (or whose ring slot it takes) leave first.
    auto overwritten = [&] {
      if (size_ == capacity_) return true;
      if (policy_pairs_[head_].start < at + need - policy_.capacity) return true;
      return critic_graphs_ &&
             critic_pairs_[head_].start < critic_at + critic_need - critic_.capacity;
    };
    while (size_ > 0 && overwritten()) {
      head_ = (head_ + 1) % capacity_;
      --size_;
    }
    const int slot = (head_ + size_) % capacity_;
    policy_pairs_[slot] = StorePair(policy_, at, s, next);
    if (critic_graphs_)
      critic_pairs_[slot] = StorePair(critic_, critic_at, *critic_s, *critic_next);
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

void ReplayBuffer::ClearBatch(TransitionBatch* out) const {
  out->state.Clear(policy_.feature_dim, k_);
  out->next_state.Clear(policy_.feature_dim, k_);
  out->critic_state.Clear(kNodeFeatureDim, k_);
  out->critic_next_state.Clear(kNodeFeatureDim, k_);
  out->action.clear();
  out->reward.clear();
  out->done.clear();
  out->critic_target.clear();
  out->policy_target.clear();
  out->any_policy_target = false;
}

void ReplayBuffer::AppendTransition(int t, TransitionBatch* out) const {
  const Pair& p = policy_pairs_[t];
  policy_.Append(p.start, p.state_nodes, p.state_current, &out->state);
  policy_.Append(p.start + p.state_nodes, p.next_nodes, p.next_current, &out->next_state);
  if (critic_graphs_) {
    const Pair& c = critic_pairs_[t];
    critic_.Append(c.start, c.state_nodes, c.state_current, &out->critic_state);
    critic_.Append(c.start + c.state_nodes, c.next_nodes, c.next_current, &out->critic_next_state);
  }
  out->action.push_back(action_[t]);
  out->reward.push_back(reward_[t]);
  out->done.push_back(done_[t]);
  const float* critic = critic_target_.data() + size_t(t) * k_;
  out->critic_target.insert(out->critic_target.end(), critic, critic + k_);
  const float* policy = policy_target_.data() + size_t(t) * k_;
  out->policy_target.insert(out->policy_target.end(), policy, policy + k_);
  out->any_policy_target |= has_policy_target_[t] != 0;
}

void ReplayBuffer::Sample(int count, std::mt19937_64& rng, TransitionBatch* out) const {
  ClearBatch(out);
  std::uniform_int_distribution<int> pick(0, size_ - 1);
  for (int i = 0; i < count; ++i) AppendTransition((head_ + pick(rng)) % capacity_, out);
}

void ReplayBuffer::All(TransitionBatch* out) const {
  ClearBatch(out);
  for (int i = 0; i < size_; ++i) AppendTransition((head_ + i) % capacity_, out);
}

}  // namespace ariadne::trainer
