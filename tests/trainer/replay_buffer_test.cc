#include "trainer/replay_buffer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ariadne::trainer {
namespace {

GraphRecord Graph(int n, int k, float tag) {
  GraphRecord g;
  g.node_count = n;
  g.current = n - 1;
  for (int i = 0; i < n; ++i) {
    g.features.insert(g.features.end(), {tag, float(i), 0.0f, 0.0f});
    g.neighbors.push_back(int16_t(i));
    for (int j = 1; j < k; ++j) g.neighbors.push_back(int16_t((i + j) % n));
    g.counts.push_back(uint8_t(std::min(k, n)));
  }
  return g;
}

EpisodeRecord Episode(int steps, int n, int k, float tag) {
  EpisodeRecord e;
  for (int t = 0; t <= steps; ++t) e.states.push_back(Graph(n + t, k, tag + t));
  for (int t = 0; t < steps; ++t) {
    StepRecord s;
    s.action = 1 + t % (k - 1);
    s.reward = -float(t);
    s.done = t == steps - 1;
    e.steps.push_back(s);
  }
  return e;
}

TEST(ReplayBufferTest, KeepsTheNewestTransitionsAndSamplesThemWhole) {
  ReplayBuffer replay(5, 16, 4);
  EXPECT_EQ(replay.Add(Episode(3, 4, 4, 100.0f)), 3);
  EXPECT_EQ(replay.Add(Episode(4, 4, 4, 200.0f)), 4);
  EXPECT_EQ(replay.size(), 5);  // The two oldest were overwritten.
  std::mt19937_64 rng(1);
  TransitionBatch batch;
  replay.Sample(64, rng, &batch);
  ASSERT_EQ(batch.state.graphs(), 64);
  EXPECT_FALSE(batch.any_policy_target);
  for (int b = 0; b < 64; ++b) {
    const int first = batch.state.node_offset()[b];
    const float tag = batch.state.features()[size_t(first) * 4];
    // Tags 102 (the first episode's last step) and 200..203 survive.
    EXPECT_TRUE(tag == 102.0f || (tag >= 200.0f && tag <= 203.0f)) << tag;
    const int step = int(tag) % 100;
    EXPECT_EQ(batch.state.node_offset()[b + 1] - first, 4 + step);
    EXPECT_EQ(batch.next_state.features()[size_t(batch.next_state.node_offset()[b]) * 4], tag + 1);
    EXPECT_EQ(batch.reward[b], -float(step));
    EXPECT_EQ(batch.action[b], 1 + step % 3);
    EXPECT_TRUE(std::isnan(batch.critic_target[size_t(b) * 4]));
    EXPECT_TRUE(std::isnan(batch.policy_target[size_t(b) * 4]));
    // Neighbour lists are rewritten to batch-wide indices.
    EXPECT_EQ(batch.state.neighbors()[size_t(first) * 4], first);
    EXPECT_EQ(batch.state.current()[b], first + 4 + step - 1);
  }
}

// Graphs of many sizes packed into an arena of 100 nodes: only the newest
// transitions that fit stay, every one whole (its tag, node count and next
// state), and small ones take less room than large ones.
TEST(ReplayBufferTest, PacksGraphsByTheirSizeAndKeepsTheNewestWhole) {
  ReplayBuffer replay(50, 20, 4, false, /*node_capacity=*/100);
  std::vector<int> sizes;  // Of the states of the transitions added, in order.
  for (int e = 0; e < 40; ++e) {
    const int n = 2 + (e * 7) % 12;  // States of n, n + 1 and n + 2 nodes.
    ASSERT_EQ(replay.Add(Episode(2, n, 4, 100.0f * (e + 1))), 2);
    sizes.push_back(n);
    sizes.push_back(n + 1);
  }
  // The newest transitions whose two graphs (2 n + 1 nodes) fit in 100 nodes,
  // less what a pair that ran past the arena's end left unused: at least as
  // many as fit at 60 nodes, at most as many as fit at 100.
  auto newest_fitting = [&](int nodes) {
    int used = 0, count = 0;
    for (int i = int(sizes.size()) - 1; i >= 0 && used + 2 * sizes[i] + 1 <= nodes; --i) {
      used += 2 * sizes[i] + 1;
      ++count;
    }
    return count;
  };
  EXPECT_GE(replay.size(), newest_fitting(60));
  EXPECT_LE(replay.size(), newest_fitting(100));
  std::mt19937_64 rng(3);
  TransitionBatch batch;
  replay.Sample(200, rng, &batch);
  float lowest = 1e9f;
  for (int b = 0; b < 200; ++b) {
    const int first = batch.state.node_offset()[b];
    const float tag = batch.state.features()[size_t(first) * 4];
    lowest = std::min(lowest, tag);
    const int episode = int(tag) / 100 - 1, step = int(tag) % 100;
    ASSERT_GE(episode, 0);
    const int n = 2 + (episode * 7) % 12 + step;
    ASSERT_EQ(batch.state.node_offset()[b + 1] - first, n) << tag;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(batch.state.features()[size_t(first + i) * 4], tag);
      ASSERT_EQ(batch.state.features()[size_t(first + i) * 4 + 1], float(i));
    }
    const int next = batch.next_state.node_offset()[b];
    ASSERT_EQ(batch.next_state.node_offset()[b + 1] - next, n + 1);
    EXPECT_EQ(batch.next_state.features()[size_t(next + n) * 4], tag + 1);
  }
  // Transition i (of 80) has the tag 100 (i / 2 + 1) + i % 2; the oldest
  // that stayed is 80 - size(), and 200 draws from so few reach it.
  const int oldest = 80 - replay.size();
  EXPECT_EQ(lowest, 100.0f * (oldest / 2 + 1) + oldest % 2);
}

TEST(ReplayBufferTest, SkipsActionsTheNetworksCannotTakeAndGraphsTooLarge) {
  ReplayBuffer replay(10, 5, 4);
  EpisodeRecord e = Episode(3, 4, 4, 0.0f);  // Graphs of 4, 5, 6 and 7 nodes.
  e.steps[0].action = -1;
  EXPECT_EQ(replay.Add(e), 0);  // Step 0 masked; steps 1 and 2 reach graphs over 5 nodes.
  EpisodeRecord labelled = Episode(1, 3, 4, 0.0f);
  labelled.steps[0].critic_target = {NAN, -2.0f, NAN, -1.0f};
  EXPECT_EQ(replay.Add(labelled), 1);
  std::mt19937_64 rng(2);
  TransitionBatch batch;
  replay.Sample(3, rng, &batch);
  // A critic target is no policy target: the two never mix.
  EXPECT_FALSE(batch.any_policy_target);
  EXPECT_EQ(batch.critic_target[1], -2.0f);
  EXPECT_EQ(batch.critic_target[3], -1.0f);
  EXPECT_TRUE(std::isnan(batch.policy_target[1]));
}

// Each kind of target comes back where it went in, and only there.
TEST(ReplayBufferTest, CriticAndPolicyTargetsStayApart) {
  ReplayBuffer replay(4, 5, 4);
  EpisodeRecord expert = Episode(1, 3, 4, 0.0f);
  expert.steps[0].policy_target = {NAN, 0.0f, NAN, NAN};
  EXPECT_EQ(replay.Add(expert), 1);
  std::mt19937_64 rng(2);
  TransitionBatch batch;
  replay.Sample(2, rng, &batch);
  EXPECT_TRUE(batch.any_policy_target);
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 4; ++a) {
      EXPECT_TRUE(std::isnan(batch.critic_target[size_t(b) * 4 + a])) << a;
      EXPECT_EQ(std::isnan(batch.policy_target[size_t(b) * 4 + a]), a != 1) << a;
    }
  }
}

TEST(ReplayBufferTest, APrivilegedBufferKeepsTheGroundTruthColumnsAfterTheObservations) {
  ReplayBuffer replay(8, 16, 4, /*privileged=*/true);
  EXPECT_EQ(replay.feature_dim(), 6);
  EpisodeRecord e = Episode(2, 4, 4, 100.0f);
  for (GraphRecord& g : e.states) {
    for (int i = 0; i < g.node_count; ++i) g.privileged.insert(g.privileged.end(), {-1.0f * i, 7.0f});
  }
  ASSERT_EQ(replay.Add(e), 2);
  std::mt19937_64 rng(3);
  TransitionBatch batch;
  replay.Sample(8, rng, &batch);
  for (const GraphBatch* b : {&batch.state, &batch.next_state}) {
    ASSERT_EQ(b->input_dim(), 6);
    for (int node = 0; node < b->total_nodes(); ++node) {
      const float* row = b->features().data() + size_t(node) * 6;
      const int local = int(row[1]);  // Graph() puts the node's index in column 1.
      EXPECT_GE(row[0], 100.0f);
      EXPECT_EQ(row[4], -1.0f * local);
      EXPECT_EQ(row[5], 7.0f);
    }
  }
}

}  // namespace
}  // namespace ariadne::trainer
