#include "trainer/discrete_sac.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/trainer/gradient_check.h"
#include "trainer/adam.h"
#include "trainer/parameters.h"
#include "trainer/sac_losses.h"

namespace ariadne::trainer {
namespace {

NetworkConfig TinyConfig() {
  NetworkConfig c;
  c.embedding_dim = 8;
  c.heads = 2;
  c.encoder_layers = 1;
  c.decoder_layers = 1;
  c.feed_forward_dim = 12;
  c.k = 5;
  return c;
}

// A line of n nodes, each listing itself and up to k - 1 nodes around it.
struct LineGraph {
  int n, k, current;
  std::vector<float> features;
  std::vector<int32_t> neighbors;
  std::vector<uint8_t> counts;
  LineGraph(int n_, int k_, int current_, float shift) : n(n_), k(k_), current(current_) {
    for (int i = 0; i < n; ++i) {
      features.insert(features.end(), {0.1f * i + shift, 0.05f * i, float(i % 3) / 3, i < 2 ? 1.f : 0.f});
      int c = 0;
      neighbors.push_back(i);
      ++c;
      for (int j = 1; c < k && j < n; ++j) {
        for (const int other : {i - j, i + j}) {
          if (c < k && other >= 0 && other < n) neighbors.push_back(other), ++c;
        }
      }
      while (int(neighbors.size()) < (i + 1) * k) neighbors.push_back(0);
      counts.push_back(uint8_t(c));
    }
  }
  planning::GraphInput input() const {
    return {n, features.data(), neighbors.data(), counts.data(), k, current};
  }
};

GraphBatch Batch(const NetworkConfig& c) {
  GraphBatch batch;
  batch.Clear(c.input_dim, c.k);
  batch.Add(LineGraph(7, c.k, 3, 0.0f).input());
  batch.Add(LineGraph(9, c.k, 5, 0.2f).input());
  batch.Add(LineGraph(6, c.k, 2, 0.4f).input());
  return batch;
}

// The published policy loss through the whole policy network, in double,
// against central differences (its gradient reaches every parameter).
TEST(SacLossesTest, PolicyLossGradientMatchesFiniteDifferences) {
  const NetworkConfig config = TinyConfig();
  TrainableNetwork<double> policy(config, NetworkRole::kPolicy);
  const std::vector<float> init = InitParameters(config, NetworkRole::kPolicy, 4);
  std::vector<double> params(init.begin(), init.end());
  std::mt19937_64 rng(3);
  for (double& p : params) p = 1.5 * p + std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
  const GraphBatch batch = Batch(config);
  const auto q = testing::RandomVector(size_t(batch.graphs()) * config.k, rng, 5.0);
  const double alpha = 0.3;
  std::vector<double> logp(q.size()), d_logp(q.size());
  auto loss = [&] {
    policy.Forward(params, batch, logp);
    return PolicyLoss<double>(logp, q, policy.mask(), config.k, alpha, d_logp);
  };
  loss();
  std::vector<double> grad(params.size(), 0.0);
  policy.Backward(params, batch, d_logp, grad);
  double norm = 0.0;
  for (const double g : grad) norm += std::abs(g);
  EXPECT_GT(norm, 1e-3);
  EXPECT_LT(testing::WorstGradientError(params, grad, loss), 1e-6);
}

TEST(SacLossesTest, CriticAndCloneLossGradientsMatchFiniteDifferences) {
  const NetworkConfig config = TinyConfig();
  TrainableNetwork<double> critic(config, NetworkRole::kCritic);
  const std::vector<float> init = InitParameters(config, NetworkRole::kCritic, 5);
  std::vector<double> params(init.begin(), init.end());
  const GraphBatch batch = Batch(config);
  std::mt19937_64 rng(4);
  const size_t outputs = size_t(batch.graphs()) * config.k;
  const auto target = testing::RandomVector(outputs, rng, 3.0);
  std::vector<uint8_t> use(outputs, 0);
  use[1] = use[config.k + 2] = use[config.k + 3] = use[2 * config.k + 1] = 1;  // Unmasked entries.
  std::vector<double> q(outputs), d_q(outputs);
  auto loss = [&] {
    critic.Forward(params, batch, q);
    return CriticLoss<double>(q, target, use, d_q);
  };
  loss();
  std::vector<double> grad(params.size(), 0.0);
  critic.Backward(params, batch, d_q, grad);
  EXPECT_LT(testing::WorstGradientError(params, grad, loss), 1e-6);

  TrainableNetwork<double> policy(config, NetworkRole::kPolicy);
  const std::vector<float> policy_init = InitParameters(config, NetworkRole::kPolicy, 6);
  std::vector<double> policy_params(policy_init.begin(), policy_init.end());
  const std::vector<int32_t> expert{1, 3, 2};
  std::vector<double> logp(outputs), d_logp(outputs);
  auto clone_loss = [&] {
    policy.Forward(policy_params, batch, logp);
    return CloneLoss<double>(logp, expert, config.k, d_logp);
  };
  clone_loss();
  std::vector<double> policy_grad(policy_params.size(), 0.0);
  policy.Backward(policy_params, batch, d_logp, policy_grad);
  EXPECT_LT(testing::WorstGradientError(policy_params, policy_grad, clone_loss), 1e-6);
}

TEST(SacLossesTest, LabelImitationGradientMatchesFiniteDifferences) {
  const NetworkConfig config = TinyConfig();
  TrainableNetwork<double> policy(config, NetworkRole::kPolicy);
  const std::vector<float> init = InitParameters(config, NetworkRole::kPolicy, 7);
  std::vector<double> params(init.begin(), init.end());
  const GraphBatch batch = Batch(config);
  const size_t outputs = size_t(batch.graphs()) * config.k;
  std::vector<float> labels(outputs, NAN);
  labels[1] = -2.0f, labels[2] = -1.5f, labels[config.k + 3] = -4.0f, labels[config.k + 1] = -3.9f;
  std::vector<double> logp(outputs), d_logp(outputs, 0.0);
  auto loss = [&] {
    policy.Forward(params, batch, logp);
    double total = 0.0;
    for (int b = 0; b < 2; ++b) {  // The third graph has no labels.
      total += LabelImitationLoss<double>(logp.data() + b * config.k, labels.data() + b * config.k,
                                          config.k, 0.5, size_t(batch.graphs()),
                                          d_logp.data() + b * config.k);
    }
    return total;
  };
  loss();
  std::vector<double> grad(params.size(), 0.0);
  policy.Backward(params, batch, d_logp, grad);
  EXPECT_LT(testing::WorstGradientError(params, grad, loss), 1e-6);
}

TEST(AdamTest, FirstStepMovesEveryParameterByTheLearningRate) {
  // With bias correction, Adam's first step is lr * g / (|g| + eps).
  Adam adam(3, 0.01);
  std::vector<float> p{1.0f, -2.0f, 0.5f};
  const std::vector<float> g{0.3f, -4.0f, 1e-3f};
  adam.Step(p, g);
  EXPECT_NEAR(p[0], 0.99f, 1e-6f);
  EXPECT_NEAR(p[1], -1.99f, 1e-6f);
  EXPECT_NEAR(p[2], 0.49f, 1e-5f);
  EXPECT_EQ(adam.steps(), 1);
}

TEST(AdamTest, ClipGradientNormScalesOnlyAboveTheLimit) {
  std::vector<float> g{3.0f, 4.0f};
  EXPECT_DOUBLE_EQ(ClipGradientNorm(g, 10.0), 5.0);
  EXPECT_FLOAT_EQ(g[0], 3.0f);
  EXPECT_NEAR(ClipGradientNorm(g, 1.0), 5.0, 1e-9);
  EXPECT_NEAR(std::hypot(g[0], g[1]), 1.0, 1e-5);
}

// Replay transitions that share a fixed cost-to-go label: the critics must
// learn it and the policy must come to prefer the cheapest action.
GraphRecord Record(const LineGraph& graph) {
  GraphRecord record;
  record.node_count = graph.n;
  record.current = graph.current;
  record.features = graph.features;
  record.counts = graph.counts;
  for (const int32_t v : graph.neighbors) record.neighbors.push_back(int16_t(v));
  return record;
}

enum class Target { kCritic, kPolicy };

// Six transitions out of `graph`, each with `labels` as its critic or its
// policy target. Next states with a shorter list at the robot's node than
// the state's: the labels belong to the state's actions, whatever the next
// state's mask.
void FillReplay(const NetworkConfig& config, const LineGraph& graph,
                const std::vector<float>& labels, ReplayBuffer* replay,
                Target target = Target::kCritic, bool done = false) {
  const GraphRecord record = Record(graph);
  const GraphRecord next_record = Record(LineGraph(3, config.k, 0, 0.1f));
  for (int t = 0; t < 6; ++t) {
    StepRecord step;
    step.action = 1 + t % 4;
    step.reward = -1.0f;
    step.done = done;
    (target == Target::kCritic ? step.critic_target : step.policy_target) = labels;
    EpisodeRecord pair;
    pair.states = {record, next_record};
    pair.steps = {step};
    ASSERT_EQ(replay->Add(pair), 1);
  }
}

// A `role` network's k outputs on `graph` alone.
std::vector<float> Outputs(const NetworkConfig& config, NetworkRole role,
                           const std::vector<float>& params, const LineGraph& graph) {
  TrainableNetwork<float> network(config, role);
  GraphBatch one;
  one.Clear(config.input_dim, config.k);
  one.Add(graph.input());
  std::vector<float> out(config.k);
  network.Forward(params, one, out);
  return out;
}

// The policy's k log-probabilities on `graph` alone.
std::vector<float> PolicyLogProbs(const NetworkConfig& config, const std::vector<float>& params,
                                  const LineGraph& graph) {
  return Outputs(config, NetworkRole::kPolicy, params, graph);
}

// The "sac" objective alone, at the learning rates that make the tests quick.
SacConfig QuickSac() {
  SacConfig c;
  c.batch_size = 8;
  c.policy_learning_rate = 3e-3;
  c.critic_learning_rate = 3e-3;
  return c;
}

TEST(DiscreteSacTest, LearnsRolloutLabelsAndThePolicyFollowsTheCritic) {
  const NetworkConfig config = TinyConfig();
  const SacConfig sac_config = QuickSac();
  DiscreteSac sac(config, sac_config, 9);
  ReplayBuffer replay(32, 16, config.k);
  const LineGraph graph(8, config.k, 4, 0.0f);
  // Action 2 costs least.
  FillReplay(config, graph, {NAN, -3.0f, -1.0f, -4.0f, -5.0f}, &replay);
  std::mt19937_64 rng(1);
  TransitionBatch batch;
  double first_loss = 0.0, last_loss = 0.0;
  for (int i = 0; i < 300; ++i) {
    replay.Sample(sac_config.batch_size, rng, &batch);
    const SacStats stats = sac.Update(batch);
    if (i == 0) first_loss = stats.critic_loss;
    last_loss = stats.critic_loss;
    EXPECT_TRUE(std::isfinite(stats.policy_loss));
  }
  EXPECT_LT(last_loss, 0.05 * first_loss);
  const std::vector<float> logp = PolicyLogProbs(config, sac.state().policy, graph);
  EXPECT_EQ(std::max_element(logp.begin() + 1, logp.end()) - logp.begin(), 2);
  // Both critics learnt every label.
  const float labels[] = {0.0f, -3.0f, -1.0f, -4.0f, -5.0f};
  for (const auto* params : {&sac.state().critic1, &sac.state().critic2}) {
    const std::vector<float> q = Outputs(config, NetworkRole::kCritic, *params, graph);
    for (int a = 1; a < config.k; ++a) EXPECT_NEAR(q[a], labels[a], 0.3) << a;
  }
  EXPECT_EQ(sac.iterations(), 300);
}

// The same iterations with the batch split over two threads
// (DataParallelNetwork) learn the same weights, up to the order of the sums.
TEST(DiscreteSacTest, UpdateOnTwoThreadsMatchesOneThread) {
  const NetworkConfig config = TinyConfig();
  const SacConfig sac_config = QuickSac();
  ReplayBuffer replay(32, 16, config.k);
  // Unlabelled: the critics learn the bootstrapped target, which needs the
  // policy's and the target critics' next-state passes too.
  FillReplay(config, LineGraph(8, config.k, 4, 0.0f), std::vector<float>(config.k, NAN), &replay);
  const int threads = omp_get_max_threads();
  std::vector<DiscreteSac::State> learnt;
  for (const int n : {1, 2}) {
    omp_set_num_threads(n);
    DiscreteSac sac(config, sac_config, 9);
    std::mt19937_64 rng(1);
    TransitionBatch batch;
    for (int i = 0; i < 5; ++i) {
      replay.Sample(sac_config.batch_size, rng, &batch);
      sac.Update(batch);
    }
    learnt.push_back(sac.state());
  }
  omp_set_num_threads(threads);
  const auto expect_close = [](const std::vector<float>& a, const std::vector<float>& b,
                               const std::vector<float>& start) {
    ASSERT_EQ(a.size(), b.size());
    double moved = 0.0, worst = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
      moved = std::max(moved, double(std::abs(a[i] - start[i])));
      worst = std::max(worst, double(std::abs(a[i] - b[i])));
    }
    EXPECT_GT(moved, 1e-3);  // The weights learnt something to compare.
    EXPECT_LT(worst, 1e-3 * moved);
  };
  const DiscreteSac fresh(config, sac_config, 9);
  expect_close(learnt[0].policy, learnt[1].policy, fresh.state().policy);
  expect_close(learnt[0].critic1, learnt[1].critic1, fresh.state().critic1);
  expect_close(learnt[0].critic2, learnt[1].critic2, fresh.state().critic2);
}

// Label imitation alone moves the policy to softmax(label / temperature) and
// leaves the critics, their optimisers and the temperature as they were.
TEST(DiscreteSacTest, ImitationStepLearnsTheSoftArgmaxOfTheLabelsAlone) {
  const NetworkConfig config = TinyConfig();
  SacConfig sac_config;
  sac_config.batch_size = 8;
  sac_config.policy_learning_rate = 3e-3;
  sac_config.label_imitation_temperature = 1.0;
  DiscreteSac sac(config, sac_config, 9);
  const DiscreteSac::State before = sac.state();
  ReplayBuffer replay(32, 16, config.k);
  const LineGraph graph(8, config.k, 4, 0.0f);
  const std::vector<float> labels = {NAN, -3.0f, -1.0f, -4.0f, -1.5f};
  FillReplay(config, graph, labels, &replay, Target::kPolicy);
  std::mt19937_64 rng(1);
  TransitionBatch batch;
  double first_loss = 0.0, last_loss = 0.0;
  for (int i = 0; i < 400; ++i) {
    replay.Sample(sac_config.batch_size, rng, &batch);
    const SacStats stats = sac.ImitationStep(batch);
    if (i == 0) first_loss = stats.policy_loss;
    last_loss = stats.policy_loss;
  }
  EXPECT_LT(last_loss, first_loss);
  const std::vector<float> logp = PolicyLogProbs(config, sac.state().policy, graph);
  double sum = 0.0;
  for (int a = 1; a < config.k; ++a) sum += std::exp(double(labels[a]));
  for (int a = 1; a < config.k; ++a) {
    EXPECT_NEAR(std::exp(logp[a]), std::exp(double(labels[a])) / sum, 0.03) << a;
  }
  EXPECT_EQ(sac.state().critic1, before.critic1);
  EXPECT_EQ(sac.state().critic2, before.critic2);
  EXPECT_EQ(sac.state().log_alpha, before.log_alpha);
  EXPECT_NE(sac.state().policy, before.policy);
  EXPECT_EQ(sac.iterations(), 400);
}

// A policy target (DAgger's 0 at the expert's action) never reaches the
// critics: with SAC and label imitation they learn the terminal reward, -1,
// and the policy learns the targeted action.
TEST(DiscreteSacTest, PolicyTargetsDoNotReachTheCritics) {
  const NetworkConfig config = TinyConfig();
  SacConfig sac_config = QuickSac();
  sac_config.policy_objective = PolicyObjective::kSacAndLabelImitation;
  sac_config.label_imitation_temperature = 1.0;
  DiscreteSac sac(config, sac_config, 9);
  ReplayBuffer replay(32, 16, config.k);
  const LineGraph graph(8, config.k, 4, 0.0f);
  FillReplay(config, graph, {NAN, NAN, NAN, 0.0f, NAN}, &replay, Target::kPolicy, /*done=*/true);
  std::mt19937_64 rng(1);
  TransitionBatch batch;
  for (int i = 0; i < 300; ++i) {
    replay.Sample(sac_config.batch_size, rng, &batch);
    sac.Learn(batch);
  }
  // FillReplay's actions are 1 to 4, each with reward -1 and done.
  const std::vector<float> q = Outputs(config, NetworkRole::kCritic, sac.state().critic1, graph);
  for (int a = 1; a < config.k; ++a) EXPECT_NEAR(q[a], -1.0f, 0.2) << a;
  const std::vector<float> logp = PolicyLogProbs(config, sac.state().policy, graph);
  EXPECT_EQ(std::max_element(logp.begin() + 1, logp.end()) - logp.begin(), 3);
}

// Learn() runs the configured objective: imitation only trains no critic.
TEST(DiscreteSacTest, LearnFollowsThePolicyObjective) {
  const NetworkConfig config = TinyConfig();
  SacConfig sac_config;
  sac_config.batch_size = 8;
  sac_config.label_imitation_temperature = 1.0;
  ReplayBuffer replay(32, 16, config.k);
  FillReplay(config, LineGraph(8, config.k, 4, 0.0f), {NAN, 0.0f, NAN, NAN, NAN}, &replay,
             Target::kPolicy);
  std::mt19937_64 rng(1);
  TransitionBatch batch;
  replay.Sample(sac_config.batch_size, rng, &batch);
  for (const PolicyObjective objective :
       {PolicyObjective::kSac, PolicyObjective::kSacAndLabelImitation,
        PolicyObjective::kImitationOnly}) {
    sac_config.policy_objective = objective;
    DiscreteSac sac(config, sac_config, 9);
    const DiscreteSac::State before = sac.state();
    sac.Learn(batch);
    EXPECT_EQ(sac.state().critic1 == before.critic1, objective == PolicyObjective::kImitationOnly);
    EXPECT_NE(sac.state().policy, before.policy);
  }
}

}  // namespace
}  // namespace ariadne::trainer
