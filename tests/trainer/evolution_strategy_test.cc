// AntitheticEs: which weights move, that it climbs a known objective, and
// that a restored state goes on exactly as the original.
#include "trainer/evolution_strategy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "trainer/parameters.h"

namespace ariadne::trainer {
namespace {

NetworkConfig SmallNetwork() {
  NetworkConfig n;
  n.embedding_dim = 16;
  n.heads = 2;
  n.encoder_layers = 1;
  n.feed_forward_dim = 32;
  return n;
}

// Whether weight i belongs to a tensor whose name starts with `prefix`.
std::vector<bool> InTensors(const ParameterLayout& layout, const std::string& prefix) {
  std::vector<bool> in(layout.total(), false);
  for (int t = 0; t < layout.tensor_count(); ++t) {
    if (std::string(layout.spec(t).name).rfind(prefix, 0) != 0) continue;
    for (size_t i = layout.offset(t); i < layout.offset(t) + layout.size(t); ++i) in[i] = true;
  }
  return in;
}

class EvolutionStrategyTest : public ::testing::Test {
 protected:
  EvolutionStrategyTest()
      : layout_(SmallNetwork(), NetworkRole::kPolicy),
        start_(InitParameters(SmallNetwork(), NetworkRole::kPolicy, 3)) {}
  ParameterLayout layout_;
  std::vector<float> start_;
};

TEST_F(EvolutionStrategyTest, OnlyTheTunedTensorsMove) {
  EvolutionSettings settings;
  settings.tuned_prefixes = {"pointer."};
  AntitheticEs es;
  std::string error;
  ASSERT_TRUE(es.Init(layout_, start_, settings, 1, &error)) << error;
  const std::vector<bool> tuned = InTensors(layout_, "pointer.");
  const std::vector<float> plus = es.Member(0, +1), minus = es.Member(0, -1);
  const std::vector<double> scores(settings.pairs, 1.0);
  es.Update(scores);
  size_t moved = 0;
  for (size_t i = 0; i < start_.size(); ++i) {
    if (!tuned[i]) {
      ASSERT_EQ(plus[i], start_[i]) << i;
      ASSERT_EQ(es.center()[i], start_[i]) << i;
      continue;
    }
    // The pair is symmetric about the centre.
    EXPECT_NEAR(plus[i] - start_[i], start_[i] - minus[i], 1e-6f) << i;
    moved += es.center()[i] != start_[i];
  }
  EXPECT_EQ(es.tuned_count(), moved);
  EXPECT_GT(moved, 0u);
}

TEST_F(EvolutionStrategyTest, ScoresOfZeroLeaveTheCentre) {
  AntitheticEs es;
  std::string error;
  ASSERT_TRUE(es.Init(layout_, start_, {}, 1, &error)) << error;
  es.Update(std::vector<double>(EvolutionSettings{}.pairs, 0.0));
  EXPECT_EQ(es.center(), start_);
  EXPECT_EQ(es.iteration(), 1);
}

// The score of a pair from the objective f(w) = -|w - target|^2 over the
// tuned weights: the centre must come much closer to the target, which it
// only does if the estimate points uphill.
TEST_F(EvolutionStrategyTest, ItClimbsAQuadraticObjective) {
  EvolutionSettings settings;
  settings.tuned_prefixes = {"pointer."};
  settings.learning_rate = 0.02;
  AntitheticEs es;
  std::string error;
  ASSERT_TRUE(es.Init(layout_, start_, settings, 7, &error)) << error;
  const std::vector<bool> tuned = InTensors(layout_, "pointer.");
  std::vector<float> target = start_;
  for (size_t i = 0; i < target.size(); ++i) {
    if (tuned[i]) target[i] += (i % 2 == 0 ? 0.05f : -0.05f);
  }
  auto distance = [&](const std::vector<float>& w) {
    double d = 0.0;
    for (size_t i = 0; i < w.size(); ++i) d += (w[i] - target[i]) * double(w[i] - target[i]);
    return std::sqrt(d);
  };
  const double before = distance(es.center());
  for (int t = 0; t < 150; ++t) {
    std::vector<double> scores(settings.pairs);
    for (int p = 0; p < settings.pairs; ++p) {
      const double plus = distance(es.Member(p, +1)), minus = distance(es.Member(p, -1));
      scores[p] = minus * minus - plus * plus;  // f(+) - f(-).
    }
    es.Update(scores);
  }
  EXPECT_LT(distance(es.center()), 0.5 * before);
}

TEST_F(EvolutionStrategyTest, ARestoredStateGoesOnAsTheOriginal) {
  AntitheticEs a, b;
  std::string error;
  ASSERT_TRUE(a.Init(layout_, start_, {}, 5, &error)) << error;
  ASSERT_TRUE(b.Init(layout_, start_, {}, 5, &error)) << error;
  EXPECT_EQ(a.Member(3, -1), b.Member(3, -1));  // The same seed, the same noise.
  const std::vector<double> scores{0.1, -0.2, 0.3, 0.0, 0.05, -0.01, 0.2, 0.1};
  a.Update(scores);
  AntitheticEs c;
  ASSERT_TRUE(c.Init(layout_, start_, {}, 5, &error)) << error;
  ASSERT_TRUE(c.Restore(a.state(), &error)) << error;
  EXPECT_NE(a.Member(0, +1), b.Member(0, +1));  // The next iteration draws new noise.
  EXPECT_EQ(a.Member(0, +1), c.Member(0, +1));
  a.Update(scores);
  c.Update(scores);
  EXPECT_EQ(a.center(), c.center());
  AntitheticEs::State wrong = a.state();
  wrong.scales.pop_back();
  EXPECT_FALSE(c.Restore(wrong, &error));
}

TEST_F(EvolutionStrategyTest, RefusesWhatCannotRun) {
  AntitheticEs es;
  std::string error;
  EvolutionSettings settings;
  settings.tuned_prefixes = {"no_such_tensor."};
  EXPECT_FALSE(es.Init(layout_, start_, settings, 1, &error));
  EXPECT_NE(error.find("no tensor"), std::string::npos) << error;
  settings = {};
  settings.sigma = 0.0;
  EXPECT_FALSE(es.Init(layout_, start_, settings, 1, &error));
  EXPECT_FALSE(es.Init(layout_, std::vector<float>(3), {}, 1, &error));
}

}  // namespace
}  // namespace ariadne::trainer
