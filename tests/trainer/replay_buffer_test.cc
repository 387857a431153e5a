#include "trainer/replay_buffer.h"

#include <gtest/gtest.h>

#include <cmath>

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
