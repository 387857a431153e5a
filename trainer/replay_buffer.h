// The replay buffer of transitions (s, a, r, done, s') in fixed memory, taken
// once at construction: up to `capacity` transitions whose graphs are packed
// one after another into an arena of node_capacity nodes, oldest transitions
// overwritten first. A buffer of small graphs holds more transitions than one
// of large graphs in the same memory, so the scale-free observation's views of
// up to 1024 nodes fit beside the paper's maps' 200 to 360 without every slot
// being sized for the largest. With the ground-truth critic a second arena
// keeps each transition's two graphs on the true map (ground_truth_graph.h).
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
  // The critics' graphs of both states when they see the truth's; else empty.
  GraphBatch critic_state;
  GraphBatch critic_next_state;
  std::vector<int32_t> action;
  std::vector<float> reward;
  std::vector<uint8_t> done;
  // graphs x k each, NaN where a transition has none (StepRecord's): the
  // critic targets reach only the critics, the policy targets only imitation.
  std::vector<float> critic_target;
  std::vector<float> policy_target;
  bool any_policy_target = false;
  bool has_critic_graphs() const { return critic_state.graphs() > 0; }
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
  //
  // `critic_max_nodes` > 0 keeps the episodes' critic_states too, in an arena
  // of critic_node_capacity nodes (0: 2 x capacity x critic_max_nodes); the
  // episodes added must carry them.
  ReplayBuffer(int capacity, int max_nodes, int k, bool privileged = false,
               int64_t node_capacity = 0, int critic_max_nodes = 0,
               int64_t critic_node_capacity = 0);
  int feature_dim() const { return policy_.feature_dim; }

  // Adds every transition of `episode` whose action the networks can take and
  // whose graphs fit their arena's largest; returns how many.
  int Add(const EpisodeRecord& episode);
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int64_t node_capacity() const { return policy_.capacity; }
  size_t memory_bytes() const;
  // `count` transitions drawn uniformly with replacement.
  void Sample(int count, std::mt19937_64& rng, TransitionBatch* out) const;
  // Every transition kept, oldest first.
  void All(TransitionBatch* out) const;

 private:
  // Graphs packed by size. Positions are logical (they only grow; the row is
  // the position modulo the capacity), so a graph is overwritten exactly when
  // the write position has passed its start by the capacity.
  struct Arena {
    Arena(int max_nodes, int64_t capacity, int k, int feature_dim);
    // Where the next `need` nodes go, contiguous: a pair that would run past
    // the end starts at the beginning of the next lap.
    int64_t Next(int64_t need) const;
    // Copies `graph` (its privileged columns too when feature_dim has room)
    // to position `at`.
    void Store(int64_t at, const GraphRecord& graph);
    void Append(int64_t at, int node_count, int current, GraphBatch* batch) const;
    size_t Row(int64_t at) const { return size_t(at % capacity); }
    size_t memory_bytes() const;

    int max_nodes;
    int64_t capacity;
    int k, feature_dim;
    int64_t write = 0;
    std::vector<float> features;
    std::vector<int16_t> neighbors;
    std::vector<uint8_t> counts;
  };
  // A transition's two graphs in one arena: the state's at `start`, the next
  // state's right after it.
  struct Pair {
    int64_t start = 0;
    int32_t state_nodes = 0, next_nodes = 0, state_current = 0, next_current = 0;
  };
  // Stores both graphs in `arena`, whose write position has been moved to `at`.
  static Pair StorePair(Arena& arena, int64_t at, const GraphRecord& s, const GraphRecord& next);
  void ClearBatch(TransitionBatch* out) const;
  void AppendTransition(int slot, TransitionBatch* out) const;
  // k values of `from` into `to`, NaN past its end (empty: all NaN).
  void CopyTargets(const std::vector<float>& from, float* to) const;

  int capacity_, k_;
  Arena policy_;
  bool critic_graphs_;
  Arena critic_;  // Empty unless critic_graphs_.
  // Live transitions are the ring slots head_, head_ + 1, ... (size_ of them).
  int head_ = 0;
  int size_ = 0;
  std::vector<Pair> policy_pairs_, critic_pairs_;
  std::vector<int32_t> action_;
  std::vector<float> reward_;
  std::vector<uint8_t> done_;
  std::vector<float> critic_target_, policy_target_;  // capacity x k each.
  std::vector<uint8_t> has_policy_target_;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_REPLAY_BUFFER_H_
