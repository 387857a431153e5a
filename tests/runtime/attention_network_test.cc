#include "ariadne/planning/attention_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "model_io/model_writer.h"
#include "tests/test_graph.h"
#include "tests/test_paths.h"

namespace ariadne {
namespace {

using testing::Graph;

// Nodes on a 6-wide grid, each linked to itself and its 4-neighbours.
Graph GridGraph(int n) {
  Graph g;
  g.n = n;
  g.k = 20;
  g.features.resize(size_t(n) * 4);
  g.neighbors.assign(size_t(n) * g.k, 0);
  g.counts.resize(n);
  for (int i = 0; i < n; ++i) {
    g.features[i * 4 + 0] = float(i % 6) * 22.0f / 640.0f;
    g.features[i * 4 + 1] = float(i / 6) * 16.0f / 640.0f;
    g.features[i * 4 + 2] = float((i * 7) % 11) / 50.0f;
    g.features[i * 4 + 3] = i < 3 ? 1.0f : 0.0f;
    int c = 0;
    g.neighbors[size_t(i) * g.k + c++] = i;
    for (const int j : {i - 1, i + 1, i - 6, i + 6}) {
      if (j >= 0 && j < n) g.neighbors[size_t(i) * g.k + c++] = j;
    }
    g.counts[i] = uint8_t(c);
  }
  g.current = 7;
  return g;
}

std::vector<uint8_t> InitModelBytes(uint64_t seed) {
  std::vector<uint8_t> bytes;
  std::string error;
  const NetworkConfig config;
  model_io::Provenance provenance;
  provenance.source = "test init";
  EXPECT_TRUE(model_io::BuildModelFile(config, ObservationConfig{}, 80,
                                    model_io::InitTensors(config, NetworkRole::kPolicy, seed),
                                    model_io::InitTensors(config, NetworkRole::kCritic, seed),
                                    provenance, &bytes, &error))
      << error;
  return bytes;
}

TEST(AttentionNetworkTest, PolicyIsADistributionOverUnmaskedNeighbours) {
  const auto bytes = InitModelBytes(3);
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  planning::AttentionNetwork policy;
  ASSERT_TRUE(policy.Init(model, NetworkRole::kPolicy, 64).ok());
  const Graph g = GridGraph(40);
  ASSERT_TRUE(policy.Forward(g.input()).ok());
  double total = 0.0;
  for (int a = 0; a < 20; ++a) {
    const bool masked = a == 0 || a >= g.counts[g.current];
    EXPECT_EQ(policy.action_mask()[a], masked) << a;
    if (masked) {
      EXPECT_LT(policy.log_probs()[a], -1e7f);
    } else {
      total += std::exp(double(policy.log_probs()[a]));
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-5);
  const int greedy = policy.GreedyAction();
  ASSERT_GE(greedy, 1);
  for (int a = 1; a < g.counts[g.current]; ++a) {
    EXPECT_LE(policy.log_probs()[a], policy.log_probs()[greedy]);
  }
  // Sampling at u = 0 takes the first unmasked action, near 1 the last.
  EXPECT_EQ(policy.SampleAction(0.0), 1);
  EXPECT_EQ(policy.SampleAction(0.999999999), g.counts[g.current] - 1);
}

TEST(AttentionNetworkTest, CriticMasksToZeroAndRepeatsExactly) {
  const auto bytes = InitModelBytes(4);
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  planning::AttentionNetwork critic;
  ASSERT_TRUE(critic.Init(model, NetworkRole::kCritic, 64).ok());
  const Graph g = GridGraph(33);
  ASSERT_TRUE(critic.Forward(g.input()).ok());
  const std::vector<float> first(critic.q_values().begin(), critic.q_values().end());
  EXPECT_EQ(first[0], 0.0f);
  EXPECT_EQ(first[19], 0.0f);
  EXPECT_NE(first[1], 0.0f);
  ASSERT_TRUE(critic.Forward(g.input()).ok());
  EXPECT_TRUE(std::ranges::equal(critic.q_values(), first));
}

TEST(AttentionNetworkTest, RejectsBadGraphs) {
  const auto bytes = InitModelBytes(5);
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  planning::AttentionNetwork policy;
  EXPECT_EQ(policy.Forward(GridGraph(10).input()).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(policy.Init(model, NetworkRole::kPolicy, 32).ok());
  EXPECT_EQ(policy.Forward(GridGraph(40).input()).code(), StatusCode::kCapacityExceeded);
  Graph g = GridGraph(20);
  g.neighbors[5 * 20 + 1] = 20;
  Status s = policy.Forward(g.input());
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_STREQ(s.message(), "a neighbour index is outside the graph");
  g = GridGraph(20);
  g.counts[3] = 0;
  EXPECT_EQ(policy.Forward(g.input()).code(), StatusCode::kInvalidArgument);
  g = GridGraph(20);
  g.current = 20;
  EXPECT_EQ(policy.Forward(g.input()).code(), StatusCode::kOutOfRange);
  planning::GraphInput null_input = GridGraph(20).input();
  null_input.features = nullptr;
  EXPECT_EQ(policy.Forward(null_input).code(), StatusCode::kInvalidArgument);
}

// The published network's outputs on 16 observations
// (../shared/fixtures/reference/network_cases.json), with the weights beside them.
TEST(AttentionNetworkParityTest, MatchesThePublishedNetwork) {
  const auto dir = ariadne::testing::ReferenceDir();
  if (!std::filesystem::exists(dir / "network_cases.json")) {
    GTEST_SKIP() << "shared fixtures not found: " << dir;
  }
  std::vector<model_io::NamedTensor> policy_tensors;
  std::vector<model_io::NamedTensor> critic_tensors;
  std::string error;
  ASSERT_TRUE(model_io::ReadWeightsManifest((dir / "policy_weights.json").string(), &policy_tensors,
                                         &error))
      << error;
  std::printf("read %zu policy tensors\n", policy_tensors.size());
  ASSERT_TRUE(model_io::ReadWeightsManifest((dir / "critic_weights.json").string(), &critic_tensors,
                                         &error))
      << error;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(model_io::BuildModelFile(NetworkConfig{}, ObservationConfig{}, 80, policy_tensors,
                                    critic_tensors, model_io::Provenance{}, &bytes, &error))
      << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  planning::AttentionNetwork policy;
  planning::AttentionNetwork critic;
  ASSERT_TRUE(policy.Init(model, NetworkRole::kPolicy, 360).ok());
  ASSERT_TRUE(critic.Init(model, NetworkRole::kCritic, 360).ok());

  std::ifstream in(dir / "network_cases.json");
  const auto cases = nlohmann::json::parse(in)["cases"];
  ASSERT_EQ(cases.size(), 16u);
  double worst_logp = 0.0;
  double worst_q_relative = 0.0;
  for (const auto& c : cases) {
    const Graph g = testing::FixtureCaseGraph(c, 20);
    ASSERT_TRUE(policy.Forward(g.input()).ok());
    ASSERT_TRUE(critic.Forward(g.input()).ok());
    double q_scale = 0.0;
    for (const auto& q : c["expected_q"]) q_scale = std::max(q_scale, std::abs(q.get<double>()));
    for (int a = 0; a < 20; ++a) {
      const int node = c["neighbor_list"][a];
      ASSERT_EQ(policy.action_nodes()[a], node) << "the current list padded with 0";
      const bool masked = a == 0 || node == 0;
      ASSERT_EQ(policy.action_mask()[a], masked);
      if (masked) {
        EXPECT_EQ(critic.q_values()[a], 0.0f);
        continue;
      }
      const double logp_error =
          std::abs(policy.log_probs()[a] - c["expected_policy_logp"][a].get<double>());
      const double q_error = std::abs(critic.q_values()[a] - c["expected_q"][a].get<double>());
      EXPECT_LE(logp_error, 1e-4) << c["map"] << " step " << c["step"] << " action " << a;
      EXPECT_LE(q_error, 1e-5 * q_scale) << c["map"] << " step " << c["step"] << " action " << a;
      worst_logp = std::max(worst_logp, logp_error);
      worst_q_relative = std::max(worst_q_relative, q_error / q_scale);
    }
  }
  std::printf("parity: max |logp error| %.3g, max Q error / max |Q| %.3g\n", worst_logp,
              worst_q_relative);
}

}  // namespace
}  // namespace ariadne
