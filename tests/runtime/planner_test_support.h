// Shared by the graph planners' tests: small beliefs drawn from rectangles,
// and whole episodes on generated maps with the checks every graph planner
// must pass.
#ifndef ARIADNE_TESTS_RUNTIME_PLANNER_TEST_SUPPORT_H_
#define ARIADNE_TESTS_RUNTIME_PLANNER_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/geometry.h"
#include "ariadne/graph_planner.h"
#include "ariadne/grid_view.h"
#include "ariadne/line_of_sight.h"
#include "ariadne/observation_builder.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"
#include "tests/runtime/corridor_setting.h"

namespace ariadne::testing {

// A belief of width x height cells, all `fill` until rectangles are drawn.
struct Belief {
  int width;
  int height;
  std::vector<uint8_t> cells;

  Belief(int w, int h, uint8_t fill = kCellUnknown)
      : width(w), height(h), cells(size_t(w) * h, fill) {}
  // Sets the cells of `box` (corners inclusive) to `value`.
  Belief& Draw(Window box, uint8_t value) {
    for (int y = box.y0; y <= box.y1; ++y) {
      std::fill(cells.begin() + y * width + box.x0, cells.begin() + y * width + box.x1 + 1, value);
    }
    return *this;
  }
  GridView view() const { return {cells.data(), width, height, width}; }
};

// A horizontal corridor over the full height of a 64 x 16 map, known free for
// x in [8, 56) and unknown at both ends: frontiers at x = 8 and x = 52. On a
// 9 x 2 lattice (x = 0, 8, 16, 24, 32, 39, 47, 55, 63; y = 0, 15) with k = 4
// and a utility range of 12, the nodes at x = 8 and 16 see the left
// frontiers and those at x = 47 and 55 the right ones.
inline Belief Corridor() { return Belief(64, 16).Draw({8, 0, 55, 15}, kCellFree); }

// A 320 x 48 room, known free but for an unknown pocket in its top-left
// corner (x in [16, 32), y < 8), with the start far to the right at
// (300, 40). utility_range is 20, the update radius the published 160.
// reveal() is the same room fully known: stepping there from the start leaves
// the nodes around the pocket, over 160 pixels away, with the utility of
// frontiers that no longer exist (a quirk of the published update rule).
struct StalePocket {
  Belief pocket = Belief(320, 48, kCellFree).Draw({16, 0, 31, 7}, kCellUnknown);
  Belief revealed = Belief(320, 48, kCellFree);
  Point start = {300, 40};
  Window changed = {16, 0, 31, 7};

  static ObservationConfig Config() {
    ObservationConfig c;
    c.map_width = 320;
    c.map_height = 48;
    c.lattice_cols = 41;
    c.lattice_rows = 7;
    c.k = 8;
    c.max_nodes = 41 * 7 + 1;
    c.utility_range = 20;
    c.utility_update_range = 20;
    return c;
  }
};

// True when `next` is in `node`'s neighbour list (not `node` itself) and the
// straight line between them is clear on `belief`.
inline bool IsCollisionFreeEdge(const GridView& belief, const ObservationBuilder& obs, int node,
                                int next) {
  const auto list = obs.neighbors(node);
  if (next == node || std::find(list.begin(), list.end(), next) == list.end()) return false;
  return LineOfSightClear(belief, obs.node_coords()[node], obs.node_coords()[next]);
}

struct EpisodeRecord {
  std::vector<int> nodes;  // The robot's node after each move, the start first.
  int steps = 0;
  bool done = false;
  double length = 0.0;
};

// The checks of RunCheckedEpisode() on each decision, and the robot's nodes.
class CheckingObserver : public sim::EpisodeObserver {
 public:
  CheckingObserver(const sim::GroundTruth& truth, const GraphPlanner& planner,
                   std::vector<int>* nodes)
      : truth_(truth), planner_(planner), nodes_(nodes) {}

  bool OnDecision(const sim::Episode& episode, const sim::Decision& d) override {
    if (planner_.MovesAlongGraph()) {
      EXPECT_TRUE(IsCollisionFreeEdge(episode.belief(), episode.observation(), d.from, d.target))
          << truth_.name << " step " << episode.steps() << ": " << d.from << " -> " << d.target;
    }
    return true;
  }

  bool OnStep(const sim::Episode& episode, const sim::Decision&, const sim::StepResult&) override {
    std::vector<int>& nodes = *nodes_;
    nodes.push_back(episode.observation().current_node());
    const size_t n = nodes.size();
    alternating_ = n >= 3 && nodes[n - 1] == nodes[n - 3] ? alternating_ + 1 : 0;
    EXPECT_LT(alternating_, 6) << truth_.name << ": " << planner_.name()
                               << " alternates between nodes " << nodes[n - 1] << " and "
                               << nodes[n - 2] << " at step " << episode.steps();
    return true;
  }

 private:
  const sim::GroundTruth& truth_;
  const GraphPlanner& planner_;
  std::vector<int>* nodes_;
  int alternating_ = 0;  // Consecutive positions equal to the one two moves before.
};

// Runs one episode with `planner` (EpisodeConfig defaults: test-time done rule,
// 128 steps) and checks every decision: a planner that moves along the graph
// returns a collision-free edge of the robot's node, the planner only fails
// when no utility is left, and the robot never alternates between two nodes
// for 8 moves or more.
inline EpisodeRecord RunCheckedEpisode(const sim::GroundTruth& truth, GraphPlanner& planner) {
  EpisodeRecord record;
  sim::Episode episode;
  EXPECT_TRUE(episode.Reset(truth, sim::EpisodeConfig{}).ok());
  record.nodes.push_back(episode.observation().current_node());
  CheckingObserver checks(truth, planner, &record.nodes);
  sim::RunReport report;
  const Status run = sim::RunEpisode(episode, planner, {}, &checks, &report);
  EXPECT_TRUE(run.ok()) << truth.name << " step " << report.last.step << ": " << run.message();
  if (report.stop == sim::RunStop::kNoTarget) {
    EXPECT_EQ(episode.observation().total_utility(), 0)
        << truth.name << ": " << report.status.message();
  }
  EXPECT_LE(episode.steps(), 128);
  record.steps = episode.steps();
  record.done = episode.done();
  record.length = episode.travel_distance();
  return record;
}

// Generated maps of every level, a few seeds each.
inline std::vector<sim::GroundTruth> GeneratedMaps() {
  std::vector<sim::GroundTruth> maps;
  for (const sim::MapLevel level :
       {sim::MapLevel::kEasy, sim::MapLevel::kMedium, sim::MapLevel::kComplex}) {
    for (const uint64_t seed : {1, 2, 3}) {
      maps.push_back(sim::GenerateDungeonMap({.level = level, .seed = seed}));
    }
  }
  return maps;
}

// The checks of RunCheckedEpisode() on every generated map; each episode must
// end by the done rule within 128 steps, and a second run from the same seed
// must make the same moves.
inline void CheckOnGeneratedMaps(GraphPlanner& planner) {
  for (const sim::GroundTruth& truth : GeneratedMaps()) {
    const EpisodeRecord first = RunCheckedEpisode(truth, planner);
    EXPECT_TRUE(first.done) << truth.name << ": " << planner.name() << " stopped after "
                            << first.steps << " steps without finishing";
    const EpisodeRecord second = RunCheckedEpisode(truth, planner);
    EXPECT_EQ(first.nodes, second.nodes) << truth.name << ": " << planner.name();
  }
}

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_RUNTIME_PLANNER_TEST_SUPPORT_H_
