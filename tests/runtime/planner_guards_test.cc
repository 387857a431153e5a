// The deployment guards of the robot-facing Planner (planner.h): the done
// report, the defined "no target" result when no action is valid, the
// masked-action fallback, the graph capacity and the robot's position. Each
// case runs on a small hand-made 64 x 16 map (a 9 x 2 lattice: x = 0, 8, 16,
// 24, 32, 39, 47, 55, 63; y = 0, 15; k = 4) with a tiny untrained network,
// and most run once more with the guards off to show what they change.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/model.h"
#include "ariadne/planner.h"
#include "model_io/model_writer.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

using testing::Belief;

constexpr uint8_t kFree = kCellFree;
constexpr uint8_t kOccupied = kCellOccupied;
constexpr uint8_t kUnknown = kCellUnknown;

// The corridor setting of planner_test_support.h: 19 nodes hold the whole
// lattice and the start.
ObservationConfig GuardConfig() { return testing::CorridorConfig(); }

// Everything known and free: no frontier anywhere.
Belief KnownMap() { return Belief(64, 16, kFree); }

// The robot's room (x <= 20) and a room with a frontier (x in [40, 55], the
// unknown beyond it), with a wall between: the nodes at x = 47 and 55 see
// the frontier, and no line leads to them from the robot's room.
Belief WalledOffFrontier() {
  return Belief(64, 16, kOccupied)
      .Draw({0, 0, 20, 15}, kFree)
      .Draw({40, 0, 55, 15}, kFree)
      .Draw({56, 0, 63, 15}, kUnknown);
}

// The room with a frontier of WalledOffFrontier(), and a closed pocket round
// (4, 4) with no lattice point in it: a start there has no neighbour.
Belief ClosedPocket() {
  return Belief(64, 16, kOccupied)
      .Draw({2, 2, 6, 6}, kFree)
      .Draw({40, 0, 55, 15}, kFree)
      .Draw({56, 0, 63, 15}, kUnknown);
}

// The lower half free, with frontiers at its top right, and a dead end at
// its bottom left: a wall at x = 4, 5 below y = 13 hides the lattice node
// (0, 15), node 1, from every node but a start at (2, 8). Node 1's list is
// then {1, 0}, and the published policy masks both entries.
Belief DeadEnd() {
  return Belief(64, 16, kOccupied)
      .Draw({0, 8, 59, 15}, kFree)
      .Draw({4, 13, 5, 15}, kOccupied)
      .Draw({48, 0, 63, 7}, kUnknown)
      .Draw({60, 8, 63, 15}, kUnknown);
}
constexpr Point kDeadEndStart{2, 8};
constexpr Point kDeadEndNode{0, 15};

constexpr Point kCorridorStart{32, 8};

class PlannerGuardsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    const NetworkConfig network = testing::CorridorNetwork();
    ASSERT_TRUE(model_io::BuildModelFile(network, GuardConfig(), 20,
                                         model_io::InitTensors(network, NetworkRole::kPolicy, 1),
                                         {}, model_io::Provenance{}, &bytes_, &error))
        << error;
    ASSERT_TRUE(model_.Load(bytes_).ok());
  }

  void Init(Planner& planner, PlannerConfig config = {}) {
    const Status s = planner.Init(model_, config);
    ASSERT_TRUE(s.ok()) << s.message();
  }

  std::vector<uint8_t> bytes_;
  Model model_;
};

// A result the planner must overwrite, whatever it returns.
PlanResult Stale() {
  PlanResult plan;
  plan.node = 7;
  plan.action = 2;
  plan.target = {5, 5};
  plan.fallback = true;
  return plan;
}

void ExpectNoTarget(const PlanResult& plan, ExplorationState state) {
  EXPECT_EQ(plan.node, -1);
  EXPECT_EQ(plan.action, -1);
  EXPECT_EQ(plan.target.x, -1);
  EXPECT_EQ(plan.target.y, -1);
  EXPECT_TRUE(plan.log_probs.empty());
  EXPECT_FALSE(plan.fallback);
  EXPECT_EQ(plan.exploration, state) << ExplorationStateMessage(plan.exploration);
}

bool Contains(const char* text, const char* part) { return std::strstr(text, part) != nullptr; }

TEST_F(PlannerGuardsTest, FullyKnownMapIsDoneWithNoFrontiers) {
  const Belief map = KnownMap();
  Planner planner;
  Init(planner);
  ASSERT_TRUE(planner.Reset(map.view(), kCorridorStart).ok());
  ASSERT_EQ(planner.observation().total_utility(), 0);
  PlanResult plan = Stale();
  ASSERT_TRUE(planner.Plan(&plan).ok());
  ExpectNoTarget(plan, ExplorationState::kDoneNoFrontiers);
  EXPECT_TRUE(plan.done());

  // Without the guards the policy moves on.
  Planner unguarded;
  Init(unguarded, {.deployment_guards = false});
  ASSERT_TRUE(unguarded.Reset(map.view(), kCorridorStart).ok());
  ASSERT_TRUE(unguarded.Plan(&plan).ok());
  EXPECT_GT(plan.node, 0);
  EXPECT_EQ(plan.exploration, ExplorationState::kExploring);
  EXPECT_FALSE(plan.done());
}

TEST_F(PlannerGuardsTest, FrontiersBehindAWallAreDoneWithTheirOwnReason) {
  const Belief map = WalledOffFrontier();
  Planner planner;
  Init(planner);
  ASSERT_TRUE(planner.Reset(map.view(), {8, 8}).ok());
  const ObservationBuilder& obs = planner.observation();
  ASSERT_GT(obs.total_utility(), 0);
  ASSERT_GT(obs.utilities()[obs.FindNode({55, 15})], 0);
  PlanResult plan = Stale();
  ASSERT_TRUE(planner.Plan(&plan).ok());
  ExpectNoTarget(plan, ExplorationState::kDoneNoReachableFrontier);
  EXPECT_TRUE(plan.done());

  Planner unguarded;
  Init(unguarded, {.deployment_guards = false});
  ASSERT_TRUE(unguarded.Reset(map.view(), {8, 8}).ok());
  ASSERT_TRUE(unguarded.Plan(&plan).ok());
  EXPECT_GE(plan.node, 0);
  EXPECT_LE(plan.target.x, 20);  // A wander inside the robot's room.
  EXPECT_FALSE(plan.done());
}

TEST_F(PlannerGuardsTest, RobotNodeWithoutNeighbourIsAnErrorWithNoTarget) {
  const Belief map = ClosedPocket();
  for (const bool guards : {true, false}) {
    Planner planner;
    Init(planner, {.deployment_guards = guards});
    ASSERT_TRUE(planner.Reset(map.view(), {4, 4}).ok());
    ASSERT_EQ(planner.observation().neighbors(0).size(), 1u);
    ASSERT_GT(planner.observation().total_utility(), 0);
    PlanResult plan = Stale();
    const Status s = planner.Plan(&plan);
    EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << "guards " << guards;
    EXPECT_TRUE(Contains(s.message(), "no neighbour")) << s.message();
    ExpectNoTarget(plan, ExplorationState::kStuck);
    EXPECT_FALSE(plan.done());
  }
}

TEST_F(PlannerGuardsTest, EveryActionMaskedFallsBackToTheNearestFrontiersStep) {
  const Belief map = DeadEnd();
  Planner planner;
  Init(planner);
  ASSERT_TRUE(planner.Reset(map.view(), kDeadEndStart).ok());
  ASSERT_TRUE(planner.Update(map.view(), kDeadEndNode, Window::Full(64, 16)).ok());
  const ObservationBuilder& obs = planner.observation();
  ASSERT_EQ(obs.current_node(), 1);
  ASSERT_EQ(std::vector<int32_t>(obs.neighbors(1).begin(), obs.neighbors(1).end()),
            (std::vector<int32_t>{1, 0}));
  ASSERT_GT(obs.total_utility(), 0);

  PlanResult plan = Stale();
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_EQ(plan.node, 0);
  EXPECT_EQ(plan.action, 1);
  EXPECT_EQ(plan.target, kDeadEndStart);
  EXPECT_TRUE(plan.fallback);
  EXPECT_EQ(plan.exploration, ExplorationState::kExploring);
  EXPECT_EQ(plan.log_probs.size(), size_t(GuardConfig().k));  // The policy's.
  ASSERT_EQ(plan.action_mask.size(), size_t(GuardConfig().k));
  for (const uint8_t masked : plan.action_mask) EXPECT_EQ(masked, 1);

  // The robot drives out of the dead end and explores on (the policy, or the
  // oscillation guard if it turns back, leads away from node 1).
  ASSERT_TRUE(planner.Update(map.view(), plan.target, Window::Full(64, 16)).ok());
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_GT(plan.node, 1);
  EXPECT_EQ(plan.exploration, ExplorationState::kExploring);

  Planner unguarded;
  Init(unguarded, {.deployment_guards = false});
  ASSERT_TRUE(unguarded.Reset(map.view(), kDeadEndStart).ok());
  ASSERT_TRUE(unguarded.Update(map.view(), kDeadEndNode, Window::Full(64, 16)).ok());
  plan = Stale();
  const Status s = unguarded.Plan(&plan);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "every action of the current node is masked");
  ExpectNoTarget(plan, ExplorationState::kStuck);
}

TEST_F(PlannerGuardsTest, GraphAtCapacityPlansAndOneBeyondStopsThePlannerUntilReset) {
  const Belief corridor = testing::Corridor();  // The start and 14 lattice points.
  const Belief known = KnownMap();              // The start and all 18.
  Planner planner;
  Init(planner, {.max_nodes = 15});
  ASSERT_TRUE(planner.Reset(corridor.view(), kCorridorStart).ok());
  ASSERT_EQ(planner.observation().node_count(), 15);
  PlanResult plan;
  ASSERT_TRUE(planner.Plan(&plan).ok());
  ASSERT_GT(plan.node, 0);

  // The map opens up: the graph would need 19 nodes.
  Status s = planner.Update(known.view(), plan.target, Window::Full(64, 16));
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded);
  EXPECT_TRUE(Contains(s.message(), "max_nodes")) << s.message();
  EXPECT_EQ(planner.observation().node_count(), 15);
  plan = Stale();
  s = planner.Plan(&plan);
  EXPECT_EQ(s.code(), StatusCode::kCapacityExceeded);
  EXPECT_TRUE(Contains(s.message(), "full")) << s.message();
  ExpectNoTarget(plan, ExplorationState::kStuck);
  // Until a Reset, the planner stays stopped.
  EXPECT_EQ(planner.Update(corridor.view(), {32, 15}, {}).code(), StatusCode::kCapacityExceeded);
  EXPECT_EQ(planner.Plan(&plan).code(), StatusCode::kCapacityExceeded);

  ASSERT_TRUE(planner.Reset(corridor.view(), kCorridorStart).ok());
  ASSERT_TRUE(planner.Plan(&plan).ok());
  EXPECT_GT(plan.node, 0);

  // A Reset that overflows stops it the same way.
  EXPECT_EQ(planner.Reset(known.view(), kCorridorStart).code(), StatusCode::kCapacityExceeded);
  plan = Stale();
  EXPECT_EQ(planner.Plan(&plan).code(), StatusCode::kCapacityExceeded);
  ExpectNoTarget(plan, ExplorationState::kStuck);
}

TEST_F(PlannerGuardsTest, ResetRejectsAStartOutsideTheMapOrOffFreeSpace) {
  Belief map = testing::Corridor();  // Unknown for x < 8.
  map.Draw({20, 8, 20, 8}, kOccupied);
  Planner planner;
  Init(planner);
  struct Case {
    Point start;
    StatusCode code;
    const char* message;
  };
  const Case cases[] = {
      {{-1, 8}, StatusCode::kOutOfRange, "outside the map"},
      {{64, 8}, StatusCode::kOutOfRange, "outside the map"},
      {{32, 16}, StatusCode::kOutOfRange, "outside the map"},
      {{2, 8}, StatusCode::kInvalidArgument, "not a free cell"},   // Unknown.
      {{20, 8}, StatusCode::kInvalidArgument, "not a free cell"},  // Occupied.
  };
  for (const Case& c : cases) {
    // A failed Reset ends the exploration before it, too.
    ASSERT_TRUE(planner.Reset(map.view(), kCorridorStart).ok());
    const Status s = planner.Reset(map.view(), c.start);
    EXPECT_EQ(s.code(), c.code) << c.start.x << ", " << c.start.y;
    EXPECT_TRUE(Contains(s.message(), c.message)) << s.message();
    PlanResult plan = Stale();
    const Status planned = planner.Plan(&plan);
    EXPECT_EQ(planned.code(), StatusCode::kFailedPrecondition);
    EXPECT_TRUE(Contains(planned.message(), "Reset")) << planned.message();
    ExpectNoTarget(plan, ExplorationState::kStuck);
    EXPECT_EQ(planner.Update(map.view(), {32, 15}, Window::Full(64, 16)).code(),
              StatusCode::kFailedPrecondition);
  }
}

TEST_F(PlannerGuardsTest, UpdateRejectsARobotOutsideTheMapOrOffFreeSpace) {
  const Belief map = testing::Corridor();
  Planner planner;
  Init(planner);
  ASSERT_TRUE(planner.Reset(map.view(), kCorridorStart).ok());
  PlanResult plan;
  ASSERT_TRUE(planner.Plan(&plan).ok());
  const Point target = plan.target;
  ASSERT_GT(plan.node, 0);
  const int nodes = planner.observation().node_count();

  Belief occupied = map;
  occupied.Draw({target.x, target.y, target.x, target.y}, kOccupied);
  Belief unknown = map;
  unknown.Draw({target.x, target.y, target.x, target.y}, kUnknown);
  struct Case {
    const Belief* grid;
    Point robot;
    StatusCode code;
    const char* message;
  };
  const Case cases[] = {
      {&map, {-1, 0}, StatusCode::kOutOfRange, "outside the map"},
      {&map, {64, 15}, StatusCode::kOutOfRange, "outside the map"},
      {&map, {8, -3}, StatusCode::kOutOfRange, "outside the map"},
      {&occupied, target, StatusCode::kInvalidArgument, "not a free cell"},
      {&unknown, target, StatusCode::kInvalidArgument, "not a free cell"},
      {&map, {kCorridorStart.x + 1, kCorridorStart.y}, StatusCode::kInvalidArgument, "not a node"},
  };
  for (const Case& c : cases) {
    const Status s = planner.Update(c.grid->view(), c.robot, Window::Full(64, 16));
    EXPECT_EQ(s.code(), c.code) << c.robot.x << ", " << c.robot.y;
    EXPECT_TRUE(Contains(s.message(), c.message)) << s.message();
    // Nothing changed: the planner still plans from the start.
    EXPECT_EQ(planner.observation().current_node(), 0);
    EXPECT_EQ(planner.observation().node_count(), nodes);
    ASSERT_TRUE(planner.Plan(&plan).ok());
    EXPECT_GT(plan.node, 0);
  }
  EXPECT_TRUE(planner.Update(map.view(), target, Window::Full(64, 16)).ok());
  EXPECT_EQ(planner.observation().current_node(), planner.observation().FindNode(target));
}

TEST_F(PlannerGuardsTest, PlanWithoutAnExplorationLeavesNoTarget) {
  Planner uninitialised;
  PlanResult plan = Stale();
  EXPECT_EQ(uninitialised.Plan(&plan).code(), StatusCode::kFailedPrecondition);
  ExpectNoTarget(plan, ExplorationState::kStuck);

  Planner planner;
  Init(planner);
  plan = Stale();
  EXPECT_EQ(planner.Plan(&plan).code(), StatusCode::kFailedPrecondition);
  ExpectNoTarget(plan, ExplorationState::kStuck);
  EXPECT_EQ(planner.Plan(nullptr).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(planner.Update(testing::Corridor().view(), kCorridorStart, {}).code(),
            StatusCode::kFailedPrecondition);
}

TEST(ExplorationStateTest, MessagesSayWhy) {
  EXPECT_STREQ(ExplorationStateMessage(ExplorationState::kExploring), "exploring");
  const char* no_frontiers = ExplorationStateMessage(ExplorationState::kDoneNoFrontiers);
  const char* unreachable = ExplorationStateMessage(ExplorationState::kDoneNoReachableFrontier);
  const char* stuck = ExplorationStateMessage(ExplorationState::kStuck);
  EXPECT_TRUE(Contains(no_frontiers, "done") && Contains(no_frontiers, "utility 0"))
      << no_frontiers;
  EXPECT_TRUE(Contains(unreachable, "done") && Contains(unreachable, "reachable")) << unreachable;
  EXPECT_TRUE(Contains(stuck, "stuck")) << stuck;
  EXPECT_STREQ(ExplorationStateMessage(ExplorationState(200)), "unknown exploration state");
}

}  // namespace
}  // namespace ariadne
