// The robot-facing Planner (planner.h) on its own: what a plan says (the
// argmax when greedy, the chosen node's position, draws that follow the
// policy's probabilities when sampling), a caller-given arena and the
// max_nodes override. Mostly on the corridor of planner_test_support.h with a
// tiny untrained network; the sampling test on the shipped model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/model.h"
#include "ariadne/planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_generator.h"
#include "model_io/model_writer.h"
#include "tests/emulation.h"
#include "tests/runtime/planner_test_support.h"
#include "tests/test_paths.h"

namespace ariadne {
namespace {

using testing::Belief;

// The corridor of planner_test_support.h: 14 lattice nodes and the start.
Belief Room() { return testing::Corridor(); }
constexpr Point kStart{32, 8};

class PlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    const NetworkConfig network = testing::CorridorNetwork();
    const std::vector<model_io::NamedTensor> tensors =
        model_io::InitTensors(network, NetworkRole::kPolicy, 3);
    ASSERT_TRUE(model_io::BuildModelFile(network, testing::CorridorConfig(), 20, tensors, {},
                                         model_io::Provenance{}, &bytes_, &error))
        << error;
    ASSERT_TRUE(model_.Load(bytes_).ok());
  }

  void Init(Planner& planner, PlannerConfig config = {}, std::span<std::byte> arena = {}) {
    const Status s = planner.Init(model_, config, arena);
    ASSERT_TRUE(s.ok()) << s.message();
  }

  std::vector<uint8_t> bytes_;
  Model model_;
};

TEST_F(PlannerTest, GreedyPlanIsTheArgmaxAndItsTargetIsTheChosenNodesPosition) {
  const Belief room = Room();
  Planner planner;
  Init(planner, {.oscillation_guard = false});
  ASSERT_TRUE(planner.Reset(room.view(), kStart).ok());
  for (int step = 0; step < 6; ++step) {
    PlanResult plan;
    ASSERT_TRUE(planner.Plan(&plan).ok()) << "step " << step;
    if (plan.done()) break;
    ASSERT_FALSE(plan.fallback);
    const ObservationBuilder& obs = planner.observation();
    const auto list = obs.neighbors(obs.current_node());
    ASSERT_GT(list.size(), size_t(2)) << "the test needs a choice";
    int argmax = -1;
    for (int a = 0; a < int(plan.log_probs.size()); ++a) {
      if (plan.action_mask[a]) continue;
      if (argmax < 0 || plan.log_probs[a] > plan.log_probs[argmax]) argmax = a;
    }
    EXPECT_EQ(plan.action, argmax) << "step " << step;
    ASSERT_GE(plan.action, 0);
    ASSERT_LT(plan.action, int(list.size()));
    EXPECT_EQ(plan.node, list[plan.action]);
    EXPECT_EQ(plan.target, obs.node_coords()[plan.node]) << "step " << step;
    EXPECT_EQ(plan.exploration, ExplorationState::kExploring);
    ASSERT_TRUE(planner.Update(room.view(), plan.target, {}).ok());
  }
}

// Pearson's chi-square of `counts` against `p` (entries with p = 0 must be
// empty) and its degrees of freedom.
double ChiSquare(const std::vector<int>& counts, const std::vector<double>& p, int n, int* df) {
  double chi = 0.0;
  *df = -1;
  for (size_t a = 0; a < p.size(); ++a) {
    if (p[a] == 0.0) {
      EXPECT_EQ(counts[a], 0) << "a masked action was drawn: " << a;
      continue;
    }
    const double expected = n * p[a];
    chi += (counts[a] - expected) * (counts[a] - expected) / expected;
    ++*df;
  }
  return chi;
}

// The untrained networks give nearly uniform probabilities, which would
// not tell a sampler from a uniform draw: this test takes the shipped model
// on a generated map, drives a greedy planner to the first state where three
// actions have a probability of at least 0.1 and two differ by a factor of 2,
// and draws from a sampling planner that saw the same maps.
TEST(PlannerSamplingTest, SampledPlansFollowThePolicysProbabilities) {
  std::vector<uint8_t> bytes;
  Model model;
  std::string error;
  ASSERT_TRUE(model_io::LoadModelFile(testing::ShippedModelPath(), &bytes, &model, &error))
      << error;
  sim::MapGeneratorConfig generator;
  generator.level = sim::MapLevel::kMedium;
  generator.seed = 7;
  const sim::GroundTruth truth = sim::GenerateDungeonMap(generator);
  sim::EpisodeConfig config;
  config.observation = model.observation_config();
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());

  Planner greedy, sampling;
  ASSERT_TRUE(greedy.Init(model, {.oscillation_guard = false}).ok());
  ASSERT_TRUE(sampling.Init(model, {.greedy = false, .seed = 11, .oscillation_guard = false}).ok());
  ASSERT_TRUE(greedy.Reset(episode.belief(), episode.robot()).ok());
  ASSERT_TRUE(sampling.Reset(episode.belief(), episode.robot()).ok());
  const Window full = Window::Full(truth.width, truth.height);
  std::vector<double> p;
  for (;;) {
    PlanResult plan;
    ASSERT_TRUE(greedy.Plan(&plan).ok());
    ASSERT_FALSE(plan.done()) << "no state with a spread-out distribution on " << truth.name;
    p.assign(plan.log_probs.size(), 0.0);
    int likely = 0;
    double lo = 1.0, hi = 0.0;
    for (size_t a = 0; a < p.size(); ++a) {
      if (plan.action_mask[a]) continue;
      p[a] = std::exp(double(plan.log_probs[a]));
      if (p[a] >= 0.1) ++likely, lo = std::min(lo, p[a]), hi = std::max(hi, p[a]);
    }
    if (likely >= 3 && hi > 2.0 * lo) break;
    sim::StepResult step;
    ASSERT_TRUE(episode.Step(plan.node, &step).ok());
    ASSERT_FALSE(episode.finished());
    ASSERT_TRUE(greedy.Update(episode.belief(), episode.robot(), full).ok());
    ASSERT_TRUE(sampling.Update(episode.belief(), episode.robot(), full).ok());
  }

  // Plan() reads the same observation each time; only the generator moves.
  // Under emulation fewer draws, still dozens for each pooled action.
  const int kDraws = testing::kEmulated ? 300 : 4000;
  std::vector<int> counts(p.size(), 0);
  for (int i = 0; i < kDraws; ++i) {
    PlanResult plan;
    ASSERT_TRUE(sampling.Plan(&plan).ok());
    ASSERT_EQ(plan.target, sampling.observation().node_coords()[plan.node]);
    ++counts[plan.action];
  }
  int df = 0;
  const double chi = ChiSquare(counts, p, kDraws, &df);
  ASSERT_GE(df, 2);
  // Pooled into the actions of p >= 0.1 and the rest, a correct sampler
  // exceeds the 0.999 quantile one run in a thousand (the seed is fixed).
  std::vector<int> pooled_counts;
  std::vector<double> pooled_p;
  int rest_count = 0;
  double rest_p = 0.0;
  for (size_t a = 0; a < p.size(); ++a) {
    if (p[a] >= 0.1) {
      pooled_counts.push_back(counts[a]);
      pooled_p.push_back(p[a]);
    } else {
      rest_count += counts[a];
      rest_p += p[a];
    }
  }
  pooled_counts.push_back(rest_count);
  pooled_p.push_back(rest_p);
  const double pooled = ChiSquare(pooled_counts, pooled_p, kDraws, &df);
  const double limit[] = {0.0, 10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12};
  ASSERT_LE(df, 8);
  EXPECT_LT(pooled, limit[df]) << "df " << df << "; unpooled chi-square " << chi;
  // The argmax alone (what a greedy planner draws) is far outside it.
  std::vector<int> argmax_only(pooled_p.size(), 0);
  argmax_only[std::max_element(pooled_p.begin(), pooled_p.end()) - pooled_p.begin()] = kDraws;
  EXPECT_GT(ChiSquare(argmax_only, pooled_p, kDraws, &df), 100.0);
}

TEST_F(PlannerTest, TheSameSeedGivesTheSameSampledPlans) {
  const Belief room = Room();
  std::vector<int> actions[2];
  for (std::vector<int>& run : actions) {
    Planner planner;
    Init(planner, {.greedy = false, .seed = 5});
    ASSERT_TRUE(planner.Reset(room.view(), kStart).ok());
    for (int i = 0; i < 50; ++i) {
      PlanResult plan;
      ASSERT_TRUE(planner.Plan(&plan).ok());
      run.push_back(plan.action);
    }
  }
  EXPECT_EQ(actions[0], actions[1]);
  EXPECT_GT(std::set<int>(actions[0].begin(), actions[0].end()).size(), size_t(1));
}

TEST_F(PlannerTest, CallerArenaHoldsEverythingAndPlansAsTheOwnedOne) {
  const PlannerConfig config;
  const size_t need = Planner::RequiredArenaBytes(model_, config);
  ASSERT_GT(need, size_t(0));
  // Fill the arena first: the planner must not depend on zeroed memory.
  std::vector<std::byte> arena(need, std::byte{0xA5});
  Planner caller, owned;
  Init(caller, config, arena);
  Init(owned, config);
  EXPECT_LE(caller.arena_used_bytes(), need);
  EXPECT_EQ(caller.arena_used_bytes(), owned.arena_used_bytes());

  const Belief room = Room();
  ASSERT_TRUE(caller.Reset(room.view(), kStart).ok());
  ASSERT_TRUE(owned.Reset(room.view(), kStart).ok());
  for (int step = 0; step < 5; ++step) {
    PlanResult a, b;
    ASSERT_TRUE(caller.Plan(&a).ok());
    ASSERT_TRUE(owned.Plan(&b).ok());
    if (a.done()) break;
    EXPECT_EQ(a.node, b.node);
    EXPECT_TRUE(std::equal(a.log_probs.begin(), a.log_probs.end(), b.log_probs.begin()));
    // The result's distribution lives in the caller's arena.
    const auto* p = reinterpret_cast<const std::byte*>(a.log_probs.data());
    EXPECT_TRUE(p >= arena.data() && p < arena.data() + arena.size());
    ASSERT_TRUE(caller.Update(room.view(), a.target, {}).ok());
    ASSERT_TRUE(owned.Update(room.view(), b.target, {}).ok());
  }

  std::vector<std::byte> small(need - 1);
  Planner too_small;
  const Status s = too_small.Init(model_, config, small);
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded) << s.message();
  EXPECT_NE(std::string(s.message()).find("RequiredArenaBytes"), std::string::npos) << s.message();
}

TEST_F(PlannerTest, MaxNodesOverridesTheModelsCapacity) {
  const PlannerConfig model_sized;
  const PlannerConfig smaller{.max_nodes = 12};
  EXPECT_LT(Planner::RequiredArenaBytes(model_, smaller),
            Planner::RequiredArenaBytes(model_, model_sized));
  Planner planner;
  Init(planner, smaller);
  EXPECT_EQ(planner.observation().config().max_nodes, 12);
  // The corridor's 14 lattice points and the start do not fit in 12.
  const Status s = planner.Reset(Room().view(), kStart);
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded) << s.message();

  Planner fits;
  Init(fits, {.max_nodes = 15});
  EXPECT_EQ(fits.observation().config().max_nodes, 15);
  ASSERT_TRUE(fits.Reset(Room().view(), kStart).ok());
  EXPECT_EQ(fits.observation().node_count(), 15);
  EXPECT_EQ(Planner::RequiredArenaBytes(model_, {.max_nodes = -1}), size_t(0));

  // Past the model's whole lattice and start (19 nodes) is memory no graph uses.
  Planner past;
  const Status too_many = past.Init(model_, {.max_nodes = 20});
  EXPECT_EQ(too_many.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(too_many.message()).find("lattice_cols * lattice_rows + 1"),
            std::string::npos)
      << too_many.message();
}

}  // namespace
}  // namespace ariadne
