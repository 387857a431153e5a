// The robustness suite: generated maps of every level, each
// explored by every planner of ariadne-eval (the learned one on the shipped
// model). No run may fail or crash; every move must be a straight line
// through known free space (and free in the ground truth); every episode
// ends (done, the 128-step limit, or nothing left to explore); and no robot
// alternates between two nodes for 6 moves or more.
//
// ARIADNE_ROBUSTNESS_MAPS sets the number of maps (default 12; ctest's
// robustness_full, label slow, runs 1,000); ARIADNE_ROBUSTNESS_REPORT names a
// file for the summary table (docs/robustness.md).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/line_of_sight.h"
#include "ariadne/model.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"
#include "model_io/model_writer.h"
#include "tools/common/episode_options.h"

namespace ariadne {
namespace {

// Map seeds from here up: no evaluation (1000-1099) or training (10^9 up) uses them.
constexpr uint64_t kFirstSeed = 2'000'000;

int MapCount() {
  const char* env = std::getenv("ARIADNE_ROBUSTNESS_MAPS");
  const int n = env != nullptr ? std::atoi(env) : 12;
  return n > 0 ? n : 12;
}

struct Tally {
  int episodes = 0;
  int failed = 0;          // A run that returned an error, or an episode that failed.
  int unknown_moves = 0;   // A move whose line crosses an unknown or occupied cell of the belief.
  int collisions = 0;      // A move whose line crosses an occupied cell of the ground truth.
  int done = 0;
  int step_limit = 0;      // Ended at 128 steps without the done rule.
  int nothing_left = 0;    // The planner found nothing to explore before done.
  int stuck_loops = 0;     // Episodes with 6 or more alternating moves in a row.
  double length = 0.0;
};

class MoveChecker : public sim::EpisodeObserver {
 public:
  explicit MoveChecker(Tally* tally) : tally_(tally) {}

  bool OnDecision(const sim::Episode& episode, const sim::Decision& d) override {
    if (d.target < 0) return true;
    const Point from = episode.robot();
    const Point to = episode.observation().node_coords()[d.target];
    const sim::GroundTruth& truth = episode.truth();
    const GridView truth_view{truth.cells.data(), truth.width, truth.height, truth.width};
    if (!LineOfSightClear(episode.belief(), from, to)) ++tally_->unknown_moves;
    if (!LineOfSightClear(truth_view, from, to)) ++tally_->collisions;
    return true;
  }

  bool OnStep(const sim::Episode& episode, const sim::Decision&, const sim::StepResult&) override {
    nodes_.push_back(episode.observation().current_node());
    const size_t n = nodes_.size();
    alternating_ = n >= 3 && nodes_[n - 1] == nodes_[n - 3] ? alternating_ + 1 : 0;
    if (alternating_ >= 6) stuck_ = true;
    return true;
  }

  bool stuck() const { return stuck_; }

 private:
  Tally* tally_;
  std::vector<int> nodes_;
  int alternating_ = 0;
  bool stuck_ = false;
};

TEST(RobustnessTest, EveryPlannerOnGeneratedMapsOfEveryLevel) {
  std::vector<uint8_t> bytes;
  Model model;
  std::string error;
  ASSERT_TRUE(model_io::LoadModelFile(tools::ShippedModelPath(), &bytes, &model, &error)) << error;
  const std::vector<std::string> names = baselines::AllPlannerNames();
  std::vector<Tally> tallies(names.size());
  const sim::MapLevel levels[] = {sim::MapLevel::kEasy, sim::MapLevel::kMedium,
                                  sim::MapLevel::kComplex};
  const int maps = MapCount();
  for (int m = 0; m < maps; ++m) {
    const sim::GroundTruth truth =
        sim::GenerateDungeonMap({.level = levels[m % 3], .seed = kFirstSeed + uint64_t(m)});
    for (size_t p = 0; p < names.size(); ++p) {
      // As in ariadne-eval: the model's observation for the model, the test setting for the rest.
      sim::EpisodeConfig config;
      ASSERT_TRUE(
          tools::EpisodeConfigFor(truth, names[p] == "ariadne" ? &model : nullptr, &config, &error))
          << error;
      auto planner = baselines::MakePlanner(names[p], &model, config.observation.max_nodes,
                                            config.observation.k, uint64_t(m) + 1, &error);
      ASSERT_NE(planner, nullptr) << error;
      Tally& tally = tallies[p];
      sim::Episode episode;
      ASSERT_TRUE(episode.Reset(truth, config).ok()) << truth.name;
      MoveChecker checker(&tally);
      sim::RunReport report;
      const Status s = sim::RunEpisode(episode, *planner, {}, &checker, &report);
      ++tally.episodes;
      if (!s.ok() || episode.failed()) {
        ++tally.failed;
        ADD_FAILURE() << names[p] << " on " << truth.name << ": " << s.message();
      }
      if (episode.done()) {
        ++tally.done;
      } else if (report.stop == sim::RunStop::kNoTarget) {
        ++tally.nothing_left;
      } else if (episode.steps() >= config.max_steps) {
        ++tally.step_limit;
      }
      if (checker.stuck()) ++tally.stuck_loops;
      tally.length += episode.travel_distance();
    }
  }

  std::string table =
      "| planner | episodes | failed | collisions | moves through unknown | done | "
      "128-step limit | nothing left | stuck loops | mean length |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t p = 0; p < names.size(); ++p) {
    const Tally& t = tallies[p];
    char row[256];
    std::snprintf(row, sizeof row, "| %s | %d | %d | %d | %d | %d | %d | %d | %d | %.1f |\n",
                  names[p].c_str(), t.episodes, t.failed, t.collisions, t.unknown_moves, t.done,
                  t.step_limit, t.nothing_left, t.stuck_loops, t.length / t.episodes);
    table += row;
    EXPECT_EQ(t.failed, 0) << names[p];
    EXPECT_EQ(t.collisions, 0) << names[p];
    EXPECT_EQ(t.unknown_moves, 0) << names[p];
    EXPECT_EQ(t.stuck_loops, 0) << names[p];
    EXPECT_EQ(t.done + t.step_limit + t.nothing_left, t.episodes) << names[p];
  }
  std::printf("%d maps (seeds %llu to %llu, levels easy, medium, complex in turn)\n%s", maps,
              (unsigned long long)kFirstSeed, (unsigned long long)(kFirstSeed + maps - 1),
              table.c_str());
  if (const char* report = std::getenv("ARIADNE_ROBUSTNESS_REPORT")) {
    std::ofstream(report) << table;
  }
}

}  // namespace
}  // namespace ariadne
