#include "trainer/episode_collector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/planning/key_node_graph.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_generator.h"
#include "trainer/privileged_features.h"
#include "trainer/rollout_labeler.h"

namespace ariadne::trainer {
namespace {

// A utility10 episode on a generated map, every decision rollout-labelled
// over utility10, with `margin`.
EpisodeRecord CollectWithMargin(double margin, bool teach_policy = false) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kMedium, .seed = 11});
  CollectOptions options;
  options.label_fraction = 1.0;
  options.label_margin = margin;
  options.rollouts_teach_policy = teach_policy;
  const ObservationConfig& obs = options.episode.observation;
  std::string error;
  auto actor = baselines::MakePlanner("utility10", nullptr, obs.max_nodes, obs.k, 1, &error);
  auto base = baselines::MakePlanner("utility10", nullptr, obs.max_nodes, obs.k, 1, &error);
  EXPECT_NE(actor, nullptr) << error;
  EXPECT_NE(base, nullptr) << error;
  RolloutLabeler labeler(base.get(), obs.k);
  EpisodeRecord record;
  EXPECT_TRUE(CollectEpisode(truth, *actor, options, &labeler, 5, &record, &error)) << error;
  return record;
}

int FiniteCount(const std::vector<float>& q) {
  return int(std::count_if(q.begin(), q.end(), [](float v) { return !std::isnan(v); }));
}

// How much the best action's return beats the taken one's.
float Gap(const StepRecord& step) {
  float best = step.critic_target[step.action];
  for (const float v : step.critic_target) {
    if (!std::isnan(v)) best = std::max(best, v);
  }
  return best - step.critic_target[step.action];
}

// The margin keeps only the actor's own label where no action beats it by
// that much, and every label where one does.
TEST(EpisodeCollectorTest, LabelMarginKeepsTheTakenActionUnlessBeatenByTheMargin) {
  constexpr double kMargin = 0.05;
  const EpisodeRecord all = CollectWithMargin(0.0);
  const EpisodeRecord some = CollectWithMargin(kMargin);
  // The labels do not steer the actor: the same decisions each time.
  ASSERT_EQ(some.steps.size(), all.steps.size());
  int labelled = 0, beaten = 0;
  for (size_t i = 0; i < all.steps.size(); ++i) {
    const StepRecord& full = all.steps[i];
    const StepRecord& kept = some.steps[i];
    ASSERT_EQ(kept.action, full.action);
    ASSERT_EQ(kept.critic_target.size(), full.critic_target.size());
    if (full.critic_target.empty()) continue;
    ++labelled;
    ASSERT_FALSE(std::isnan(full.critic_target[full.action]));
    EXPECT_EQ(kept.critic_target[kept.action], full.critic_target[full.action]);
    if (Gap(full) >= kMargin) {
      ++beaten;
      for (size_t a = 0; a < full.critic_target.size(); ++a) {
        EXPECT_EQ(std::isnan(kept.critic_target[a]), std::isnan(full.critic_target[a]))
            << i << " " << a;
        if (!std::isnan(full.critic_target[a])) {
          EXPECT_EQ(kept.critic_target[a], full.critic_target[a]);
        }
      }
    } else {
      EXPECT_EQ(FiniteCount(kept.critic_target), 1) << i;
    }
  }
  // Both cases occur, and without the margin a label has more than one action.
  ASSERT_GT(labelled, 10);
  EXPECT_GT(beaten, 0);
  EXPECT_LT(beaten, labelled);
  EXPECT_TRUE(std::any_of(all.steps.begin(), all.steps.end(),
                          [](const StepRecord& s) { return FiniteCount(s.critic_target) > 1; }));
}

// Rollout labels are critic targets; they are policy targets too only when
// the policy imitates them.
TEST(EpisodeCollectorTest, RolloutsTeachThePolicyOnlyWhenAsked) {
  const EpisodeRecord critic_only = CollectWithMargin(0.0);
  const EpisodeRecord both = CollectWithMargin(0.0, /*teach_policy=*/true);
  ASSERT_EQ(critic_only.steps.size(), both.steps.size());
  int labelled = 0;
  for (size_t i = 0; i < both.steps.size(); ++i) {
    EXPECT_TRUE(critic_only.steps[i].policy_target.empty()) << i;
    EXPECT_EQ(critic_only.steps[i].critic_target.empty(), both.steps[i].critic_target.empty());
    const std::vector<float>& c = both.steps[i].critic_target;
    const std::vector<float>& p = both.steps[i].policy_target;
    ASSERT_EQ(c.size(), p.size()) << i;
    for (size_t a = 0; a < c.size(); ++a) {
      EXPECT_TRUE(std::isnan(c[a]) ? std::isnan(p[a]) : c[a] == p[a]) << i << " " << a;
    }
    labelled += !c.empty();
  }
  EXPECT_GT(labelled, 0);
}

}  // namespace
}  // namespace ariadne::trainer

namespace ariadne::trainer {
namespace {

// In the scale-free setting every recorded state is the policy's view of the
// observation (planning/key_node_graph.h), with its privileged features per
// view node: what the policy sees when the model runs.
TEST(EpisodeCollectorTest, TheScaleFreeSettingRecordsThePolicysView) {
  const sim::GroundTruth truth = sim::GenerateDungeonMap({1280, 960, sim::MapLevel::kComplex, 3});
  CollectOptions options;
  sim::EpisodeConfig scale_free;
  scale_free.observation = sim::ScaleFreeObservation();
  options.episode = sim::EpisodeConfigForMap(truth, scale_free);
  options.episode.max_steps = 60;
  options.privileged = true;
  const ObservationConfig& obs = options.episode.observation;
  std::string error;
  auto actor = baselines::MakePlanner("nearest", nullptr, obs.max_nodes, obs.k, 1, &error);
  ASSERT_NE(actor, nullptr) << error;
  EpisodeRecord record;
  ASSERT_TRUE(CollectEpisode(truth, *actor, options, nullptr, 5, &record, &error)) << error;
  ASSERT_GT(record.states.size(), 30u);

  // Replay the same moves and compare each state with a view built here.
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, options.episode).ok());
  planning::KeyNodeGraph view;
  ASSERT_TRUE(view.Init(obs, obs.max_nodes).ok());
  actor->Reset();
  int smaller = 0;
  for (size_t i = 0; i < record.states.size(); ++i) {
    ASSERT_TRUE(view.Build(episode.observation()).ok());
    const GraphRecord& g = record.states[i];
    ASSERT_EQ(g.node_count, view.node_count()) << "state " << i;
    EXPECT_EQ(g.current, view.current());
    EXPECT_TRUE(std::equal(g.features.begin(), g.features.end(), view.features().begin()));
    EXPECT_EQ(g.privileged.size(), size_t(view.node_count()) * kPrivilegedFeatureDim);
    smaller += g.node_count < episode.observation().node_count() ? 1 : 0;
    if (i + 1 == record.states.size()) break;
    int next = -1;
    ASSERT_TRUE(actor->Plan(episode.belief(), episode.observation(), &next).ok());
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(next, &result).ok());
  }
  EXPECT_GT(smaller, 0) << "the view summarised part of the graph";
}

}  // namespace
}  // namespace ariadne::trainer
