// The replay buffer of transitions (s, a, r, done, s') in fixed memory, taken
// once at construction: up to `capacity` transitions whose graphs are packed
// one after another into an arena of node_capacity nodes, oldest transitions
// overwritten first. A buffer of small graphs holds more transitions than one
// of large graphs in the same memory, so the scale-free observation's views of
// up to 1024 nodes fit beside the paper's maps' 200 to 360 without every slot
// being sized for the largest.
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
  //
  // `max_nodes`: the largest graph kept. `node_capacity`: the arena, in nodes
  // (both graphs of every transition); 0: 2 x capacity x max_nodes, room for
  // `capacity` transitions at their largest. It must hold two largest graphs.
  ReplayBuffer(int capacity, int max_nodes, int k, bool privileged = false,
               int64_t node_capacity = 0);
  int feature_dim() const { return feature_dim_; }

  // Adds every transition of `episode` whose action the networks can take and
  // whose graphs have at most max_nodes nodes; returns how many.
  int Add(const EpisodeRecord& episode);
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int64_t node_capacity() const { return node_capacity_; }
  size_t memory_bytes() const;
  // `count` transitions drawn uniformly with replacement.
  void Sample(int count, std::mt19937_64& rng, TransitionBatch* out) const;

 private:
  // Copies `graph` into the arena at logical node position `at`.
  void Store(int64_t at, const GraphRecord& graph);
  void AppendGraph(int64_t at, int node_count, int current, GraphBatch* batch) const;
  // The arena row of logical node position `at`.
  size_t Row(int64_t at) const { return size_t(at % node_capacity_); }
  // k values of `from` into `to`, NaN past its end (empty: all NaN).
  void CopyTargets(const std::vector<float>& from, float* to) const;

  int capacity_, max_nodes_, k_, feature_dim_;
  int64_t node_capacity_;
  // Live transitions are the ring slots head_, head_ + 1, ... (size_ of them).
  int head_ = 0;
  int size_ = 0;
  // The arena's positions are logical (they only grow; the row is the
  // position modulo node_capacity_), so a transition is overwritten exactly
  // when the write position has passed its start by node_capacity_.
  int64_t write_ = 0;
  std::vector<float> features_;
  std::vector<int16_t> neighbors_;
  std::vector<uint8_t> counts_;
  // Per slot: where its state starts (its next state follows), both node
  // counts and current nodes.
  std::vector<int64_t> start_;
  std::vector<int32_t> state_nodes_, next_nodes_, state_current_, next_current_;
  std::vector<int32_t> action_;
  std::vector<float> reward_;
  std::vector<uint8_t> done_;
  std::vector<float> critic_target_, policy_target_;  // capacity x k each.
  std::vector<uint8_t> has_policy_target_;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_REPLAY_BUFFER_H_
