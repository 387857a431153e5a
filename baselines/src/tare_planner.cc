#include "ariadne/baselines/tare_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/graph_search.h"
#include "open_path.h"

namespace ariadne::baselines {
namespace {

// A 2-opt move must shorten the tour by more than this (pixels).
constexpr double kMinImprovement = 1e-7;

}  // namespace

Status TareConfig::Validate() const {
  ARIADNE_RETURN_IF_ERROR(local.Validate());
  ARIADNE_ENSURE(horizon_cells >= 1 && horizon_cells <= 32767, kInvalidArgument,
                 "horizon_cells must be in [1, 32767]");
  ARIADNE_ENSURE(subspace_cells >= 1 && subspace_cells <= 32767, kInvalidArgument,
                 "subspace_cells must be in [1, 32767]");
  ARIADNE_ENSURE(max_subspaces >= 1 && max_subspaces <= 4096, kInvalidArgument,
                 "max_subspaces must be in [1, 4096]");
  return Status::Ok();
}

TarePlanner::TarePlanner() = default;
TarePlanner::~TarePlanner() { planning::DestroyPlaced(&search_); }

size_t TarePlanner::RequiredArenaBytes(int max_nodes, int k, const TareConfig& config) {
  if (!config.Validate().ok() || max_nodes < 1 || max_nodes > 1 << 24 || k < 1) return 0;
  const uint64_t nodes = uint64_t(max_nodes), tour = uint64_t(config.max_subspaces) + 1;
  return planning::ArenaBytesForParts(
      {planning::PlacedGraphSearchBytes(max_nodes, k),
       TareLocalPlanner::RequiredArenaBytes(max_nodes, k, config.local), nodes,
       nodes * sizeof(int32_t), tour * sizeof(int32_t), tour * sizeof(int32_t)});
}

Status TarePlanner::Init(int max_nodes, int k, uint64_t seed, const TareConfig& config,
                         std::span<std::byte> arena) {
  ARIADNE_ENSURE(search_ == nullptr, kFailedPrecondition, "TarePlanner::Init called twice");
  ARIADNE_RETURN_IF_ERROR(config.Validate());
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 24 && k >= 1, kInvalidArgument,
                 "max_nodes must be in [1, 2^24] and k >= 1");
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(
      planning::AcquireArena(RequiredArenaBytes(max_nodes, k, config), arena, &owned_arena_,
                             "arena smaller than TarePlanner::RequiredArenaBytes()", &cursor));
  ARIADNE_RETURN_IF_ERROR(planning::PlaceGraphSearch(cursor, max_nodes, k, &search_));
  const size_t local = TareLocalPlanner::RequiredArenaBytes(max_nodes, k, config.local);
  ARIADNE_RETURN_IF_ERROR(
      local_.Init(max_nodes, k, seed, config.local, {cursor.Take(local), local}));
  const uint64_t tour = uint64_t(config.max_subspaces) + 1;
  horizon_ = cursor.Take<uint8_t>(uint64_t(max_nodes));
  members_ = cursor.Take<int32_t>(uint64_t(max_nodes));
  tour_node_ = cursor.Take<int32_t>(tour);
  scratch_ = cursor.Take<int32_t>(tour);
  config_ = config;
  max_nodes_ = max_nodes;
  tour_count_ = 0;
  return Status::Ok();
}

// The exploring subspaces outside the horizon, each by its member nearest the
// robot, nearest first, into tour_node_[1..]; returns how many (at most
// max_subspaces).
int TarePlanner::CollectSubspaces(const ObservationBuilder& observation) {
  const auto coords = observation.node_coords();
  const auto utility = observation.utilities();
  const auto subspace = [&](int32_t i) { return SubspaceOf(coords[i]); };
  const auto nearer = [&](int32_t a, int32_t b) {
    const double da = search_->distance(a), db = search_->distance(b);
    return da != db ? da < db : a < b;
  };
  int members = 0;
  for (int i = 0; i < observation.node_count(); ++i) {
    if (!horizon_[i] && utility[i] > 0 && search_->reachable(i)) members_[members++] = i;
  }
  // Heap sorts: no recursion, no allocation; the orders are total.
  const auto by_subspace = [&](int32_t a, int32_t b) {
    const int64_t sa = subspace(a), sb = subspace(b);
    return sa != sb ? sa < sb : nearer(a, b);
  };
  std::make_heap(members_, members_ + members, by_subspace);
  std::sort_heap(members_, members_ + members, by_subspace);
  int groups = 0;  // The first member of each subspace, compacted in place.
  for (int m = 0; m < members; ++m) {
    if (m == 0 || subspace(members_[m]) != subspace(members_[m - 1])) {
      members_[groups++] = members_[m];
    }
  }
  std::make_heap(members_, members_ + groups, nearer);
  std::sort_heap(members_, members_ + groups, nearer);
  const int kept = std::min(groups, config_.max_subspaces);
  std::copy(members_, members_ + kept, tour_node_ + 1);
  return kept;
}

// Orders tour_node_[1..m]: nearest insertion from the robot, then 2-opt.
void TarePlanner::SolveTour(const ObservationBuilder& observation, int m) {
  if (m < 2) return;
  // Work on positions into a copy of the members, then write the order back.
  std::copy(tour_node_, tour_node_ + m + 1, scratch_);
  int32_t* path = members_;  // Free again after CollectSubspaces().
  // From the robot (position 0) along the graph; between members straight lines.
  const auto leg = [&](int a, int b) {
    if (a == 0) return search_->distance(scratch_[b]);
    return std::sqrt(double(SquaredDistance(observation.node_coords()[scratch_[a]],
                                            observation.node_coords()[scratch_[b]])));
  };
  path[0] = 0;
  int length = 1;
  // Members are nearest first: insert in that order.
  for (int j = 1; j <= m; ++j) InsertCheapest(path, &length, j, leg);
  for (int round = 0; round <= m; ++round) {
    double best = -kMinImprovement;
    int bi = 0, bj = 0;
    for (int i = 1; i < m; ++i) {
      for (int j = i + 1; j <= m; ++j) {
        // Legs between members are symmetric: only the two ends change.
        double delta = leg(path[i - 1], path[j]) - leg(path[i - 1], path[i]);
        if (j < m) delta += leg(path[i], path[j + 1]) - leg(path[j], path[j + 1]);
        if (delta < best) {
          best = delta;
          bi = i;
          bj = j;
        }
      }
    }
    if (bi == 0) break;
    std::reverse(path + bi, path + bj + 1);
  }
  for (int p = 1; p <= m; ++p) tour_node_[p] = scratch_[path[p]];
}

int64_t TarePlanner::SubspaceOf(Point p) const {
  return int64_t(p.y / config_.subspace_cells) << 32 | int64_t(p.x / config_.subspace_cells);
}

// The global target holds while its subspace is still in the tour (exploring
// and outside the horizon), as TARE keeps its global path: re-ordering the
// tour from every new position would turn the robot back and forth. Returns
// the joint of the local path to the global one (-1: no tour).
int TarePlanner::HoldGlobalTarget(const ObservationBuilder& observation) {
  int joint = tour_count_ > 0 ? tour_node_[1] : -1;
  for (int t = 1; t <= tour_count_ && committed_ >= 0; ++t) {
    if (SubspaceOf(observation.node_coords()[tour_node_[t]]) == committed_) {
      joint = tour_node_[t];
      break;
    }
  }
  committed_ = joint >= 0 ? SubspaceOf(observation.node_coords()[joint]) : -1;
  return joint;
}

Status TarePlanner::Plan(const GridView& /*belief*/, const ObservationBuilder& observation,
                         int* next_node) {
  ARIADNE_ENSURE(search_ != nullptr, kFailedPrecondition, "TarePlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  const int n = observation.node_count();
  ARIADNE_ENSURE(n <= max_nodes_, kCapacityExceeded, "graph has more nodes than max_nodes");
  const int robot = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(search_->Run(observation, robot));
  const Point at = observation.node_coords()[robot];
  const int h = config_.horizon_cells;
  for (int i = 0; i < n; ++i) {
    const Point p = observation.node_coords()[i];
    horizon_[i] = std::abs(p.x - at.x) <= h && std::abs(p.y - at.y) <= h;
  }
  // The robot goes on to the last local target while it still has utility,
  // as TARE follows its local path, whenever the horizon left something out:
  // re-planning every edge from a horizon that moves with the robot turns it
  // back and forth where viewpoints at the horizon's edge enter and leave it
  // at alternate steps (on 4 floors of 4x the area, 1 of 4 done without it).
  followed_target_ = tour_count_ > 0 && target_ >= 0 && target_ < n && target_ != robot &&
                     observation.utilities()[target_] > 0 && search_->reachable(target_);
  if (followed_target_) {
    *next_node = search_->FirstStep(target_);
    return Status::Ok();
  }
  target_ = -1;
  tour_node_[0] = robot;
  tour_count_ = CollectSubspaces(observation);
  SolveTour(observation, tour_count_);
  const int joint = HoldGlobalTarget(observation);
  const Status local = local_.PlanInHorizon(observation, {horizon_, size_t(n)}, joint, next_node);
  if (local.ok()) target_ = local_.last_target();
  if (local.code() != StatusCode::kFailedPrecondition || joint < 0) return local;
  // Nothing to cover in the horizon: along the graph to the tour's first subspace.
  *next_node = search_->FirstStep(joint);
  return Status::Ok();
}

}  // namespace ariadne::baselines
