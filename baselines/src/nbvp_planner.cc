#include "ariadne/baselines/nbvp_planner.h"

#include <algorithm>
#include <cmath>
#include <new>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/line_walk.h"
#include "ariadne/planning/split_mix64.h"

namespace ariadne::baselines {
namespace {

bool CellFree(const GridView& grid, const CellClassifier& classify, Point p) {
  return classify(grid.cells[size_t(p.y) * grid.stride + p.x]) == kCellFree;
}

}  // namespace

Status NbvpConfig::Validate() const {
  ARIADNE_ENSURE(max_iterations >= 1 && max_iterations <= 100000, kInvalidArgument,
                 "max_iterations must be in [1, 100000]");
  ARIADNE_ENSURE(iterations >= 1 && iterations <= max_iterations, kInvalidArgument,
                 "iterations must be in [1, max_iterations]");
  ARIADNE_ENSURE(max_attempts >= max_iterations && max_attempts <= 10000000, kInvalidArgument,
                 "max_attempts must be in [max_iterations, 10^7]");
  ARIADNE_ENSURE(max_edge_length >= 1 && max_edge_length <= 1024, kInvalidArgument,
                 "max_edge_length must be in [1, 1024]");
  ARIADNE_ENSURE(gain_range >= 1 && gain_range <= 1024, kInvalidArgument,
                 "gain_range must be in [1, 1024]");
  ARIADNE_ENSURE(lambda >= 0.0 && lambda <= 1000.0, kInvalidArgument,
                 "lambda must be in [0, 1000]");
  ARIADNE_ENSURE(cost_scale > 0.0 && std::isfinite(cost_scale), kInvalidArgument,
                 "cost_scale must be finite and > 0");
  return Status::Ok();
}

NbvpPlanner::NbvpPlanner() = default;
NbvpPlanner::~NbvpPlanner() = default;

uint64_t NbvpPlanner::Carve(planning::ArenaCursor& cursor, int max_nodes,
                            const NbvpConfig& config) {
  const size_t vertices = size_t(config.max_iterations) + 1;
  position_ = cursor.Take<Point>(vertices);
  parent_ = cursor.Take<int32_t>(vertices);
  cost_ = cursor.Take<double>(vertices);
  gain_ = cursor.Take<double>(vertices);
  kept_ = cursor.Take<Point>(vertices);
  node_key_ = cursor.Take<uint64_t>(size_t(max_nodes));
  return cursor.used();
}

size_t NbvpPlanner::RequiredArenaBytes(int max_nodes, const NbvpConfig& config) {
  if (!config.Validate().ok() || max_nodes < 1 || max_nodes > 1 << 20) return 0;
  NbvpPlanner counter;  // Only counts: its buffers stay null.
  planning::ArenaCursor cursor;
  return planning::ArenaBytesFor(counter.Carve(cursor, max_nodes, config));
}

Status NbvpPlanner::Init(int max_nodes, uint64_t seed, const NbvpConfig& config,
                         std::span<std::byte> arena) {
  ARIADNE_RETURN_IF_ERROR(config.Validate());
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 20, kInvalidArgument,
                 "max_nodes must be in [1, 2^20]");
  max_nodes_ = max_vertices_ = 0;
  owned_arena_.reset();
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(
      planning::AcquireArena(RequiredArenaBytes(max_nodes, config), arena, &owned_arena_,
                             "arena smaller than NbvpPlanner::RequiredArenaBytes()", &cursor));
  Carve(cursor, max_nodes, config);
  config_ = config;
  max_nodes_ = max_nodes;
  max_vertices_ = config.max_iterations + 1;
  seed_ = seed;
  Reset();
  return Status::Ok();
}

void NbvpPlanner::Reset() {
  rng_state_ = seed_;
  kept_count_ = 0;
  vertex_count_ = 0;
  best_gain_ = 0.0;
}

int NbvpPlanner::VisibleFrontiers(Point p, const GridView& belief, const CellClassifier& classify,
                                  const ObservationBuilder& observation) const {
  const auto frontiers = observation.frontiers();  // Ascending x, then y.
  const int r = config_.gain_range;
  const int64_t r2 = int64_t(r) * r;
  auto it = std::lower_bound(frontiers.begin(), frontiers.end(), p.x - r + 1,
                             [](Point f, int x) { return f.x < x; });
  int count = 0;
  for (; it != frontiers.end() && it->x < p.x + r; ++it) {
    if (SquaredDistance(*it, p) < r2 && !planning::LineBlocked(belief, classify, p, *it)) ++count;
  }
  return count;
}

int NbvpPlanner::AddVertex(Point p, int parent, const GridView& belief,
                           const CellClassifier& classify, const ObservationBuilder& observation) {
  const int v = vertex_count_++;
  const Point q = position_[parent];
  position_[v] = p;
  parent_[v] = parent;
  cost_[v] = cost_[parent] + std::hypot(double(p.x - q.x), double(p.y - q.y));
  gain_[v] = gain_[parent] + VisibleFrontiers(p, belief, classify, observation) *
                                 std::exp(-config_.lambda * cost_[v] / config_.cost_scale);
  return v;
}

void NbvpPlanner::Extend(const GridView& belief, const CellClassifier& classify,
                         const ObservationBuilder& observation) {
  Point sample;
  sample.x = planning::UniformBelow(&rng_state_, belief.width);
  sample.y = planning::UniformBelow(&rng_state_, belief.height);
  int nearest = 0;
  int64_t nearest_d2 = SquaredDistance(position_[0], sample);
  for (int v = 1; v < vertex_count_; ++v) {
    const int64_t d2 = SquaredDistance(position_[v], sample);
    if (d2 < nearest_d2) {
      nearest = v;
      nearest_d2 = d2;
    }
  }
  const Point q = position_[nearest];
  Point p = sample;
  const double d = std::sqrt(double(nearest_d2));
  if (d > config_.max_edge_length) {
    // Between q and the sample, so inside the map.
    const double t = config_.max_edge_length / d;
    p = {q.x + int(std::lround((sample.x - q.x) * t)),
         q.y + int(std::lround((sample.y - q.y) * t))};
  }
  if (p == q || !CellFree(belief, classify, p) || planning::LineBlocked(belief, classify, q, p)) {
    return;
  }
  AddVertex(p, nearest, belief, classify, observation);
}

int NbvpPlanner::NearestVisibleNode(Point p, Point robot, int current, const GridView& belief,
                                    const CellClassifier& classify,
                                    const ObservationBuilder& observation) {
  const auto coords = observation.node_coords();
  int count = 0;
  for (int i = 0; i < int(coords.size()); ++i) {
    if (i != current) node_key_[count++] = uint64_t(SquaredDistance(coords[i], p)) << 32 | i;
  }
  std::sort(node_key_, node_key_ + count);  // Nearest first, ties by index.
  for (int j = 0; j < count; ++j) {
    const int node = int(node_key_[j] & 0xffffffffu);
    if (!planning::LineBlocked(belief, classify, robot, coords[node])) return node;
  }
  return -1;
}

Status NbvpPlanner::Plan(const GridView& belief, const ObservationBuilder& observation,
                         int* next_node) {
  ARIADNE_ENSURE(max_vertices_ > 0, kFailedPrecondition, "NbvpPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  const ObservationConfig& map = observation.config();
  ARIADNE_ENSURE(belief.cells != nullptr && belief.width == map.map_width &&
                     belief.height == map.map_height && belief.stride >= belief.width,
                 kInvalidArgument, "belief does not fit the observation's map size");
  const int n = observation.node_count();
  ARIADNE_ENSURE(n > 0, kFailedPrecondition, "observation has no graph yet");
  ARIADNE_ENSURE(n <= max_nodes_, kCapacityExceeded, "graph has more nodes than max_nodes");
  const CellClassifier classify(belief);
  const int current = observation.current_node();
  const Point robot = observation.node_coords()[current];

  position_[0] = robot;
  parent_[0] = -1;
  cost_[0] = 0.0;
  gain_[0] = 0.0;
  vertex_count_ = 1;
  // The rest of the last best branch, while it still connects.
  for (int i = 0, parent = 0; i < kept_count_ && vertex_count_ <= config_.iterations; ++i) {
    const Point p = kept_[i];
    const Point q = position_[parent];
    if (p == q || !CellFree(belief, classify, p) || planning::LineBlocked(belief, classify, q, p)) {
      break;
    }
    parent = AddVertex(p, parent, belief, classify, observation);
  }
  kept_count_ = 0;
  int best = 0;
  for (int v = 1; v < vertex_count_; ++v) {
    if (gain_[v] > gain_[best]) best = v;
  }
  // vertex_count_ counts the root: iterations are vertex_count_ - 1.
  for (int attempts = 0; attempts < config_.max_attempts &&
                         (vertex_count_ <= config_.iterations ||
                          (gain_[best] <= 0.0 && vertex_count_ <= config_.max_iterations));
       ++attempts) {
    const int before = vertex_count_;
    Extend(belief, classify, observation);
    if (vertex_count_ > before && gain_[before] > gain_[best]) best = before;
  }
  best_gain_ = gain_[best];
  ARIADNE_ENSURE(best_gain_ > 0.0, kFailedPrecondition, "no vertex of the tree sees a frontier");

  // The branch root -> v1 -> ... -> best into kept_[0, depth), then the point
  // max_edge_length along it (its end when shorter); the vertices past that
  // point stay kept.
  int depth = 0;
  for (int v = best; v != 0; v = parent_[v]) ++depth;
  for (int v = best, slot = depth - 1; v != 0; v = parent_[v], --slot) kept_[slot] = position_[v];
  Point look = kept_[depth - 1];
  int beyond = depth;
  double walked = 0.0;
  for (int i = 0; i < depth; ++i) {
    const Point a = i == 0 ? robot : kept_[i - 1];
    const Point b = kept_[i];
    const double edge = std::hypot(double(b.x - a.x), double(b.y - a.y));
    if (walked + edge >= config_.max_edge_length) {
      const double t = (config_.max_edge_length - walked) / edge;
      look = {a.x + int(std::lround((b.x - a.x) * t)), a.y + int(std::lround((b.y - a.y) * t))};
      beyond = look == b ? i + 1 : i;
      break;
    }
    walked += edge;
  }
  std::copy(kept_ + beyond, kept_ + depth, kept_);
  lookahead_ = look;
  const int target = NearestVisibleNode(lookahead_, robot, current, belief, classify, observation);
  ARIADNE_ENSURE(target >= 0, kFailedPrecondition, "the robot sees no other graph node");
  kept_count_ = depth - beyond;
  *next_node = target;
  return Status::Ok();
}

}  // namespace ariadne::baselines
