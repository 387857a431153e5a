#include "ariadne/sim/episode_runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <utility>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/line_of_sight.h"
#include "ariadne/sim/map_generator.h"

namespace ariadne::sim {
namespace {

// Nearest-frontier, except for the decisions `script` takes: given the
// 1-based decision number, it returns true after writing the status to return
// (and, for ok, the node), or false to leave the decision to nearest.
class ScriptedPlanner : public GraphPlanner {
 public:
  using Script = std::function<bool(int decision, const ObservationBuilder&, int*, Status*)>;

  explicit ScriptedPlanner(Script script, bool along_graph = true)
      : script_(std::move(script)), along_graph_(along_graph) {
    EXPECT_TRUE(nearest_.Init(ObservationConfig{}.max_nodes, ObservationConfig{}.k).ok());
  }

  const char* name() const override { return "scripted"; }
  void Reset() override {
    decisions_ = 0;
    ++resets_;
  }
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override {
    ++decisions_;
    Status status;
    if (script_ && script_(decisions_, observation, next_node, &status)) return status;
    return nearest_.Plan(belief, observation, next_node);
  }
  bool MovesAlongGraph() const override { return along_graph_; }

  int decisions() const { return decisions_; }
  int resets() const { return resets_; }

 private:
  Script script_;
  bool along_graph_;
  baselines::NearestFrontierPlanner nearest_;
  int decisions_ = 0;
  int resets_ = 0;
};

// Everything the observer saw, and an optional stop.
class Recorder : public EpisodeObserver {
 public:
  bool OnDecision(const Episode& episode, const Decision& d) override {
    EXPECT_EQ(d.step, episode.steps() + 1);
    EXPECT_EQ(d.from, episode.observation().current_node());
    EXPECT_GE(d.plan_ms, 0.0);
    decisions.push_back(d);
    return stop_at_decision != d.step;
  }
  bool OnStep(const Episode& episode, const Decision& d, const StepResult& result) override {
    EXPECT_EQ(d.step, episode.steps());
    EXPECT_EQ(episode.robot(), episode.observation().node_coords()[d.target]);
    EXPECT_EQ(episode.observation().current_node(), d.target);
    steps.push_back(d);
    rewards.push_back(result.reward);
    return stop_at_step != d.step;
  }

  std::vector<Decision> decisions;
  std::vector<Decision> steps;
  std::vector<double> rewards;
  int stop_at_decision = -1;
  int stop_at_step = -1;
};

GroundTruth Map() { return GenerateDungeonMap({.level = MapLevel::kMedium, .seed = 2}); }

TEST(EpisodeRunnerTest, ObserverSeesEveryDecisionAndStepOfTheHandWrittenLoop) {
  const GroundTruth truth = Map();
  // The loop RunEpisode() replaces, by hand.
  Episode manual;
  ASSERT_TRUE(manual.Reset(truth, EpisodeConfig{}).ok());
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(ObservationConfig{}.max_nodes, ObservationConfig{}.k).ok());
  std::vector<double> manual_rewards;
  while (!manual.finished()) {
    int next = -1;
    if (!nearest.Plan(manual.belief(), manual.observation(), &next).ok()) break;
    StepResult r;
    ASSERT_TRUE(manual.Step(next, &r).ok());
    manual_rewards.push_back(r.reward);
  }
  ASSERT_GT(manual.steps(), 5);

  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  ScriptedPlanner planner(nullptr);
  Recorder recorder;
  RunReport report;
  ASSERT_TRUE(RunEpisode(episode, planner, {}, &recorder, &report).ok());
  EXPECT_EQ(planner.resets(), 1);
  EXPECT_EQ(report.stop, manual.done() ? RunStop::kFinished : RunStop::kNoTarget);
  EXPECT_EQ(report.steps, episode.steps());
  EXPECT_EQ(episode.trajectory(), manual.trajectory());
  EXPECT_EQ(recorder.rewards, manual_rewards);
  ASSERT_EQ(int(recorder.steps.size()), episode.steps());
  for (int i = 0; i < episode.steps(); ++i) {
    EXPECT_EQ(recorder.decisions[i].step, i + 1);
    EXPECT_EQ(recorder.steps[i].step, i + 1);
    EXPECT_EQ(recorder.steps[i].target, recorder.decisions[i].target);
    EXPECT_EQ(episode.trajectory()[i + 1],
              episode.observation().node_coords()[recorder.steps[i].target]);
  }
  EXPECT_EQ(report.last.step,
            report.stop == RunStop::kNoTarget ? episode.steps() + 1 : episode.steps());
}

TEST(EpisodeRunnerTest, APlannerErrorStopsTheRunWithThatStatus) {
  const GroundTruth truth = Map();
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  const Status failure(StatusCode::kCapacityExceeded, "scripted planner failure");
  ScriptedPlanner planner([&](int decision, const ObservationBuilder&, int*, Status* s) {
    if (decision != 3) return false;
    *s = failure;
    return true;
  });
  Recorder recorder;
  RunReport report;
  const Status s = RunEpisode(episode, planner, {}, &recorder, &report);
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded);
  EXPECT_EQ(s.message(), failure.message());
  EXPECT_EQ(report.stop, RunStop::kPlannerError);
  EXPECT_EQ(report.status.message(), failure.message());
  EXPECT_EQ(report.last.step, 3);
  EXPECT_EQ(report.last.target, -1);
  EXPECT_EQ(episode.steps(), 2);
  EXPECT_EQ(recorder.steps.size(), 2u);
  EXPECT_EQ(recorder.decisions.size(), 2u);  // The failed decision chose nothing.
  EXPECT_EQ(planner.decisions(), 3);
}

TEST(EpisodeRunnerTest, NothingToExploreEndsTheRunWithoutAnError) {
  const GroundTruth truth = Map();
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  ScriptedPlanner planner([](int decision, const ObservationBuilder&, int*, Status* s) {
    if (decision != 2) return false;
    *s = Status(StatusCode::kFailedPrecondition, "nothing left");
    return true;
  });
  RunReport report;
  ASSERT_TRUE(RunEpisode(episode, planner, {}, nullptr, &report).ok());
  EXPECT_EQ(report.stop, RunStop::kNoTarget);
  EXPECT_STREQ(report.status.message(), "nothing left");
  EXPECT_EQ(episode.steps(), 1);
  EXPECT_FALSE(episode.finished());
}

TEST(EpisodeRunnerTest, AStepErrorStopsTheRunWithTheStepStatus) {
  const GroundTruth truth = Map();
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  // The robot's own node is never a valid target.
  ScriptedPlanner planner([](int decision, const ObservationBuilder& obs, int* next, Status*) {
    if (decision != 2) return false;
    *next = obs.current_node();
    return true;
  });
  Recorder recorder;
  RunReport report;
  const Status s = RunEpisode(episode, planner, {}, &recorder, &report);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "target is the robot's own node");
  EXPECT_EQ(report.stop, RunStop::kStepError);
  EXPECT_EQ(report.last.step, 2);
  EXPECT_EQ(report.last.target, report.last.from);
  EXPECT_EQ(episode.steps(), 1);
  EXPECT_EQ(recorder.decisions.size(), 2u);
  EXPECT_EQ(recorder.steps.size(), 1u);
}

TEST(EpisodeRunnerTest, TheObserverCanStopTheRun) {
  const GroundTruth truth = Map();
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  ScriptedPlanner planner(nullptr);
  Recorder after_step;
  after_step.stop_at_step = 2;
  RunReport report;
  ASSERT_TRUE(RunEpisode(episode, planner, {}, &after_step, &report).ok());
  EXPECT_EQ(report.stop, RunStop::kObserver);
  EXPECT_EQ(episode.steps(), 2);

  Recorder before_move;
  before_move.stop_at_decision = 3;
  ASSERT_TRUE(RunEpisode(episode, planner, {.reset_planner = false}, &before_move, &report).ok());
  EXPECT_EQ(report.stop, RunStop::kObserver);
  EXPECT_EQ(episode.steps(), 2);  // Stopped before the move.
  EXPECT_EQ(before_move.decisions.size(), 1u);
  EXPECT_TRUE(before_move.steps.empty());
  EXPECT_EQ(planner.resets(), 1);
}

TEST(EpisodeRunnerTest, AStepBudgetSplitsARunWithoutChangingIt) {
  const GroundTruth truth = Map();
  Episode whole;
  ASSERT_TRUE(whole.Reset(truth, EpisodeConfig{}).ok());
  ScriptedPlanner planner(nullptr);
  ASSERT_TRUE(RunEpisode(whole, planner).ok());

  Episode parts;
  ASSERT_TRUE(parts.Reset(truth, EpisodeConfig{}).ok());
  RunReport report;
  ASSERT_TRUE(RunEpisode(parts, planner, {.max_steps = 3}, nullptr, &report).ok());
  EXPECT_EQ(report.stop, RunStop::kStepBudget);
  EXPECT_EQ(report.steps, 3);
  EXPECT_EQ(parts.steps(), 3);
  ASSERT_TRUE(RunEpisode(parts, planner, {.reset_planner = false}, nullptr, &report).ok());
  EXPECT_EQ(report.steps, whole.steps() - 3);
  EXPECT_EQ(parts.trajectory(), whole.trajectory());
}

// A node the robot sees along a clear line that is not one of its neighbours.
int OffGraphNode(const Episode& episode) {
  const ObservationBuilder& obs = episode.observation();
  const auto list = obs.neighbors(obs.current_node());
  for (int i = obs.node_count() - 1; i >= 0; --i) {
    if (std::find(list.begin(), list.end(), i) == list.end() &&
        LineOfSightClear(episode.belief(), episode.robot(), obs.node_coords()[i])) {
      return i;
    }
  }
  return -1;
}

TEST(EpisodeRunnerTest, TheMoveRuleFollowsThePlanner) {
  const GroundTruth truth = GenerateDungeonMap({.level = MapLevel::kEasy, .seed = 1});
  for (const bool along_graph : {true, false}) {
    Episode episode;
    ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
    const int off = OffGraphNode(episode);
    ASSERT_GE(off, 0);
    ScriptedPlanner planner(
        [off](int, const ObservationBuilder&, int* next, Status*) {
          *next = off;
          return true;
        },
        along_graph);
    Recorder recorder;
    RunReport report;
    const Status s = RunEpisode(episode, planner, {.max_steps = 1}, &recorder, &report);
    if (along_graph) {
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.message();
      EXPECT_EQ(report.stop, RunStop::kStepError);
      EXPECT_EQ(episode.steps(), 0);
    } else {
      ASSERT_TRUE(s.ok()) << s.message();
      EXPECT_EQ(report.stop, RunStop::kStepBudget);
      EXPECT_EQ(episode.robot(), episode.observation().node_coords()[off]);
    }
  }
}

TEST(EpisodeRunnerTest, RefusesAnEpisodeThatWasNotReset) {
  Episode episode;
  ScriptedPlanner planner(nullptr);
  RunReport report;
  EXPECT_EQ(RunEpisode(episode, planner, {}, nullptr, &report).code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(planner.decisions(), 0);
  const GroundTruth truth = Map();
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  EXPECT_EQ(RunEpisode(episode, planner, {.max_steps = -1}).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ariadne::sim
