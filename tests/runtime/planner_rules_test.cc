// The Planner's rules (planner.h, planning/guarded_graph_planner.h) over a
// classical GraphPlanner: the same done reports, the fallback when the
// planner has no move, the oscillation guard, the plan's target and
// max_nodes, each shown to matter by a planner that breaks it. On the
// 64 x 16 corridor setting of planner_test_support.h.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/cell_values.h"
#include "ariadne/planner.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

using testing::Belief;

constexpr Point kStart{32, 8};

// A planner for tests: returns the node `choose` picks, or fails with
// `failure` when it is not ok; records the belief it was handed.
class ScriptedPlanner final : public GraphPlanner {
 public:
  const char* name() const override { return "scripted"; }
  void Reset() override { ++resets; }
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override {
    seen_cells = belief.cells;
    if (!failure.ok()) return failure;
    *next_node = choose(observation);
    return Status::Ok();
  }

  int (*choose)(const ObservationBuilder&) = [](const ObservationBuilder& obs) {
    return obs.neighbors(obs.current_node()).back();
  };
  Status failure = Status::Ok();
  const uint8_t* seen_cells = nullptr;
  int resets = 0;
};

Status InitOver(Planner& planner, GraphPlanner& graph_planner, PlannerConfig config = {}) {
  return planner.Init(graph_planner, testing::CorridorConfig(), config);
}

TEST(PlannerRulesTest, AClassicalPlannersMoveIsThePlanWithItsTargetAndAction) {
  const Belief corridor = testing::Corridor();
  const ObservationConfig setting = testing::CorridorConfig();
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(setting.max_nodes, setting.k).ok());
  Planner planner;
  ASSERT_TRUE(InitOver(planner, nearest).ok());
  EXPECT_STREQ(planner.planner_name(), "nearest");
  ASSERT_TRUE(planner.Reset(corridor.view(), kStart).ok());

  // The nearest-frontier planner of its own on the Planner's observation.
  baselines::NearestFrontierPlanner alone;
  ASSERT_TRUE(alone.Init(setting.max_nodes, setting.k).ok());
  int expected = -1;
  ASSERT_TRUE(alone.Plan(corridor.view(), planner.observation(), &expected).ok());
  ASSERT_NE(expected, 0) << "the test needs a move to a node other than the first";

  PlanResult plan;
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_EQ(plan.node, expected);
  EXPECT_EQ(plan.target, planner.observation().node_coords()[expected]);
  const auto list = planner.observation().neighbors(planner.observation().current_node());
  ASSERT_GE(plan.action, 0);
  EXPECT_EQ(list[plan.action], expected);
  EXPECT_TRUE(plan.log_probs.empty()) << "a classical planner has no distribution";
  EXPECT_FALSE(plan.fallback);
  EXPECT_EQ(plan.exploration, ExplorationState::kExploring);
}

TEST(PlannerRulesTest, DoneReportsComeFromTheRulesWhateverThePlanner) {
  ScriptedPlanner scripted;
  Planner planner;
  ASSERT_TRUE(InitOver(planner, scripted).ok());
  const Belief known(64, 16, kCellFree);
  ASSERT_TRUE(planner.Reset(known.view(), kStart).ok());
  PlanResult plan;
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_EQ(plan.exploration, ExplorationState::kDoneNoFrontiers);
  EXPECT_EQ(plan.node, -1);

  // Without the deployment rules the planner moves on a map with nothing left.
  Planner unguarded;
  ASSERT_TRUE(InitOver(unguarded, scripted, {.deployment_guards = false}).ok());
  ASSERT_TRUE(unguarded.Reset(known.view(), kStart).ok());
  ASSERT_TRUE(unguarded.Plan(&plan).ok());
  EXPECT_EQ(plan.exploration, ExplorationState::kExploring);
  EXPECT_GE(plan.node, 0);
}

TEST(PlannerRulesTest, APlannerWithNoMoveFallsBackToTheNearestFrontiersStep) {
  const Belief corridor = testing::Corridor();
  ScriptedPlanner scripted;
  scripted.failure = Status(StatusCode::kFailedPrecondition, "nothing found");
  Planner planner;
  ASSERT_TRUE(InitOver(planner, scripted).ok());
  ASSERT_TRUE(planner.Reset(corridor.view(), kStart).ok());
  PlanResult plan;
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_TRUE(plan.fallback);

  const ObservationConfig setting = testing::CorridorConfig();
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(setting.max_nodes, setting.k).ok());
  int expected = -1;
  ASSERT_TRUE(nearest.Plan(corridor.view(), planner.observation(), &expected).ok());
  EXPECT_EQ(plan.node, expected);
  EXPECT_EQ(plan.target, planner.observation().node_coords()[expected]);

  // Without the rules the planner's failure is the answer.
  Planner unguarded;
  ASSERT_TRUE(InitOver(unguarded, scripted, {.deployment_guards = false}).ok());
  ASSERT_TRUE(unguarded.Reset(corridor.view(), kStart).ok());
  const Status s = unguarded.Plan(&plan);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "nothing found");
  EXPECT_EQ(plan.exploration, ExplorationState::kStuck);

  // Another error is never hidden by the fallback.
  scripted.failure = Status(StatusCode::kInvalidArgument, "broken");
  const Status broken = planner.Plan(&plan);
  EXPECT_EQ(broken.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(plan.node, -1);
  EXPECT_EQ(plan.exploration, ExplorationState::kStuck);
}

// A planner that goes back to the node it came from: A-B-A-B with nothing new.
TEST(PlannerRulesTest, TheOscillationGuardStopsAClassicalPlannersPingPong) {
  const Belief corridor = testing::Corridor();
  ScriptedPlanner scripted;
  static int previous = -1;
  scripted.choose = [](const ObservationBuilder& obs) {
    const auto list = obs.neighbors(obs.current_node());
    for (const int node : list) {
      if (node == previous) return node;
    }
    return list[1];
  };
  for (const bool guard : {true, false}) {
    SCOPED_TRACE(guard ? "guarded" : "unguarded");
    previous = -1;
    Planner planner;
    ASSERT_TRUE(InitOver(planner, scripted, {.oscillation_guard = guard}).ok());
    ASSERT_TRUE(planner.Reset(corridor.view(), kStart).ok());
    int fallbacks = 0;
    for (int step = 0; step < 6; ++step) {
      PlanResult plan;
      ASSERT_TRUE(planner.Plan(&plan).ok());
      ASSERT_EQ(plan.exploration, ExplorationState::kExploring);
      fallbacks += plan.fallback;
      previous = planner.observation().current_node();
      // The map does not change: each return is a cycle with no new information.
      ASSERT_TRUE(planner.Update(corridor.view(), plan.target, Window::Empty()).ok());
    }
    if (guard) {
      EXPECT_GT(fallbacks, 0) << "the guard never overrode the ping-pong";
    } else {
      EXPECT_EQ(fallbacks, 0);
    }
  }
}

TEST(PlannerRulesTest, ThePlannerReadsTheBeliefOfTheLastUpdateAndResetsWithThePlanner) {
  const Belief corridor = testing::Corridor();
  const Belief copy = testing::Corridor();
  ScriptedPlanner scripted;
  Planner planner;
  ASSERT_TRUE(InitOver(planner, scripted).ok());
  ASSERT_TRUE(planner.Reset(corridor.view(), kStart).ok());
  EXPECT_EQ(scripted.resets, 1);
  PlanResult plan;
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_EQ(scripted.seen_cells, corridor.cells.data());
  ASSERT_TRUE(planner.Update(copy.view(), plan.target, Window::Empty()).ok());
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_EQ(scripted.seen_cells, copy.cells.data());
}

TEST(PlannerRulesTest, MaxNodesIsHonouredOverAClassicalPlanner) {
  ScriptedPlanner scripted;
  const ObservationConfig setting = testing::CorridorConfig();
  EXPECT_LT(Planner::RequiredArenaBytes(setting, {.max_nodes = 12}),
            Planner::RequiredArenaBytes(setting, {}));
  Planner small;
  ASSERT_TRUE(InitOver(small, scripted, {.max_nodes = 12}).ok());
  EXPECT_EQ(small.observation().config().max_nodes, 12);
  // The corridor's 14 lattice points and the start do not fit in 12.
  const Status s = small.Reset(testing::Corridor().view(), kStart);
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded) << s.message();
  PlanResult plan;
  EXPECT_EQ(small.Plan(&plan).code(), StatusCode::kCapacityExceeded);
  EXPECT_EQ(plan.exploration, ExplorationState::kStuck);

  // A caller's arena below the size is refused, one of the size is enough.
  const size_t need = Planner::RequiredArenaBytes(setting, {});
  std::vector<std::byte> arena(need);
  Planner short_of_memory;
  EXPECT_EQ(short_of_memory.Init(scripted, setting, {}, {arena.data(), need - 1}).code(),
            StatusCode::kCapacityExceeded);
  Planner in_arena;
  ASSERT_TRUE(in_arena.Init(scripted, setting, {}, arena).ok());
  EXPECT_LE(in_arena.arena_used_bytes(), need);
  ASSERT_TRUE(in_arena.Reset(testing::Corridor().view(), kStart).ok());
  ASSERT_TRUE(in_arena.Plan(&plan).ok());
}

}  // namespace
}  // namespace ariadne
