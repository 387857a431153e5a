#include "trainer/trainable_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "ariadne/planning/attention_network.h"
#include "model_io/model_writer.h"
#include "tests/test_graph.h"
#include "tests/test_paths.h"
#include "tests/trainer/gradient_check.h"
#include "trainer/parameters.h"

namespace ariadne::trainer {
namespace {

using ariadne::testing::Graph;
using ariadne::testing::RandomGraph;

NetworkConfig TinyConfig() {
  NetworkConfig c;
  c.embedding_dim = 8;
  c.heads = 2;
  c.encoder_layers = 2;
  c.decoder_layers = 1;
  c.feed_forward_dim = 12;
  c.k = 5;
  return c;
}

// d loss / d params for loss = sum over unmasked actions of r * out, against
// central differences, for every parameter of a tiny network in double.
void CheckNetworkGradients(NetworkRole role, const NetworkConfig& config = TinyConfig(),
                           double weight_scale = 1.5) {
  TrainableNetwork<double> net(config, role);
  std::mt19937_64 rng(11);
  const std::vector<float> init = InitParameters(config, role, 3);
  std::vector<double> params(init.begin(), init.end());
  // Perturbed weights (LayerNorm gains and biases off 1 and 0 too), so that
  // no gradient is zero by symmetry; small enough that tanh is not saturated.
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (double& p : params) p = p * weight_scale + jitter(rng);
  GraphBatch batch;
  batch.Clear(config.input_dim, config.k);
  const int in = config.input_dim;
  const Graph graphs[] = {RandomGraph(9, config.k, 4, rng, in), RandomGraph(6, config.k, 0, rng, in),
                          RandomGraph(11, config.k, 10, rng, in)};
  for (const Graph& g : graphs) batch.Add(g.input());
  const auto r = testing::RandomVector(size_t(batch.graphs()) * config.k, rng);
  std::vector<double> out(r.size());
  auto loss = [&] {
    net.Forward(params, batch, out);
    double s = 0.0;
    for (size_t i = 0; i < out.size(); ++i) {
      if (!net.mask()[i]) s += r[i] * out[i];
    }
    return s;
  };
  loss();
  std::vector<double> grad(params.size(), 0.0);
  net.Backward(params, batch, r, grad);
  // Every tensor must carry gradient, or the comparison below proves nothing.
  for (int t = 0; t < net.layout().tensor_count(); ++t) {
    double norm = 0.0;
    for (size_t i = 0; i < net.layout().size(t); ++i) {
      norm += std::abs(grad[net.layout().offset(t) + i]);
    }
    EXPECT_GT(norm, 1e-4) << net.layout().spec(t).name;
  }
  double worst = 0.0;
  for (int t = 0; t < net.layout().tensor_count(); ++t) {
    std::vector<double> slice(params.begin() + net.layout().offset(t),
                              params.begin() + net.layout().offset(t) + net.layout().size(t));
    const std::vector<double> analytic(grad.begin() + net.layout().offset(t),
                                       grad.begin() + net.layout().offset(t) + net.layout().size(t));
    const double error = testing::WorstGradientError(slice, analytic, [&] {
      std::copy(slice.begin(), slice.end(), params.begin() + net.layout().offset(t));
      return loss();
    });
    std::copy(slice.begin(), slice.end(), params.begin() + net.layout().offset(t));
    EXPECT_LT(error, 1e-5) << net.layout().spec(t).name;
    worst = std::max(worst, error);
  }
  std::printf("%s: worst gradient error relative to its tensor's scale %.3g over %zu parameters\n",
              role == NetworkRole::kPolicy ? "policy" : "critic", worst, params.size());
}

TEST(TrainableNetworkTest, PolicyGradientsMatchFiniteDifferences) {
  CheckNetworkGradients(NetworkRole::kPolicy);
}

TEST(TrainableNetworkTest, CriticGradientsMatchFiniteDifferences) {
  CheckNetworkGradients(NetworkRole::kCritic);
}

TEST(TrainableNetworkTest, GradientsMatchWithTwoDecoderLayersAndFourHeads) {
  NetworkConfig config = TinyConfig();
  config.encoder_layers = 1;
  config.decoder_layers = 2;
  config.heads = 4;
  CheckNetworkGradients(NetworkRole::kPolicy, config, 1.0);
  CheckNetworkGradients(NetworkRole::kCritic, config, 1.0);
}

// The privileged critic's extra input columns (discrete_sac.h) carry gradient too.
TEST(TrainableNetworkTest, CriticGradientsMatchWithPrivilegedInputs) {
  NetworkConfig config = TinyConfig();
  config.input_dim = 6;
  CheckNetworkGradients(NetworkRole::kCritic, config);
}

// A batch with more columns than a network's input_dim: the network reads the
// first ones, so the policy gives the same outputs on the privileged critic's
// batches as on its own.
TEST(TrainableNetworkTest, APolicyReadsTheFirstColumnsOfAWiderBatch) {
  const NetworkConfig config = TinyConfig();
  std::mt19937_64 rng(9);
  const std::vector<float> params = InitParameters(config, NetworkRole::kPolicy, 2);
  GraphBatch narrow, wide;
  narrow.Clear(4, config.k);
  wide.Clear(6, config.k);
  for (const int n : {7, 12}) {
    const Graph g = RandomGraph(n, config.k, n / 2, rng, 6);
    Graph first = g;
    first.features.clear();
    for (int i = 0; i < n; ++i) {
      first.features.insert(first.features.end(), g.features.begin() + 6 * i,
                            g.features.begin() + 6 * i + 4);
    }
    wide.Add(g.input());
    narrow.Add(first.input());
  }
  TrainableNetwork<float> net(config, NetworkRole::kPolicy);
  std::vector<float> a(size_t(narrow.graphs()) * config.k), b(a.size());
  net.Forward(params, narrow, a);
  net.Forward(params, wide, b);
  EXPECT_EQ(a, b);
}

std::vector<uint8_t> ModelBytes(const NetworkConfig& config, const std::vector<float>& policy,
                                const std::vector<float>& critic) {
  std::vector<uint8_t> bytes;
  std::string error;
  EXPECT_TRUE(model_io::BuildModelFile(
      config, ObservationConfig{}, 80,
      ToNamedTensors(ParameterLayout(config, NetworkRole::kPolicy), policy),
      ToNamedTensors(ParameterLayout(config, NetworkRole::kCritic), critic), model_io::Provenance{},
      &bytes, &error))
      << error;
  return bytes;
}

// Runs the trainer's float networks and the runtime on the same graphs, one
// batch for all of them, and returns the worst differences.
struct Agreement {
  double logp = 0.0, q = 0.0;
};
Agreement CompareWithRuntime(const NetworkConfig& config, const std::vector<float>& policy_params,
                             const std::vector<float>& critic_params,
                             const std::vector<Graph>& graphs) {
  const std::vector<uint8_t> bytes = ModelBytes(config, policy_params, critic_params);
  Model model;
  EXPECT_TRUE(model.Load(bytes).ok());
  planning::AttentionNetwork policy, critic;
  EXPECT_TRUE(policy.Init(model, NetworkRole::kPolicy, 400).ok());
  EXPECT_TRUE(critic.Init(model, NetworkRole::kCritic, 400).ok());
  TrainableNetwork<float> train_policy(config, NetworkRole::kPolicy);
  TrainableNetwork<float> train_critic(config, NetworkRole::kCritic);
  GraphBatch batch;
  batch.Clear(config.input_dim, config.k);
  for (const Graph& g : graphs) batch.Add(g.input());
  std::vector<float> logp(size_t(batch.graphs()) * config.k), q(logp.size());
  train_policy.Forward(policy_params, batch, logp);
  train_critic.Forward(critic_params, batch, q);
  Agreement worst;
  for (size_t b = 0; b < graphs.size(); ++b) {
    EXPECT_TRUE(policy.Forward(graphs[b].input()).ok());
    EXPECT_TRUE(critic.Forward(graphs[b].input()).ok());
    for (int a = 0; a < config.k; ++a) {
      const size_t i = b * config.k + a;
      EXPECT_EQ(train_policy.mask()[i], policy.action_mask()[a]) << b << " " << a;
      if (policy.action_mask()[a]) {
        EXPECT_EQ(q[i], 0.0f);
        continue;
      }
      worst.logp = std::max(worst.logp, double(std::abs(logp[i] - policy.log_probs()[a])));
      worst.q = std::max(worst.q, double(std::abs(q[i] - critic.q_values()[a])));
    }
  }
  return worst;
}

TEST(TrainableNetworkTest, AModelTheTrainerWritesRunsTheSameInTheRuntime) {
  const NetworkConfig config;  // The published sizes.
  std::mt19937_64 rng(5);
  std::vector<Graph> graphs;
  for (const int n : {30, 120, 7}) graphs.push_back(RandomGraph(n, config.k, n / 2, rng));
  const Agreement worst =
      CompareWithRuntime(config, InitParameters(config, NetworkRole::kPolicy, 8),
                         InitParameters(config, NetworkRole::kCritic, 8), graphs);
  std::printf("trainer vs runtime (init weights): |logp| %.3g, |Q| %.3g\n", worst.logp, worst.q);
  EXPECT_LT(worst.logp, 1e-4);
  EXPECT_LT(worst.q, 1e-4);
}

// The published network's outputs on the shared parity cases, through the
// trainer's forward pass, all 16 cases in one batch.
TEST(TrainableNetworkParityTest, MatchesThePublishedNetworkBatched) {
  const auto dir = ariadne::testing::ReferenceDir();
  if (!std::filesystem::exists(dir / "network_cases.json")) {
    GTEST_SKIP() << "shared fixtures not found: " << dir;
  }
  const NetworkConfig config;
  std::vector<model_io::NamedTensor> policy_tensors, critic_tensors;
  std::string error;
  ASSERT_TRUE(model_io::ReadWeightsManifest((dir / "policy_weights.json").string(),
                                            &policy_tensors, &error))
      << error;
  ASSERT_TRUE(model_io::ReadWeightsManifest((dir / "critic_weights.json").string(),
                                            &critic_tensors, &error))
      << error;
  std::vector<float> policy_params, critic_params;
  ASSERT_TRUE(FromNamedTensors(ParameterLayout(config, NetworkRole::kPolicy), policy_tensors,
                               &policy_params, &error))
      << error;
  ASSERT_TRUE(FromNamedTensors(ParameterLayout(config, NetworkRole::kCritic), critic_tensors,
                               &critic_params, &error))
      << error;
  std::ifstream in(dir / "network_cases.json");
  const auto cases = nlohmann::json::parse(in)["cases"];
  std::vector<Graph> graphs;
  GraphBatch batch;
  batch.Clear(config.input_dim, config.k);
  for (const auto& c : cases) {
    const Graph g = ariadne::testing::FixtureCaseGraph(c, config.k);
    graphs.push_back(g);
  }
  for (const Graph& g : graphs) batch.Add(g.input());
  TrainableNetwork<float> policy(config, NetworkRole::kPolicy);
  TrainableNetwork<float> critic(config, NetworkRole::kCritic);
  std::vector<float> logp(size_t(batch.graphs()) * config.k), q(logp.size());
  policy.Forward(policy_params, batch, logp);
  critic.Forward(critic_params, batch, q);
  double worst_logp = 0.0, worst_q = 0.0;
  for (size_t b = 0; b < cases.size(); ++b) {
    const auto& c = cases[b];
    double q_scale = 0.0;
    for (const auto& v : c["expected_q"]) q_scale = std::max(q_scale, std::abs(v.get<double>()));
    for (int a = 0; a < config.k; ++a) {
      const size_t i = b * config.k + a;
      if (policy.mask()[i]) continue;
      const double logp_error = std::abs(logp[i] - c["expected_policy_logp"][a].get<double>());
      const double q_error = std::abs(q[i] - c["expected_q"][a].get<double>()) / q_scale;
      EXPECT_LE(logp_error, 1e-4) << c["map"] << " step " << c["step"] << " action " << a;
      EXPECT_LE(q_error, 1e-5) << c["map"] << " step " << c["step"] << " action " << a;
      worst_logp = std::max(worst_logp, logp_error);
      worst_q = std::max(worst_q, q_error);
    }
  }
  std::printf("trainer parity: max |logp error| %.3g, max Q error / max |Q| %.3g\n", worst_logp,
              worst_q);
  // And the runtime on the same weights agrees with the trainer case by case.
  const Agreement runtime = CompareWithRuntime(config, policy_params, critic_params, graphs);
  EXPECT_LT(runtime.logp, 1e-4);
}

}  // namespace
}  // namespace ariadne::trainer
