// The incremental observation update must equal the full rebuild, state for
// state, over many random episodes on generated maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_generator.h"

namespace ariadne::sim {
namespace {

void ExpectSameObservation(const ObservationBuilder& a, const ObservationBuilder& b, int step) {
  ASSERT_EQ(a.node_count(), b.node_count()) << "step " << step;
  ASSERT_TRUE(std::ranges::equal(a.node_coords(), b.node_coords())) << "step " << step;
  ASSERT_TRUE(std::ranges::equal(a.utilities(), b.utilities())) << "step " << step;
  ASSERT_TRUE(std::ranges::equal(a.guidepost(), b.guidepost())) << "step " << step;
  ASSERT_TRUE(std::ranges::equal(a.frontiers(), b.frontiers())) << "step " << step;
  ASSERT_EQ(a.frontiers_removed(), b.frontiers_removed()) << "step " << step;
  for (int i = 0; i < a.node_count(); ++i) {
    ASSERT_TRUE(std::ranges::equal(a.neighbors(i), b.neighbors(i)))
        << "step " << step << " node " << i;
  }
}

struct Case {
  MapLevel level;
  UtilityRule rule;
};

class IncrementalVsFullTest : public ::testing::TestWithParam<Case> {};

TEST_P(IncrementalVsFullTest, RandomEpisodesAgreeAtEveryStep) {
  const Case c = GetParam();
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const GroundTruth truth = GenerateDungeonMap({.level = c.level, .seed = seed});
    EpisodeConfig incremental;
    incremental.observation.utility_rule = c.rule;
    incremental.done_rule = DoneRule::kTraining;
    EpisodeConfig full = incremental;
    full.update_mode = UpdateMode::kFullRebuild;
    Episode a;
    Episode b;
    ASSERT_TRUE(a.Reset(truth, incremental).ok());
    ASSERT_TRUE(b.Reset(truth, full).ok());
    ExpectSameObservation(a.observation(), b.observation(), 0);
    std::mt19937 rng(uint32_t(seed * 7919));
    while (!a.finished()) {
      const auto list = a.observation().neighbors(a.observation().current_node());
      if (list.size() < 2) break;
      const int target = list[1 + rng() % (list.size() - 1)];
      StepResult ra;
      StepResult rb;
      ASSERT_TRUE(a.Step(target, &ra).ok());
      ASSERT_TRUE(b.Step(target, &rb).ok());
      ASSERT_EQ(ra.reward, rb.reward);
      ASSERT_EQ(ra.done, rb.done);
      ExpectSameObservation(a.observation(), b.observation(), a.steps());
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Levels, IncrementalVsFullTest,
    ::testing::Values(Case{MapLevel::kEasy, UtilityRule::kPublished},
                      Case{MapLevel::kMedium, UtilityRule::kPublished},
                      Case{MapLevel::kComplex, UtilityRule::kPublished},
                      Case{MapLevel::kMedium, UtilityRule::kExact},
                      Case{MapLevel::kComplex, UtilityRule::kExact}),
    [](const auto& info) {
      return std::string(MapLevelName(info.param.level)) +
             (info.param.rule == UtilityRule::kPublished ? "Published" : "Exact");
    });

}  // namespace
}  // namespace ariadne::sim
