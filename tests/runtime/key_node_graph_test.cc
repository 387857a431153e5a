#include "ariadne/planning/key_node_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/cell_values.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/map_generator.h"

namespace ariadne::planning {
namespace {

using Role = KeyNodeGraph::Role;

// A small window on the paper's maps, so that most of the map is summarised.
ObservationConfig SmallWindow(int max_policy_nodes) {
  ObservationConfig c = sim::ScaleFreeObservation();
  c.policy_window = 100;
  c.key_cluster_cells = 40;
  c.max_policy_nodes = max_policy_nodes;
  return c;
}

// The view as its specification says, with plain containers: shortest paths
// by an O(n^2) Dijkstra settling the smallest (distance, index) first (the
// tie rule graph_search.h documents), squares in a std::map.
struct ExpectedView {
  std::vector<int> source;
  std::vector<Role> role;
  std::vector<int64_t> utility;         // Window: the node's; key: the square's; path: 0.
  std::set<std::pair<int, int>> links;  // Chain links, in view indices, both ways.
  int dropped = 0;
};

ExpectedView BruteForce(const ObservationBuilder& obs) {
  const ObservationConfig& c = obs.config();
  const int n = obs.node_count();
  const int robot = obs.current_node();
  const Point r = obs.node_coords()[robot];
  std::vector<double> dist(n, INFINITY);
  std::vector<int> parent(n, -1);
  std::vector<bool> settled(n, false);
  dist[robot] = 0;
  for (;;) {
    int u = -1;
    for (int i = 0; i < n; ++i) {
      if (!settled[i] && dist[i] != INFINITY && (u < 0 || dist[i] < dist[u])) u = i;
    }
    if (u < 0) break;
    settled[u] = true;
    for (const int v : obs.neighbors(u)) {
      const double d =
          dist[u] + std::sqrt(double(SquaredDistance(obs.node_coords()[u], obs.node_coords()[v])));
      if (d < dist[v]) {
        dist[v] = d;
        parent[v] = u;
      }
    }
  }
  ExpectedView e;
  std::map<int, int> view_of;
  const auto add = [&](int i, Role role, int64_t utility) {
    view_of[i] = int(e.source.size());
    e.source.push_back(i);
    e.role.push_back(role);
    e.utility.push_back(utility);
  };
  const auto robot_list = obs.neighbors(robot);
  for (int i = 0; i < n; ++i) {
    const Point p = obs.node_coords()[i];
    const bool near =
        std::abs(p.x - r.x) <= c.policy_window && std::abs(p.y - r.y) <= c.policy_window;
    if (near || std::find(robot_list.begin(), robot_list.end(), i) != robot_list.end()) {
      add(i, Role::kWindow, obs.utilities()[i]);
    }
  }
  std::map<std::pair<int, int>, std::pair<int, int64_t>> squares;  // (sy, sx) -> (key, sum).
  for (int i = 0; i < n; ++i) {
    if (view_of.count(i) || obs.utilities()[i] <= 0 || dist[i] == INFINITY) continue;
    const Point p = obs.node_coords()[i];
    const std::pair<int, int> s{p.y / c.key_cluster_cells, p.x / c.key_cluster_cells};
    auto [it, fresh] = squares.try_emplace(s, i, 0);
    if (!fresh && dist[i] < dist[it->second.first]) it->second.first = i;
    it->second.second += obs.utilities()[i];
  }
  std::vector<std::pair<int, int64_t>> groups;
  for (const auto& [square, group] : squares) groups.push_back(group);
  std::sort(groups.begin(), groups.end(), [&](const auto& a, const auto& b) {
    return std::pair(dist[a.first], a.first) < std::pair(dist[b.first], b.first);
  });
  for (const auto& [key, sum] : groups) {
    if (view_of.count(key)) continue;
    std::vector<int> chain{key};
    int node = parent[key];
    while (!view_of.count(node)) {
      if (dist[chain.back()] - dist[node] >= c.key_cluster_cells) chain.push_back(node);
      node = parent[node];
    }
    if (e.source.size() + chain.size() > size_t(c.max_policy_nodes)) {
      ++e.dropped;
      continue;
    }
    int previous = view_of[node];
    for (int i = int(chain.size()) - 1; i >= 0; --i) {
      add(chain[i], i == 0 ? Role::kKey : Role::kPath, i == 0 ? sum : 0);
      const int v = int(e.source.size()) - 1;
      e.links.insert({previous, v});
      e.links.insert({v, previous});
      previous = v;
    }
  }
  return e;
}

void ExpectViewMatches(const KeyNodeGraph& view, const ObservationBuilder& obs,
                       const std::string& where) {
  SCOPED_TRACE(where);
  const ExpectedView e = BruteForce(obs);
  const ObservationConfig& c = obs.config();
  ASSERT_EQ(view.node_count(), int(e.source.size()));
  EXPECT_EQ(view.dropped_keys(), e.dropped);
  ASSERT_LE(view.node_count(), c.max_policy_nodes);
  const Point r = obs.node_coords()[obs.current_node()];
  EXPECT_EQ(view.source_nodes()[view.current()], obs.current_node());
  for (int v = 0; v < view.node_count(); ++v) {
    const int i = view.source_nodes()[v];
    ASSERT_EQ(i, e.source[v]) << "view node " << v;
    ASSERT_EQ(view.roles()[v], e.role[v]) << "view node " << v;
    const float* f = view.features().data() + size_t(v) * kNodeFeatureDim;
    EXPECT_EQ(f[0], float(obs.node_coords()[i].x - r.x) / c.coord_scale);
    EXPECT_EQ(f[1], float(obs.node_coords()[i].y - r.y) / c.coord_scale);
    EXPECT_EQ(f[2], float(e.utility[v]) / c.utility_scale) << "view node " << v;
    EXPECT_EQ(f[3], float(obs.guidepost()[i]));
    // The row: itself first; the observation's edges among window nodes in
    // its order; then the chain links, unless the row was full.
    const int32_t* row = view.neighbor_table() + size_t(v) * c.k;
    const int count = view.neighbor_counts()[v];
    ASSERT_GE(count, 1);
    EXPECT_EQ(row[0], v);
    std::set<int> listed(row, row + count);
    EXPECT_EQ(listed.size(), size_t(count)) << "no node twice in row " << v;
    if (e.role[v] == Role::kWindow) {
      std::vector<int> own;
      for (const int j : obs.neighbors(i)) {
        const auto at = std::find(e.source.begin(), e.source.end(), j);
        if (at != e.source.end() && e.role[at - e.source.begin()] == Role::kWindow) {
          own.push_back(int(at - e.source.begin()));
        }
      }
      const int keep = count == c.k ? c.k - 1 : int(own.size());
      for (int a = 0; a < std::min<int>(keep, int(own.size())); ++a) {
        EXPECT_EQ(row[a], own[a]) << "row " << v << " entry " << a;
      }
    }
    for (const auto& [from, to] : e.links) {
      if (from != v || from == view.current()) continue;
      if (count < c.k) {
        EXPECT_TRUE(listed.count(to)) << "link " << from << " -> " << to;
      }
    }
    for (int a = 1; a < count; ++a) {
      const bool window_edge = e.role[v] == Role::kWindow && e.role[row[a]] == Role::kWindow;
      EXPECT_TRUE(window_edge || e.links.count({v, row[a]})) << "row " << v << " entry " << a;
    }
  }
  // The robot's row is the observation's own list: the policy's actions.
  const auto robot_list = obs.neighbors(obs.current_node());
  const int32_t* row = view.neighbor_table() + size_t(view.current()) * c.k;
  ASSERT_EQ(view.neighbor_counts()[view.current()], robot_list.size());
  for (size_t a = 0; a < robot_list.size(); ++a) {
    EXPECT_EQ(view.source_nodes()[row[a]], robot_list[a]);
  }
}

// What an episode's views held, summed over its decisions.
struct Seen {
  int decisions = 0, keys = 0, paths = 0, dropped = 0;
};

// Drives a nearest-frontier episode on `truth` and checks the view at every decision.
sim::EpisodeConfig EpisodeIn(const ObservationConfig& setting) {
  sim::EpisodeConfig config;
  config.observation = setting;
  return config;
}

void CheckEpisode(const sim::GroundTruth& truth, const ObservationConfig& setting, int steps,
                  Seen* seen) {
  sim::EpisodeConfig config = sim::EpisodeConfigForMap(truth, EpisodeIn(setting));
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  KeyNodeGraph view;
  ASSERT_TRUE(view.Init(setting, config.observation.max_nodes).ok());
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(config.observation.max_nodes, setting.k).ok());
  for (int step = 0; step < steps && !episode.finished(); ++step) {
    ASSERT_TRUE(view.Build(episode.observation()).ok());
    ASSERT_NO_FATAL_FAILURE(ExpectViewMatches(view, episode.observation(),
                                              truth.name + " step " + std::to_string(step)));
    ++seen->decisions;
    seen->dropped += view.dropped_keys();
    for (const Role role : view.roles()) {
      seen->keys += role == Role::kKey ? 1 : 0;
      seen->paths += role == Role::kPath ? 1 : 0;
    }
    int next = -1;
    const Status planned = nearest.Plan(episode.belief(), episode.observation(), &next);
    if (!planned.ok()) break;
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(next, &result).ok());
  }
}

TEST(KeyNodeGraphTest, MatchesABruteForceConstructionOnGeneratedMaps) {
  for (const sim::MapLevel level : {sim::MapLevel::kMedium, sim::MapLevel::kComplex}) {
    const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = level, .seed = 11});
    Seen seen;
    ASSERT_NO_FATAL_FAILURE(CheckEpisode(truth, SmallWindow(400), 150, &seen));
    // Key and path nodes were there to check.
    EXPECT_GT(seen.keys, seen.decisions) << seen.decisions << " decisions";
    EXPECT_GT(seen.paths, 0);
  }
}

// Room for the window and a few key nodes only, in an open hall whose window
// fills: farther squares are dropped, and the bound holds.
TEST(KeyNodeGraphTest, DropsTheKeyNodesThatDoNotFit) {
  const ObservationConfig tight = SmallWindow(int(SmallWindow(400).WindowNodeBound()) + 6);
  std::vector<uint8_t> cells(640 * 480, kCellFree);
  for (int x = 0; x < 640; ++x) cells[x] = cells[479 * 640 + x] = kCellOccupied;
  for (int y = 0; y < 480; ++y) cells[y * 640] = cells[y * 640 + 639] = kCellOccupied;
  sim::GroundTruth hall;
  std::string error;
  ASSERT_TRUE(sim::MakeGroundTruth(640, 480, cells, {300, 240}, "hall", &hall, &error)) << error;
  Seen seen;
  ASSERT_NO_FATAL_FAILURE(CheckEpisode(hall, tight, 60, &seen));
  EXPECT_GT(seen.dropped, 0);
  EXPECT_GT(seen.keys, 0);
}

// A window holding the whole map is the observation itself, bit for bit:
// what a model trained without a window sees.
TEST(KeyNodeGraphTest, AWindowOverTheWholeMapIsTheObservation) {
  ObservationConfig setting = sim::ScaleFreeObservation();
  setting.policy_window = 640;
  setting.max_policy_nodes = int(setting.WindowNodeBound()) + 1;
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 2});
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeIn(setting)).ok());
  KeyNodeGraph view;
  ASSERT_TRUE(view.Init(setting, setting.max_nodes).ok());
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(setting.max_nodes, setting.k).ok());
  for (int step = 0; step < 20 && !episode.finished(); ++step) {
    const ObservationBuilder& obs = episode.observation();
    ASSERT_TRUE(view.Build(obs).ok());
    const int n = obs.node_count();
    ASSERT_EQ(view.node_count(), n);
    EXPECT_EQ(view.current(), obs.current_node());
    std::vector<float> features(size_t(n) * kNodeFeatureDim);
    ASSERT_TRUE(obs.FillNodeFeatures(features).ok());
    EXPECT_TRUE(std::equal(features.begin(), features.end(), view.features().begin()));
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(view.neighbor_counts()[i], obs.neighbor_counts()[i]);
      EXPECT_TRUE(std::equal(obs.neighbors(i).begin(), obs.neighbors(i).end(),
                             view.neighbor_table() + size_t(i) * setting.k));
    }
    int next = -1;
    if (!nearest.Plan(episode.belief(), obs, &next).ok()) break;
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(next, &result).ok());
  }
}

// The bound on floors 16 times the paper's area: every view holds at most
// max_policy_nodes, the window at most WindowNodeBound(), whatever the graph.
TEST(KeyNodeGraphTest, TheBoundHoldsOnTheLargestFloors) {
  const ObservationConfig setting = sim::ScaleFreeObservation();
  const sim::GroundTruth truth = sim::GenerateDungeonMap({2560, 1920, sim::MapLevel::kComplex, 3});
  sim::EpisodeConfig config = sim::EpisodeConfigForMap(truth, EpisodeIn(setting));
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  KeyNodeGraph view;
  ASSERT_TRUE(view.Init(setting, config.observation.max_nodes).ok());
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(config.observation.max_nodes, setting.k).ok());
  int largest_graph = 0, largest_view = 0;
  for (int step = 0; step < 400 && !episode.finished(); ++step) {
    const ObservationBuilder& obs = episode.observation();
    ASSERT_TRUE(view.Build(obs).ok());
    int window = 0;
    for (const Role role : view.roles()) window += role == Role::kWindow ? 1 : 0;
    EXPECT_LE(window, setting.WindowNodeBound());
    EXPECT_LE(view.node_count(), setting.max_policy_nodes);
    largest_graph = std::max(largest_graph, obs.node_count());
    largest_view = std::max(largest_view, view.node_count());
    int next = -1;
    if (!nearest.Plan(episode.belief(), obs, &next).ok()) break;
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(next, &result).ok());
  }
  // The test means something only if the graph outgrew the view.
  EXPECT_GT(largest_graph, 2 * largest_view) << largest_graph << " vs " << largest_view;
}

TEST(KeyNodeGraphTest, RefusesBadSettingsAndGraphsNamingTheSetting) {
  KeyNodeGraph view;
  const ObservationConfig published;
  Status s = view.Init(published, published.max_nodes);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("policy_window"), std::string::npos) << s.message();
  ObservationConfig setting = sim::ScaleFreeObservation();
  EXPECT_EQ(view.Init(setting, 0).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(view.Init(setting, 100).ok());
  EXPECT_EQ(view.Init(setting, 100).code(), StatusCode::kFailedPrecondition);

  // An observation with other window settings, and one past the capacity.
  const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = sim::MapLevel::kEasy});
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, EpisodeIn(SmallWindow(400))).ok());
  s = view.Build(episode.observation());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.message();
  sim::Episode same;
  ASSERT_TRUE(same.Reset(truth, EpisodeIn(setting)).ok());
  KeyNodeGraph tiny;
  ASSERT_TRUE(tiny.Init(setting, 1).ok());
  if (same.observation().node_count() > 1) {
    EXPECT_EQ(tiny.Build(same.observation()).code(), StatusCode::kCapacityExceeded);
  }
}

TEST(KeyNodeGraphTest, ObservationConfigRefusesInconsistentWindows) {
  const auto message = [](const ObservationConfig& c) {
    return std::string(c.Validate().message());
  };
  ObservationConfig c = sim::ScaleFreeObservation();
  ASSERT_TRUE(c.Validate().ok()) << c.Validate().message();
  ObservationConfig no_spacing = c;
  no_spacing.lattice_spacing = 0;
  no_spacing.lattice_cols = no_spacing.lattice_rows = 30;
  no_spacing.max_nodes = 901;
  EXPECT_NE(message(no_spacing).find("lattice_spacing"), std::string::npos) << message(no_spacing);
  ObservationConfig corner = c;
  corner.robot_relative_coords = false;
  EXPECT_NE(message(corner).find("robot_relative_coords"), std::string::npos);
  ObservationConfig small_squares = c;
  small_squares.key_cluster_cells = c.lattice_spacing - 1;
  EXPECT_NE(message(small_squares).find("key_cluster_cells"), std::string::npos);
  ObservationConfig crowded = c;
  crowded.max_policy_nodes = int(c.WindowNodeBound());
  EXPECT_NE(message(crowded).find("max_policy_nodes"), std::string::npos);
  ObservationConfig leftover;
  leftover.max_policy_nodes = 10;
  EXPECT_NE(message(leftover).find("without a policy_window"), std::string::npos);
  // The bound: 2 x 240 / 20 + 1 = 25 points a side, the start, 19 neighbours.
  EXPECT_EQ(c.WindowNodeBound(), 25 * 25 + 1 + 19);
}

}  // namespace
}  // namespace ariadne::planning
