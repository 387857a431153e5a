#include "ariadne/baselines/tare_local_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/planning/graph_search.h"
#include "tests/runtime/planner_test_support.h"

namespace ariadne {
namespace {

using testing::Belief;

// The frontiers some node other than the robot's covers now.
std::set<int> CoverableFrontiers(const ObservationBuilder& obs,
                                 const planning::GraphSearch& search) {
  std::set<int> all;
  std::vector<int32_t> list(obs.max_observed_frontiers());
  for (int i = 0; i < obs.node_count(); ++i) {
    if (i == obs.current_node() || !search.reachable(i)) continue;
    const int n = obs.ObservedFrontiers(i, list);
    all.insert(list.begin(), list.begin() + n);
  }
  return all;
}

std::set<int> TourCoverage(const ObservationBuilder& obs, std::span<const int32_t> tour) {
  std::set<int> covered;
  std::vector<int32_t> list(obs.max_observed_frontiers());
  for (const int v : tour) {
    const int n = obs.ObservedFrontiers(v, list);
    covered.insert(list.begin(), list.begin() + n);
  }
  return covered;
}

// Path lengths between the robot (position 0) and the tour's viewpoints.
std::vector<std::vector<double>> TourMatrix(const ObservationBuilder& obs,
                                            std::span<const int32_t> tour) {
  std::vector<int> nodes = {obs.current_node()};
  nodes.insert(nodes.end(), tour.begin(), tour.end());
  planning::GraphSearch search;
  EXPECT_TRUE(search.Init(obs.config().max_nodes, obs.config().k).ok());
  std::vector<std::vector<double>> d(nodes.size(), std::vector<double>(nodes.size()));
  for (size_t a = 0; a < nodes.size(); ++a) {
    EXPECT_TRUE(search.Run(obs, nodes[a]).ok());
    for (size_t b = 0; b < nodes.size(); ++b) d[a][b] = search.distance(nodes[b]);
  }
  return d;
}

double OrderLength(const std::vector<std::vector<double>>& d, const std::vector<int>& order) {
  double length = 0.0;
  for (size_t i = 0; i + 1 < order.size(); ++i) length += d[order[i]][order[i + 1]];
  return length;
}

TEST(TareLocalPlannerTest, VisitsTheNearerEndOfACorridorFirstAndCoversBothEnds) {
  const Belief corridor = testing::Corridor();
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(testing::CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  baselines::TareLocalPlanner planner;
  EXPECT_STREQ(planner.name(), "tare_local");
  baselines::TareLocalConfig config;
  config.min_new_frontiers = 1;  // Every frontier counts.
  ASSERT_TRUE(planner.Init(19, 4, /*seed=*/1, config).ok());
  int next = -1;
  ASSERT_TRUE(planner.Plan(corridor.view(), obs, &next).ok());
  EXPECT_TRUE(testing::IsCollisionFreeEdge(corridor.view(), obs, obs.current_node(), next));
  const auto tour = planner.last_tour();
  ASSERT_GE(tour.size(), 2u);
  const auto coords = obs.node_coords();
  EXPECT_EQ(planner.last_target(), tour[0]);
  EXPECT_LT(coords[tour[0]].x, 20) << "the left end is nearer";
  EXPECT_GT(coords[tour.back()].x, 40) << "then the right end";
  EXPECT_LT(coords[next].x, 20);
  planning::GraphSearch search;
  ASSERT_TRUE(search.Init(19, 4).ok());
  ASSERT_TRUE(search.Run(obs, obs.current_node()).ok());
  EXPECT_EQ(TourCoverage(obs, tour), CoverableFrontiers(obs, search));
  EXPECT_FALSE(planner.capped());
  // The reported length is the graph length of the path from the robot.
  std::vector<int> order(tour.size() + 1);
  for (size_t i = 0; i < order.size(); ++i) order[i] = int(i);
  EXPECT_NEAR(planner.last_tour_length(), OrderLength(TourMatrix(obs, tour), order), 1e-6);
}

TEST(TareLocalPlannerTest, ToursAreMaximalCoversInLocallyOptimalOrder) {
  // On generated maps, at every decision: no reachable viewpoint would add
  // min_new_frontiers frontiers to the tour's coverage (with 1: the tour
  // covers every frontier some viewpoint covers), no 2-opt or Or-opt move
  // shortens the path, and for short tours no order at all does.
  const ObservationConfig config;
  planning::GraphSearch search;
  ASSERT_TRUE(search.Init(config.max_nodes, config.k).ok());
  std::vector<int32_t> list;
  for (const int min_new : {1, baselines::TareLocalConfig{}.min_new_frontiers}) {
    baselines::TareLocalConfig tare_config;
    tare_config.min_new_frontiers = min_new;
    baselines::TareLocalPlanner planner;
    ASSERT_TRUE(planner.Init(config.max_nodes, config.k, /*seed=*/3, tare_config).ok());
    int decisions = 0;
    int brute_forced = 0;
    for (const sim::MapLevel level : {sim::MapLevel::kEasy, sim::MapLevel::kComplex}) {
      const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = level, .seed = 5});
      sim::Episode episode;
      ASSERT_TRUE(episode.Reset(truth, sim::EpisodeConfig{}).ok());
      planner.Reset();
      while (!episode.finished()) {
        const ObservationBuilder& obs = episode.observation();
        int next = -1;
        ASSERT_TRUE(planner.Plan(episode.belief(), obs, &next).ok());
        const auto tour = planner.last_tour();
        ASSERT_TRUE(search.Run(obs, obs.current_node()).ok());
        const std::set<int> covered = TourCoverage(obs, tour);
        list.resize(obs.max_observed_frontiers());
        if (min_new == 1) {
          EXPECT_EQ(covered, CoverableFrontiers(obs, search));
        }
        for (int i = 0; i < obs.node_count(); ++i) {
          if (i == obs.current_node() || !search.reachable(i)) continue;
          const int n = obs.ObservedFrontiers(i, list);
          const int added = int(std::count_if(list.begin(), list.begin() + n,
                                              [&](int f) { return !covered.contains(f); }));
          EXPECT_LT(added, min_new) << "node " << i << " would add to the cover";
        }
        if (!tour.empty()) {
          ++decisions;
          const auto d = TourMatrix(obs, tour);
          std::vector<int> order(tour.size() + 1);
          for (size_t i = 0; i < order.size(); ++i) order[i] = int(i);
          const double length = OrderLength(d, order);
          EXPECT_NEAR(planner.last_tour_length(), length, 1e-6);
          const int m = int(tour.size());
          for (int i = 1; i < m; ++i) {
            for (int j = i + 1; j <= m; ++j) {
              std::vector<int> moved = order;
              std::reverse(moved.begin() + i, moved.begin() + j + 1);
              EXPECT_GE(OrderLength(d, moved), length - 1e-6) << "2-opt " << i << ".." << j;
            }
          }
          for (int i = 1; i <= m; ++i) {
            for (int q = 0; q <= m; ++q) {  // Move position i after position q.
              if (q == i || q == i - 1) continue;
              std::vector<int> moved = order;
              moved.erase(moved.begin() + i);
              moved.insert(moved.begin() + (q < i ? q + 1 : q), order[i]);
              EXPECT_GE(OrderLength(d, moved), length - 1e-6) << "Or-opt " << i << " after " << q;
            }
          }
          if (m <= 6) {
            ++brute_forced;
            std::vector<int> other = order;
            do {
              EXPECT_GE(OrderLength(d, other), length - 1e-6) << m << " viewpoints";
            } while (std::next_permutation(other.begin() + 1, other.end()));
          }
        }
        sim::StepResult result;
        ASSERT_TRUE(episode.Step(next, &result).ok());
      }
    }
    EXPECT_GT(decisions, 40);
    EXPECT_GT(brute_forced, 10);
  }
}

TEST(TareLocalPlannerTest, FallsBackToTheNearestUtilityWhenNoFrontierIsCoverable) {
  // The pocket's frontiers are gone but the nodes around it, far from the
  // robot, keep their utility: no viewpoint covers a frontier any more.
  const testing::StalePocket scene;
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(scene.Config()).ok());
  ASSERT_TRUE(obs.Reset(scene.pocket.view(), scene.start).ok());
  const Point robot = obs.node_coords()[obs.neighbors(0)[1]];
  ASSERT_TRUE(obs.Step(scene.revealed.view(), robot, scene.changed).ok());
  ASSERT_GT(obs.total_utility(), 0);
  const int max_nodes = scene.Config().max_nodes;
  baselines::TareLocalPlanner tare;
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(tare.Init(max_nodes, 8, 1).ok());
  ASSERT_TRUE(nearest.Init(max_nodes, 8).ok());
  int from_tare = -1;
  int from_nearest = -1;
  ASSERT_TRUE(tare.Plan(scene.revealed.view(), obs, &from_tare).ok());
  ASSERT_TRUE(nearest.Plan(scene.revealed.view(), obs, &from_nearest).ok());
  EXPECT_TRUE(tare.last_tour().empty());
  EXPECT_EQ(tare.last_target(), nearest.last_target());
  EXPECT_EQ(from_tare, from_nearest);
}

TEST(TareLocalPlannerTest, CapacitiesCutTheProblemDownAndKeepTheMoveValid) {
  const Belief corridor = testing::Corridor();
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(testing::CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  baselines::TareLocalConfig one;
  one.max_viewpoints = 1;  // Both ends need a viewpoint.
  baselines::TareLocalConfig few;
  few.max_observations = 3;  // Fewer pairs than one end's viewpoints observe.
  for (const baselines::TareLocalConfig& config : {one, few}) {
    baselines::TareLocalPlanner planner;
    ASSERT_TRUE(planner.Init(19, 4, 1, config).ok());
    int next = -1;
    ASSERT_TRUE(planner.Plan(corridor.view(), obs, &next).ok());
    EXPECT_TRUE(planner.capped());
    EXPECT_TRUE(testing::IsCollisionFreeEdge(corridor.view(), obs, obs.current_node(), next));
    EXPECT_GT(obs.utilities()[planner.last_target()], 0);
  }
}

TEST(TareLocalPlannerTest, RejectsBadSettingsAndFailsCleanly) {
  auto with = [](auto set) {
    baselines::TareLocalConfig c;
    set(c);
    return c;
  };
  const baselines::TareLocalConfig bad[] = {
      with([](baselines::TareLocalConfig& c) { c.iterations = 0; }),
      with([](baselines::TareLocalConfig& c) { c.iterations = 65; }),
      with([](baselines::TareLocalConfig& c) { c.sample_range = 0; }),
      with([](baselines::TareLocalConfig& c) { c.min_new_frontiers = 0; }),
      with([](baselines::TareLocalConfig& c) { c.max_viewpoints = 0; }),
      with([](baselines::TareLocalConfig& c) { c.max_observations = 0; }),
      with([](baselines::TareLocalConfig& c) { c.max_frontiers = 0; }),
  };
  for (const baselines::TareLocalConfig& config : bad) {
    baselines::TareLocalPlanner planner;
    EXPECT_EQ(planner.Init(19, 4, 1, config).code(), StatusCode::kInvalidArgument);
  }
  const Belief known(64, 16, kCellFree);
  ObservationBuilder obs;
  ASSERT_TRUE(obs.Init(testing::CorridorConfig()).ok());
  ASSERT_TRUE(obs.Reset(known.view(), {20, 8}).ok());
  baselines::TareLocalPlanner planner;
  int next = -1;
  EXPECT_EQ(planner.Plan(known.view(), obs, &next).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(planner.Init(0, 4, 1).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(planner.Init(19, 4, 1).ok());
  EXPECT_EQ(planner.Plan(known.view(), obs, nullptr).code(), StatusCode::kInvalidArgument);
  const Status s = planner.Plan(known.view(), obs, &next);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_STREQ(s.message(), "no reachable node has utility > 0");
  baselines::TareLocalPlanner tiny;
  ASSERT_TRUE(tiny.Init(4, 4, 1).ok());
  EXPECT_EQ(tiny.Plan(known.view(), obs, &next).code(), StatusCode::kCapacityExceeded);
  baselines::TareLocalConfig narrow;
  narrow.max_frontiers = 1;
  baselines::TareLocalPlanner small;
  ASSERT_TRUE(small.Init(19, 4, 1, narrow).ok());
  const Belief corridor = testing::Corridor();
  ASSERT_TRUE(obs.Reset(corridor.view(), {20, 8}).ok());
  EXPECT_EQ(small.Plan(corridor.view(), obs, &next).code(), StatusCode::kCapacityExceeded);
}

TEST(TareLocalPlannerTest, ExploresGeneratedMapsAlongCollisionFreeEdges) {
  const ObservationConfig config;
  baselines::TareLocalPlanner planner;
  ASSERT_TRUE(planner.Init(config.max_nodes, config.k, /*seed=*/7).ok());
  testing::CheckOnGeneratedMaps(planner);
}

}  // namespace
}  // namespace ariadne
