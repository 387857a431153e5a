// The critic probe: labelled decisions of held-out episodes, and an error
// that falls as a critic learns those labels.
#include "trainer/critic_probe.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ariadne/sim/map_generator.h"
#include "tests/trainer/one_openmp_thread.h"

namespace ariadne::trainer {
namespace {

TEST(CriticProbeTest, TheErrorFallsAsTheCriticLearnsTheLabels) {
  const ariadne::testing::OneOpenMpThread one_thread;
  std::vector<std::shared_ptr<const sim::GroundTruth>> maps;
  maps.push_back(std::make_shared<sim::GroundTruth>(
      sim::GenerateDungeonMap({.level = sim::MapLevel::kEasy, .seed = 21})));
  NetworkConfig network;
  network.embedding_dim = 16;
  network.heads = 2;
  network.encoder_layers = 1;
  network.feed_forward_dim = 32;
  ReplayBuffer probe(512, network.max_nodes, network.k);
  std::string error;
  ASSERT_TRUE(CollectCriticProbe(maps, "nearest", "utility10", 0.5, sim::EpisodeConfig{},
                                 /*privileged=*/false, /*ground_truth_critic=*/false, 1, &probe,
                                 &error))
      << error;
  SacConfig config;
  config.critic_learning_rate = 3e-3;
  DiscreteSac sac(network, config, 3);
  const CriticProbeStats before = MeasureCritic(probe, sac);
  ASSERT_GE(before.states, 8);
  EXPECT_GE(before.best_agreement, 0.0);
  EXPECT_LE(before.best_agreement, 1.0);
  // The labels differ between actions, and a random pick is not always best.
  EXPECT_GT(before.label_spread, 0.0);
  EXPECT_GT(before.chance_agreement, 0.0);
  EXPECT_LT(before.chance_agreement, 1.0);
  std::mt19937_64 rng(5);
  TransitionBatch batch;
  for (int i = 0; i < 150; ++i) {
    probe.Sample(32, rng, &batch);
    sac.Update(batch, /*update_policy=*/false);
  }
  const CriticProbeStats after = MeasureCritic(probe, sac);
  EXPECT_EQ(after.states, before.states);
  EXPECT_EQ(after.label_spread, before.label_spread);
  EXPECT_LT(after.centered_rmse, 0.9 * before.centered_rmse);
  EXPECT_LT(std::abs(after.value_bias), std::abs(before.value_bias));
}

TEST(CriticProbeTest, RefusesMoreDecisionsThanItHoldsRoomFor) {
  std::vector<std::shared_ptr<const sim::GroundTruth>> maps{std::make_shared<sim::GroundTruth>(
      sim::GenerateDungeonMap({.level = sim::MapLevel::kEasy, .seed = 4}))};
  ReplayBuffer probe(3, 360, 20);
  std::string error;
  EXPECT_FALSE(CollectCriticProbe(maps, "nearest", "utility10", 0.0, sim::EpisodeConfig{}, false,
                                  false, 1, &probe, &error));
  EXPECT_NE(error.find("more than 3 decisions"), std::string::npos) << error;
}

}  // namespace
}  // namespace ariadne::trainer
