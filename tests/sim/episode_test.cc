#include "ariadne/sim/episode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"
#include "tests/runtime/observation_test_support.h"

namespace ariadne::sim {
namespace {

// One free room [100, 540) x [100, 380) in a 640 x 480 map; start (300, 240).
GroundTruth Room() {
  GroundTruth t;
  t.width = 640;
  t.height = 480;
  t.cells.assign(640 * 480, kCellOccupied);
  for (int y = 100; y < 380; ++y) {
    for (int x = 100; x < 540; ++x) t.cells[y * 640 + x] = kCellFree;
  }
  t.free_cells = 440 * 280;
  t.start = {300, 240};
  t.name = "room";
  return t;
}

// The last neighbour of the robot's node: the farthest it can reach.
int FarthestNeighbor(const Episode& e) {
  const auto list = e.observation().neighbors(e.observation().current_node());
  return list.back();
}

TEST(EpisodeTest, StepMovesSensesAndRewards) {
  const GroundTruth truth = Room();
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  EXPECT_EQ(episode.robot(), truth.start);
  EXPECT_GT(episode.known_free_cells(), 0);
  const int frontiers_before = int(episode.observation().frontiers().size());
  ASSERT_GT(frontiers_before, 0);

  const int target = FarthestNeighbor(episode);
  const Point to = episode.observation().node_coords()[target];
  StepResult r;
  ASSERT_TRUE(episode.Step(target, &r).ok());
  const double distance = std::hypot(to.x - 300.0, to.y - 240.0);
  EXPECT_DOUBLE_EQ(r.distance, distance);
  EXPECT_DOUBLE_EQ(episode.travel_distance(), distance);
  EXPECT_EQ(episode.robot(), to);
  EXPECT_EQ(episode.steps(), 1);
  EXPECT_EQ(r.frontiers_removed, episode.observation().frontiers_removed());
  const double expected = -distance / 64 + r.frontiers_removed / 50.0 + (r.done ? 20.0 : 0.0);
  EXPECT_DOUBLE_EQ(r.reward, expected);
  EXPECT_EQ(episode.trajectory().size(), 2u);
}

TEST(EpisodeTest, RejectsMovesThatAreNotAlongAnEdge) {
  const GroundTruth truth = Room();
  Episode episode;
  StepResult r;
  EXPECT_EQ(episode.Step(1, &r).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
  const ObservationBuilder& obs = episode.observation();
  EXPECT_EQ(episode.Step(obs.current_node(), &r).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(episode.Step(obs.node_count(), &r).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(episode.Step(-1, &r).code(), StatusCode::kOutOfRange);
  // The farthest known node is not among the k nearest.
  int far = 0;
  for (int i = 0; i < obs.node_count(); ++i) {
    if (SquaredDistance(obs.node_coords()[i], truth.start) >
        SquaredDistance(obs.node_coords()[far], truth.start)) {
      far = i;
    }
  }
  const Status s = episode.Step(far, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "target is not a neighbour of the robot's node");
  EXPECT_EQ(episode.steps(), 0);
  // Replaying a foreign trace may take a clear straight line instead.
  ASSERT_TRUE(episode.Step(far, &r, MoveRule::kAlongClearLine).ok());
  EXPECT_TRUE(r.off_graph);
}

TEST(EpisodeTest, StopsAtTheStepLimit) {
  const GroundTruth truth = Room();
  EpisodeConfig config;
  config.max_steps = 3;
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  StepResult r;
  for (int i = 0; i < 3; ++i) {
    ASSERT_FALSE(episode.finished());
    ASSERT_TRUE(episode.Step(FarthestNeighbor(episode), &r).ok());
  }
  EXPECT_TRUE(episode.finished());
  EXPECT_TRUE(r.truncated || r.done);
  EXPECT_EQ(episode.Step(FarthestNeighbor(episode), &r).code(), StatusCode::kFailedPrecondition);
}

TEST(EpisodeTest, TestingDoneRuleEndsBeforeTheTrainingRule) {
  // (In Room() nearest-frontier sweeps the whole room: with the published
  // utility rule, nodes over 160 cells from the robot keep stale utilities.)
  const GroundTruth truth = GenerateDungeonMap({.level = MapLevel::kMedium, .seed = 3});
  auto run = [&](DoneRule rule) {
    EpisodeConfig config;
    config.done_rule = rule;
    Episode episode;
    EXPECT_TRUE(episode.Reset(truth, config).ok());
    baselines::NearestFrontierPlanner planner;
    EXPECT_TRUE(planner.Init(config.observation.max_nodes, config.observation.k).ok());
    EXPECT_TRUE(RunEpisode(episode, planner).ok());
    return std::pair(episode.steps(), episode.done());
  };
  const auto [test_steps, test_done] = run(DoneRule::kTesting);
  const auto [train_steps, train_done] = run(DoneRule::kTraining);
  EXPECT_TRUE(test_done);
  EXPECT_LE(test_steps, train_steps);
}

TEST(EpisodeTest, SameActionsSameEpisode) {
  const GroundTruth truth = GenerateDungeonMap({.level = MapLevel::kMedium, .seed = 5});
  std::vector<double> rewards[2];
  for (auto& rewards_of_run : rewards) {
    Episode episode;
    ASSERT_TRUE(episode.Reset(truth, EpisodeConfig{}).ok());
    StepResult r;
    while (!episode.finished()) {
      ASSERT_TRUE(episode.Step(FarthestNeighbor(episode), &r).ok());
      rewards_of_run.push_back(r.reward);
    }
  }
  EXPECT_EQ(rewards[0], rewards[1]);
}

TEST(EpisodeTest, AGraphOverCapacityEndsTheEpisodeWithAStatus) {
  const GroundTruth truth = Room();
  EpisodeConfig config;
  // Room for the first scan's nodes only.
  Episode probe;
  ASSERT_TRUE(probe.Reset(truth, config).ok());
  config.observation.max_nodes = probe.observation().node_count();
  Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  StepResult r;
  Status s = Status::Ok();
  while (s.ok() && !episode.finished()) s = episode.Step(FarthestNeighbor(episode), &r);
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded);
  EXPECT_TRUE(episode.failed());
  EXPECT_TRUE(episode.finished());
  EXPECT_EQ(episode.Step(1, &r).code(), StatusCode::kFailedPrecondition);
}

TEST(EpisodeTest, RejectsAMapOfTheWrongSizeAndABadStart) {
  GroundTruth truth = Room();
  EpisodeConfig config;
  config.observation.map_width = 320;
  Episode episode;
  EXPECT_EQ(episode.Reset(truth, config).code(), StatusCode::kInvalidArgument);
  truth.start = {10, 10};
  const Status s = episode.Reset(truth, EpisodeConfig{});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message(), "start position is not free in the ground truth");
  truth.start = {700, 10};
  EXPECT_EQ(episode.Reset(truth, EpisodeConfig{}).code(), StatusCode::kOutOfRange);
}

// A random neighbour of the robot's node (not itself), or -1 if it has none.
int RandomNeighbor(const Episode& e, std::mt19937_64& rng) {
  const auto list = e.observation().neighbors(e.observation().current_node());
  if (list.size() < 2) return -1;
  return list[std::uniform_int_distribution<size_t>(1, list.size() - 1)(rng)];
}

// Success when two episodes are in the same state, observation included.
::testing::AssertionResult SameEpisode(const Episode& a, const Episode& b) {
  if (const auto same = testing::SameObservation(a.observation(), b.observation()); !same) {
    return same;
  }
  const GridView ga = a.belief();
  const GridView gb = b.belief();
  if (&a.truth() != &b.truth()) return ::testing::AssertionFailure() << "ground truths differ";
  if (!std::equal(ga.cells, ga.cells + size_t(ga.width) * ga.height, gb.cells)) {
    return ::testing::AssertionFailure() << "beliefs differ";
  }
  if (a.robot() != b.robot() || a.trajectory() != b.trajectory()) {
    return ::testing::AssertionFailure() << "robots or trajectories differ";
  }
  if (a.steps() != b.steps() || a.travel_distance() != b.travel_distance() ||
      a.done() != b.done() || a.failed() != b.failed() || a.finished() != b.finished() ||
      a.known_free_cells() != b.known_free_cells() ||
      a.known_occupied_cells() != b.known_occupied_cells()) {
    return ::testing::AssertionFailure() << "counters or flags differ at step " << a.steps();
  }
  return ::testing::AssertionSuccess();
}

// The published window keeps the published setting; another size a spaced
// lattice and a step limit that grows with the free area.
TEST(EpisodeTest, AMapOfAnotherSizeGetsASpacedLatticeAndMoreSteps) {
  const GroundTruth published = GenerateDungeonMap({.level = MapLevel::kComplex, .seed = 3});
  EXPECT_EQ(StepLimitForMap(published), 128);
  EXPECT_EQ(EpisodeConfigForMap(published).observation, ObservationConfig{});
  const GroundTruth large = GenerateDungeonMap({1280, 960, MapLevel::kComplex, 3});
  const EpisodeConfig config = EpisodeConfigForMap(large);
  EXPECT_EQ(config.observation.lattice_spacing, kLargeMapLatticeSpacing);
  EXPECT_EQ(config.observation.map_width, 1280);
  EXPECT_EQ(config.observation.lattice_cols, 64);  // 0, 20, ..., 1260.
  EXPECT_EQ(config.observation.lattice_rows, 48);
  EXPECT_TRUE(config.observation.Validate().ok());
  EXPECT_EQ(config.max_steps, (large.free_cells + 499) / 500);
  EXPECT_GT(config.max_steps, 4 * 128);
  Episode episode;
  ASSERT_TRUE(episode.Reset(large, config).ok());
  EXPECT_GT(episode.observation().node_count(), 1);
}

TEST(EpisodeTest, ACloneStepsLikeTheOriginalAndIndependently) {
  const GroundTruth truth = GenerateDungeonMap({.level = MapLevel::kComplex, .seed = 7});
  EpisodeConfig other_config;
  other_config.observation.k = 10;
  for (const int clone_at : {0, 6, 25}) {
    for (const int target_kind : {0, 1, 2}) {  // Never Reset, Reset alike, Reset otherwise.
      SCOPED_TRACE(::testing::Message() << "clone at " << clone_at << ", target " << target_kind);
      std::mt19937_64 rng(1234 + clone_at);
      Episode original;
      ASSERT_TRUE(original.Reset(truth, EpisodeConfig{}).ok());
      std::vector<int> actions;
      StepResult r;
      while (original.steps() < clone_at && !original.finished()) {
        actions.push_back(RandomNeighbor(original, rng));
        ASSERT_TRUE(original.Step(actions.back(), &r).ok());
      }
      Episode clone;
      if (target_kind > 0) {
        ASSERT_TRUE(clone.Reset(truth, target_kind == 1 ? EpisodeConfig{} : other_config).ok());
      }
      ASSERT_TRUE(clone.CopyFrom(original).ok());
      EXPECT_TRUE(SameEpisode(clone, original));

      // A second clone runs to the end; the original stays as a replay of its actions.
      Episode scratch;
      ASSERT_TRUE(scratch.CopyFrom(original).ok());
      int scratch_steps = 0;
      for (int a = RandomNeighbor(scratch, rng); a >= 0 && !scratch.finished();
           a = RandomNeighbor(scratch, rng), ++scratch_steps) {
        ASSERT_TRUE(scratch.Step(a, &r).ok());
      }
      ASSERT_GT(scratch_steps, 10);
      Episode replay;
      ASSERT_TRUE(replay.Reset(truth, EpisodeConfig{}).ok());
      for (const int a : actions) ASSERT_TRUE(replay.Step(a, &r).ok());
      EXPECT_TRUE(SameEpisode(original, replay));

      // The original and the first clone with the same actions: the same
      // observations, rewards and flags at every step, to the end.
      int lockstep = 0;
      while (!original.finished()) {
        const int action = RandomNeighbor(original, rng);
        ASSERT_GE(action, 0);
        StepResult ro;
        StepResult rc;
        ASSERT_TRUE(original.Step(action, &ro).ok());
        ASSERT_TRUE(clone.Step(action, &rc).ok());
        ++lockstep;
        ASSERT_TRUE(SameEpisode(clone, original)) << "step " << original.steps();
        ASSERT_EQ(rc.reward, ro.reward) << "step " << original.steps();
        ASSERT_EQ(rc.distance, ro.distance);
        ASSERT_EQ(rc.done, ro.done);
        ASSERT_EQ(rc.truncated, ro.truncated);
        ASSERT_EQ(rc.frontiers_removed, ro.frontiers_removed);
      }
      EXPECT_GT(lockstep, 10);
      EXPECT_TRUE(clone.finished());
    }
  }
}

TEST(EpisodeTest, CopyNeedsAStartedSource) {
  Episode never_reset;
  Episode target;
  const Status s = target.CopyFrom(never_reset);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(target.started());
}

}  // namespace
}  // namespace ariadne::sim
