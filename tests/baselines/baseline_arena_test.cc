// The memory contract of graph_planner.h for the classical baselines: each
// says how large an arena it needs, plans in a caller's arena exactly as in
// its own, and turns down an arena that is too small.
#include <gtest/gtest.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ariadne/baselines/nbvp_planner.h"
#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/baselines/tare_local_planner.h"
#include "ariadne/baselines/tare_planner.h"
#include "ariadne/baselines/utility_planner.h"
#include "ariadne/observation_config.h"
#include "ariadne/sim/map_generator.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

const ObservationConfig kObservation{};

// One baseline: its arena size for the default observation's graphs, a fresh
// planner and its Init() on an arena (empty: its own).
struct Baseline {
  std::string name;
  size_t arena_bytes;
  std::function<std::unique_ptr<GraphPlanner>()> make;
  std::function<Status(GraphPlanner&, std::span<std::byte>)> init;
};

std::vector<Baseline> Baselines() {
  const int n = kObservation.max_nodes;
  const int k = kObservation.k;
  return {
      {"nearest", baselines::NearestFrontierPlanner::RequiredArenaBytes(n, k),
       [] { return std::make_unique<baselines::NearestFrontierPlanner>(); },
       [=](GraphPlanner& p, std::span<std::byte> arena) {
         return static_cast<baselines::NearestFrontierPlanner&>(p).Init(n, k, arena);
       }},
      {"utility10", baselines::UtilityPlanner::RequiredArenaBytes(n, k),
       [] { return std::make_unique<baselines::UtilityPlanner>(10.0, "utility10"); },
       [=](GraphPlanner& p, std::span<std::byte> arena) {
         return static_cast<baselines::UtilityPlanner&>(p).Init(n, k, arena);
       }},
      {"nbvp", baselines::NbvpPlanner::RequiredArenaBytes(n),
       [] { return std::make_unique<baselines::NbvpPlanner>(); },
       [=](GraphPlanner& p, std::span<std::byte> arena) {
         return static_cast<baselines::NbvpPlanner&>(p).Init(n, /*seed=*/3, {}, arena);
       }},
      {"tare_local", baselines::TareLocalPlanner::RequiredArenaBytes(n, k),
       [] { return std::make_unique<baselines::TareLocalPlanner>(); },
       [=](GraphPlanner& p, std::span<std::byte> arena) {
         return static_cast<baselines::TareLocalPlanner&>(p).Init(n, k, /*seed=*/3, {}, arena);
       }},
      {"tare", baselines::TarePlanner::RequiredArenaBytes(n, k),
       [] { return std::make_unique<baselines::TarePlanner>(); },
       [=](GraphPlanner& p, std::span<std::byte> arena) {
         return static_cast<baselines::TarePlanner&>(p).Init(n, k, /*seed=*/3, {}, arena);
       }},
  };
}

TEST(BaselineArenaTest, InvalidSizesNeedNoArena) {
  EXPECT_EQ(baselines::NearestFrontierPlanner::RequiredArenaBytes(0, 8), 0u);
  EXPECT_EQ(baselines::UtilityPlanner::RequiredArenaBytes(10, 0), 0u);
  EXPECT_EQ(baselines::NbvpPlanner::RequiredArenaBytes(-1), 0u);
  EXPECT_EQ(
      baselines::NbvpPlanner::RequiredArenaBytes(10, baselines::NbvpConfig{.max_iterations = 0}),
      0u);
  EXPECT_EQ(baselines::TareLocalPlanner::RequiredArenaBytes(
                10, 8, baselines::TareLocalConfig{.iterations = 0}),
            0u);
}

TEST(BaselineArenaTest, ACallersArenaPlansAsTheirOwn) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kMedium, .seed = 4});
  for (const Baseline& b : Baselines()) {
    SCOPED_TRACE(b.name);
    ASSERT_GT(b.arena_bytes, 0u);
    const auto own = b.make();
    ASSERT_TRUE(b.init(*own, {}).ok());
    // One byte off any alignment: the planner aligns its parts itself.
    std::vector<std::byte> block(b.arena_bytes + 1);
    const std::span<std::byte> arena(block.data() + 1, b.arena_bytes);
    const auto in_arena = b.make();
    const Status s = b.init(*in_arena, arena);
    ASSERT_TRUE(s.ok()) << s.message();
    const testing::EpisodeRecord a = testing::RunCheckedEpisode(truth, *own);
    const testing::EpisodeRecord c = testing::RunCheckedEpisode(truth, *in_arena);
    EXPECT_TRUE(c.done);
    EXPECT_GT(c.steps, 5);
    EXPECT_EQ(a.nodes, c.nodes);
  }
}

TEST(BaselineArenaTest, AnArenaTooSmallIsTurnedDown) {
  for (const Baseline& b : Baselines()) {
    SCOPED_TRACE(b.name);
    std::vector<std::byte> block(b.arena_bytes - 1);
    const auto planner = b.make();
    const Status s = b.init(*planner, block);
    EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded);
    EXPECT_NE(std::string(s.message()).find("RequiredArenaBytes"), std::string::npos)
        << s.message();
    // Still unusable, and it says so.
    int next = -1;
    ObservationBuilder obs;
    ASSERT_TRUE(obs.Init(kObservation).ok());
    EXPECT_EQ(planner->Plan(GridView{}, obs, &next).code(), StatusCode::kFailedPrecondition);
  }
}

}  // namespace
}  // namespace ariadne
