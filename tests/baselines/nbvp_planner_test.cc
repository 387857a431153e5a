#include "ariadne/baselines/nbvp_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "ariadne/line_of_sight.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"

namespace ariadne {
namespace {

// A 160 x 32 strip: a wall at x < 8, known free for x in [8, 100), unknown
// beyond, so that every frontier lies to the right of the robot at (30, 16).
struct Strip {
  std::vector<uint8_t> cells = std::vector<uint8_t>(160 * 32, kCellUnknown);
  Strip() {
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 100; ++x) cells[y * 160 + x] = x < 8 ? kCellOccupied : kCellFree;
    }
  }
  GridView view() const { return {cells.data(), 160, 32, 160}; }
};

ObservationConfig StripConfig() {
  ObservationConfig c;
  c.map_width = 160;
  c.map_height = 32;
  c.lattice_cols = 9;  // x = 0, 20, ..., 159
  c.lattice_rows = 3;  // y = 0, 16, 31
  c.k = 6;
  c.max_nodes = 28;
  c.utility_range = 30;
  c.utility_update_range = 30;
  return c;
}

baselines::NbvpConfig StripPlannerConfig() {
  baselines::NbvpConfig c;
  c.max_edge_length = 10;
  c.gain_range = 30;
  return c;
}

TEST(NbvpPlannerTest, HeadsTowardsTheFrontiers) {
  const Strip strip;
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(StripConfig()).ok());
  ASSERT_TRUE(obs.Reset(strip.view(), {30, 16}).ok());
  ASSERT_FALSE(obs.frontiers().empty());
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    baselines::NbvpPlanner planner;
    ASSERT_TRUE(planner.Init(28, seed, StripPlannerConfig()).ok());
    int next = -1;
    ASSERT_TRUE(planner.Plan(strip.view(), obs, &next).ok()) << seed;
    EXPECT_GT(planner.best_gain(), 0.0);
    EXPECT_GT(planner.tree_size(), 1);
    EXPECT_LE(planner.tree_size(), StripPlannerConfig().iterations + 1);
    EXPECT_GT(planner.lookahead().x, 30) << seed;
    EXPECT_GT(obs.node_coords()[next].x, 30) << seed;
    EXPECT_NE(next, obs.current_node());
  }
}

TEST(NbvpPlannerTest, ReportsItsNameAndMoveRule) {
  baselines::NbvpPlanner planner;
  EXPECT_STREQ(planner.name(), "nbvp");
  EXPECT_FALSE(planner.MovesAlongGraph());
}

struct EpisodeRecord {
  std::vector<int> targets;
  bool done = false;
  int steps = 0;
  bool all_visible = true;      // Every target another node in clear sight of the robot.
  int longest_alternation = 0;  // Most consecutive moves back to the node of two moves before.
};

// Fills an EpisodeRecord from every decision and move of a run.
class NbvpChecks : public sim::EpisodeObserver {
 public:
  NbvpChecks(const baselines::NbvpPlanner& planner, EpisodeRecord* record, int start_node)
      : planner_(planner), record_(record), nodes_{start_node} {}

  bool OnDecision(const sim::Episode& episode, const sim::Decision& d) override {
    EXPECT_LE(planner_.tree_size(), planner_.config().max_iterations + 1);
    const ObservationBuilder& obs = episode.observation();
    if (d.target == d.from ||
        !LineOfSightClear(episode.belief(), episode.robot(), obs.node_coords()[d.target])) {
      record_->all_visible = false;
    }
    record_->targets.push_back(d.target);
    return true;
  }
  bool OnStep(const sim::Episode&, const sim::Decision& d, const sim::StepResult&) override {
    nodes_.push_back(d.target);
    const size_t n = nodes_.size();
    alternating_ = n >= 3 && nodes_[n - 1] == nodes_[n - 3] ? alternating_ + 1 : 0;
    record_->longest_alternation = std::max(record_->longest_alternation, alternating_);
    return true;
  }

 private:
  const baselines::NbvpPlanner& planner_;
  EpisodeRecord* record_;
  std::vector<int> nodes_;
  int alternating_ = 0;
};

// One episode in the test setting (at most `max_steps` decisions), moving
// along clear lines as the simulator allows NBVP to.
EpisodeRecord RunEpisode(baselines::NbvpPlanner& planner, const sim::GroundTruth& truth,
                         int max_steps) {
  sim::Episode episode;
  sim::EpisodeConfig config;
  config.max_steps = max_steps;
  EpisodeRecord record;
  EXPECT_TRUE(episode.Reset(truth, config).ok());
  NbvpChecks checks(planner, &record, episode.observation().current_node());
  const Status s = sim::RunEpisode(episode, planner, {}, &checks);
  EXPECT_TRUE(s.ok()) << s.message();
  record.done = episode.done();
  record.steps = episode.steps();
  return record;
}

TEST(NbvpPlannerTest, ExploresGeneratedMapsAlongClearLines) {
  baselines::NbvpPlanner planner;
  ASSERT_TRUE(planner.Init(901, 5).ok());
  for (const sim::MapLevel level :
       {sim::MapLevel::kEasy, sim::MapLevel::kMedium, sim::MapLevel::kComplex}) {
    for (const uint64_t seed : {1, 2, 3}) {
      const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = level, .seed = seed});
      const EpisodeRecord r = RunEpisode(planner, truth, 128);
      EXPECT_TRUE(r.all_visible) << truth.name;
      EXPECT_TRUE(r.done) << truth.name << ": stopped after " << r.steps << " steps";
      EXPECT_LT(r.longest_alternation, 6) << truth.name << ": dithers between two nodes";
    }
  }
}

TEST(NbvpPlannerTest, SameSeedSameDecisions) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 2});
  baselines::NbvpPlanner a, b, c;
  ASSERT_TRUE(a.Init(901, 7).ok());
  ASSERT_TRUE(b.Init(901, 7).ok());
  ASSERT_TRUE(c.Init(901, 8).ok());
  const std::vector<int> first = RunEpisode(a, truth, 40).targets;
  ASSERT_GT(first.size(), 5u);
  EXPECT_EQ(RunEpisode(b, truth, 40).targets, first);
  EXPECT_EQ(RunEpisode(a, truth, 40).targets, first) << "Reset() restarts the sequence";
  EXPECT_NE(RunEpisode(c, truth, 40).targets, first) << "another seed, other trees";
}

TEST(NbvpPlannerTest, RejectsBadInput) {
  const Strip strip;
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(StripConfig()).ok());
  ASSERT_TRUE(obs.Reset(strip.view(), {30, 16}).ok());
  int next = -1;

  baselines::NbvpPlanner planner;
  EXPECT_EQ(planner.Plan(strip.view(), obs, &next).code(), StatusCode::kFailedPrecondition);
  baselines::NbvpConfig bad = StripPlannerConfig();
  bad.iterations = 0;
  EXPECT_EQ(planner.Init(28, 1, bad).code(), StatusCode::kInvalidArgument);
  bad = StripPlannerConfig();
  bad.max_iterations = bad.iterations - 1;
  EXPECT_EQ(planner.Init(28, 1, bad).code(), StatusCode::kInvalidArgument);
  bad = StripPlannerConfig();
  bad.lambda = -1.0;
  EXPECT_EQ(planner.Init(28, 1, bad).code(), StatusCode::kInvalidArgument);
  bad = StripPlannerConfig();
  bad.max_attempts = bad.max_iterations - 1;
  EXPECT_EQ(planner.Init(28, 1, bad).code(), StatusCode::kInvalidArgument);
  bad = StripPlannerConfig();
  bad.max_edge_length = 0;
  EXPECT_EQ(planner.Init(28, 1, bad).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(planner.Init(0, 1, StripPlannerConfig()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(planner.Plan(strip.view(), obs, &next).code(), StatusCode::kFailedPrecondition);

  ASSERT_TRUE(planner.Init(28, 1, StripPlannerConfig()).ok());
  EXPECT_EQ(planner.Plan(strip.view(), obs, nullptr).code(), StatusCode::kInvalidArgument);
  const GridView narrow = {strip.cells.data(), 159, 32, 160};
  EXPECT_EQ(planner.Plan(narrow, obs, &next).code(), StatusCode::kInvalidArgument);
  const GridView no_cells = {nullptr, 160, 32, 160};
  EXPECT_EQ(planner.Plan(no_cells, obs, &next).code(), StatusCode::kInvalidArgument);

  baselines::NbvpPlanner small;
  ASSERT_TRUE(small.Init(obs.node_count() - 1, 1, StripPlannerConfig()).ok());
  EXPECT_EQ(small.Plan(strip.view(), obs, &next).code(), StatusCode::kCapacityExceeded);

  // A fully known map has no frontier: nothing to explore.
  std::vector<uint8_t> known(160 * 32, kCellFree);
  ObservationBuilder done;
  ASSERT_TRUE(done.Init(StripConfig()).ok());
  ASSERT_TRUE(done.Reset({known.data(), 160, 32, 160}, {30, 16}).ok());
  const Status s = planner.Plan({known.data(), 160, 32, 160}, done, &next);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "no vertex of the tree sees a frontier");
  // Without gain the tree grew past N_max, towards N_TOL.
  EXPECT_GT(planner.tree_size(), planner.config().iterations + 1);
  EXPECT_LE(planner.tree_size(), planner.config().max_iterations + 1);
}

}  // namespace
}  // namespace ariadne
