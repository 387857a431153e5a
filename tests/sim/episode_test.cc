#include "ariadne/sim/episode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ariadne/nearest_frontier_planner.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"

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
    NearestFrontierPlanner planner;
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

}  // namespace
}  // namespace ariadne::sim
