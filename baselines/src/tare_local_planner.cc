#include "ariadne/baselines/tare_local_planner.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <new>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/graph_search.h"
#include "ariadne/planning/split_mix64.h"
#include "open_path.h"

namespace ariadne::baselines {
namespace {

// Stands for "no path" in the distance matrix: longer than any real path, and
// finite so that the local search can still add and subtract it.
constexpr double kNoPath = 1e9;
// A local-search move must shorten the path by more than this (pixels).
constexpr double kMinImprovement = 1e-7;

}  // namespace

Status TareLocalConfig::Validate() const {
  ARIADNE_ENSURE(iterations >= 1 && iterations <= 64, kInvalidArgument,
                 "iterations must be in [1, 64]");
  ARIADNE_ENSURE(sample_range >= 1 && sample_range <= 64, kInvalidArgument,
                 "sample_range must be in [1, 64]");
  ARIADNE_ENSURE(min_new_frontiers >= 1 && min_new_frontiers <= 1000, kInvalidArgument,
                 "min_new_frontiers must be in [1, 1000]");
  ARIADNE_ENSURE(max_viewpoints >= 1 && max_viewpoints <= 1024, kInvalidArgument,
                 "max_viewpoints must be in [1, 1024]");
  ARIADNE_ENSURE(max_observations >= 1 && max_observations <= 1 << 26, kInvalidArgument,
                 "max_observations must be in [1, 2^26]");
  ARIADNE_ENSURE(max_frontiers >= 1 && max_frontiers <= 1 << 24, kInvalidArgument,
                 "max_frontiers must be in [1, 2^24]");
  return Status::Ok();
}

TareLocalPlanner::TareLocalPlanner() = default;
TareLocalPlanner::~TareLocalPlanner() {
  planning::DestroyPlaced(&search_);
  planning::DestroyPlaced(&row_search_);
}

uint64_t TareLocalPlanner::CarveBuffers(planning::ArenaCursor& cursor, int max_nodes,
                                        const TareLocalConfig& config) {
  const uint64_t nodes = uint64_t(max_nodes);
  // The robot, the viewpoints and the exit of PlanInHorizon().
  const uint64_t side = uint64_t(config.max_viewpoints) + 2;
  const uint64_t viewpoints = uint64_t(config.max_viewpoints);
  candidate_ = cursor.Take<int32_t>(nodes);
  list_begin_ = cursor.Take<int32_t>(nodes);
  list_size_ = cursor.Take<int32_t>(nodes);
  gain_ = cursor.Take<int32_t>(nodes);
  chosen_ = cursor.Take<uint8_t>(nodes);
  candidate_of_ = cursor.Take<int32_t>(nodes);
  order_ = cursor.Take<int32_t>(nodes);
  observed_ = cursor.Take<int32_t>(size_t(config.max_observations));
  observers_ = cursor.Take<int32_t>(size_t(config.max_observations));
  observer_begin_ = cursor.Take<int32_t>(size_t(config.max_frontiers) + 1);
  covered_ = cursor.Take<uint8_t>(size_t(config.max_frontiers));
  cover_ = cursor.Take<int32_t>(side);
  tour_ = cursor.Take<int32_t>(side);
  scratch_ = cursor.Take<int32_t>(side);
  forward_ = cursor.Take<double>(side);
  backward_ = cursor.Take<double>(side);
  nearest_ = cursor.Take<double>(side);
  matrix_ = cursor.Take<double>(side * side);
  matrix_node_ = cursor.Take<int32_t>(side);
  rows_ = cursor.Take<double>(viewpoints * nodes);
  row_node_ = cursor.Take<int32_t>(viewpoints);
  row_stamp_ = cursor.Take<int32_t>(viewpoints);
  row_of_ = cursor.Take<int32_t>(nodes);
  previous_ = cursor.Take<int32_t>(viewpoints);
  best_tour_ = cursor.Take<int32_t>(viewpoints);
  return cursor.used();
}

size_t TareLocalPlanner::RequiredArenaBytes(int max_nodes, int k, const TareLocalConfig& config) {
  if (!config.Validate().ok() || max_nodes < 1 || max_nodes > 1 << 24 || k < 1) return 0;
  TareLocalPlanner counter;  // Only counts: its buffers stay null.
  planning::ArenaCursor cursor;
  const size_t search = planning::PlacedGraphSearchBytes(max_nodes, k);
  return planning::ArenaBytesForParts(
      {counter.CarveBuffers(cursor, max_nodes, config), search, search});
}

Status TareLocalPlanner::Init(int max_nodes, int k, uint64_t seed, const TareLocalConfig& config,
                              std::span<std::byte> arena) {
  ARIADNE_RETURN_IF_ERROR(config.Validate());
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 24 && k >= 1, kInvalidArgument,
                 "max_nodes must be in [1, 2^24] and k >= 1");
  max_nodes_ = 0;
  planning::DestroyPlaced(&search_);  // A second Init() starts over.
  planning::DestroyPlaced(&row_search_);
  owned_arena_.reset();
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(
      planning::AcquireArena(RequiredArenaBytes(max_nodes, k, config), arena, &owned_arena_,
                             "arena smaller than TareLocalPlanner::RequiredArenaBytes()", &cursor));
  CarveBuffers(cursor, max_nodes, config);
  ARIADNE_RETURN_IF_ERROR(planning::PlaceGraphSearch(cursor, max_nodes, k, &search_));
  ARIADNE_RETURN_IF_ERROR(planning::PlaceGraphSearch(cursor, max_nodes, k, &row_search_));
  std::fill(row_of_, row_of_ + max_nodes, -1);
  config_ = config;
  max_nodes_ = max_nodes;
  max_frontiers_ = config.max_frontiers;
  matrix_side_ = int(config.max_viewpoints) + 2;
  row_count_ = 0;
  seed_ = seed;
  Reset();
  return Status::Ok();
}

void TareLocalPlanner::Reset() {
  rng_state_ = seed_;
  best_count_ = 0;
  previous_count_ = 0;
  best_length_ = 0.0;
  last_target_ = -1;
}

void TareLocalPlanner::CollectViewpoints(const ObservationBuilder& observation) {
  const int n = observation.node_count();
  const int robot = observation.current_node();
  const auto utility = observation.utilities();
  std::fill(candidate_of_, candidate_of_ + n, -1);
  // Pass 1: who covers how many current frontiers; a node that covers fewer
  // than min_new_frontiers can never join a cover.
  candidate_count_ = 0;
  int64_t total = 0;
  for (int i = 0; i < n; ++i) {
    if (i == robot || utility[i] <= 0 || !search_->reachable(i) || !InHorizon(i)) continue;
    const int size = observation.ObservedFrontiers(i, {});
    if (size < config_.min_new_frontiers) continue;
    candidate_[candidate_count_] = i;
    list_size_[candidate_count_] = size;
    ++candidate_count_;
    total += size;
  }
  if (total > config_.max_observations) {
    // Keep the viewpoints that cover most (ties to the lower index) while they fit.
    capped_ = true;
    for (int c = 0; c < candidate_count_; ++c) order_[c] = c;
    std::sort(order_, order_ + candidate_count_, [&](int a, int b) {
      return list_size_[a] > list_size_[b] || (list_size_[a] == list_size_[b] && a < b);
    });
    int64_t used = 0;
    for (int r = 0; r < candidate_count_; ++r) {
      const int c = order_[r];
      const bool fits = used + list_size_[c] <= config_.max_observations;
      if (fits) used += list_size_[c];
      chosen_[c] = fits;
    }
    int kept = 0;
    for (int c = 0; c < candidate_count_; ++c) {
      if (!chosen_[c]) continue;
      candidate_[kept] = candidate_[c];
      list_size_[kept] = list_size_[c];
      ++kept;
    }
    candidate_count_ = kept;
  }
  // Pass 2: the lists, then the same pairs by frontier (a counting sort).
  frontier_count_ = int(observation.frontiers().size());
  std::fill(observer_begin_, observer_begin_ + frontier_count_ + 1, 0);
  int offset = 0;
  for (int c = 0; c < candidate_count_; ++c) {
    list_begin_[c] = offset;
    observation.ObservedFrontiers(candidate_[c], {observed_ + offset, size_t(list_size_[c])});
    for (int j = 0; j < list_size_[c]; ++j) ++observer_begin_[observed_[offset + j] + 1];
    offset += list_size_[c];
    candidate_of_[candidate_[c]] = c;
  }
  for (int f = 0; f < frontier_count_; ++f) observer_begin_[f + 1] += observer_begin_[f];
  // observer_begin_[f] serves as f's cursor and ends at f + 1's start.
  for (int c = 0; c < candidate_count_; ++c) {
    for (int j = 0; j < list_size_[c]; ++j) {
      observers_[observer_begin_[observed_[list_begin_[c] + j]]++] = c;
    }
  }
  for (int f = frontier_count_; f > 0; --f) observer_begin_[f] = observer_begin_[f - 1];
  observer_begin_[0] = 0;
}

void TareLocalPlanner::SelectCover(bool randomised) {
  std::memset(covered_, 0, size_t(frontier_count_));
  for (int c = 0; c < candidate_count_; ++c) {
    gain_[c] = list_size_[c];
    chosen_[c] = 0;
  }
  cover_count_ = 0;
  auto pick = [&](int c) {
    chosen_[c] = 1;
    cover_[cover_count_++] = c;
    const int32_t* list = observed_ + list_begin_[c];
    for (int j = 0; j < list_size_[c]; ++j) {
      const int f = list[j];
      if (covered_[f]) continue;
      covered_[f] = 1;
      for (int o = observer_begin_[f]; o < observer_begin_[f + 1]; ++o) --gain_[observers_[o]];
    }
  };
  const int min_gain = config_.min_new_frontiers;
  if (config_.reuse_previous) {
    for (int p = 0; p < previous_count_ && cover_count_ < config_.max_viewpoints; ++p) {
      const int c = candidate_of_[previous_[p]];
      if (c >= 0 && !chosen_[c] && gain_[c] >= min_gain) pick(c);
    }
  }
  // Candidates are in ascending node order, so a lower index is a lower node.
  auto better = [&](int a, int b) {
    if (gain_[a] != gain_[b]) return gain_[a] > gain_[b];
    const double da = search_->distance(candidate_[a]);
    const double db = search_->distance(candidate_[b]);
    return da != db ? da < db : a < b;
  };
  const int range = randomised ? config_.sample_range : 1;
  int32_t* top = order_;  // The best `range` candidates, best first.
  for (;;) {
    int found = 0;
    for (int c = 0; c < candidate_count_; ++c) {
      if (chosen_[c] || gain_[c] < min_gain) continue;
      if (found == range && !better(c, top[range - 1])) continue;
      int at = found < range ? found++ : range - 1;
      for (; at > 0 && better(c, top[at - 1]); --at) top[at] = top[at - 1];
      top[at] = c;
    }
    if (found == 0) break;
    if (cover_count_ == config_.max_viewpoints) {
      capped_ = true;
      break;
    }
    pick(top[randomised ? planning::UniformBelow(&rng_state_, found) : 0]);
  }
}

Status TareLocalPlanner::RowOf(const ObservationBuilder& observation, int node, int stamp,
                               const double** row) {
  int r = row_of_[node];
  if (r < 0) {
    if (row_count_ < config_.max_viewpoints) {
      r = row_count_++;
    } else {
      // Evict the row unused for longest; the current cover needs fewer rows
      // than there are, so one is not stamped `stamp`.
      r = 0;
      for (int i = 1; i < row_count_; ++i) {
        if (row_stamp_[i] < row_stamp_[r]) r = i;
      }
      row_of_[row_node_[r]] = -1;
    }
    ARIADNE_RETURN_IF_ERROR(row_search_->Run(observation, node));
    const auto dist = row_search_->distances();
    std::copy(dist.begin(), dist.end(), rows_ + size_t(r) * max_nodes_);
    row_node_[r] = node;
    row_of_[node] = r;
  }
  row_stamp_[r] = stamp;
  *row = rows_ + size_t(r) * max_nodes_;
  return Status::Ok();
}

double TareLocalPlanner::PathLength(const int32_t* path, int m) const {
  double length = 0.0;
  for (int i = 0; i < m; ++i) length += Dist(path[i], path[i + 1]);
  return length;
}

double TareLocalPlanner::SolvePath(int m) {
  // Nearest insertion: the position nearest to the path so far goes where it
  // lengthens the path least (the robot stays first).
  int32_t* path = tour_;
  double* key = nearest_;
  path[0] = 0;
  int length = 1;
  for (int j = 1; j <= m; ++j) key[j] = Dist(0, j);
  for (int step = 0; step < m; ++step) {
    int j = -1;
    for (int x = 1; x <= m; ++x) {
      if (key[x] >= 0.0 && (j < 0 || key[x] < key[j])) j = x;
    }
    InsertCheapest(path, &length, j, [this](int a, int b) { return Dist(a, b); });
    key[j] = -1.0;
    for (int x = 1; x <= m; ++x) {
      if (key[x] >= 0.0) key[x] = std::min(key[x], Dist(j, x));
    }
  }
  TwoOptAndOrOpt(m);
  return PathLength(path, m);
}

void TareLocalPlanner::TwoOptAndOrOpt(int m) {
  int32_t* t = tour_;
  double* fwd = forward_;   // fwd[i]: length of t[0..i] walked forwards.
  double* bwd = backward_;  // bwd[i]: the same edges walked backwards.
  const int max_rounds = 8 * (m + 1);
  for (int round = 0; round < max_rounds; ++round) {
    fwd[0] = bwd[0] = 0.0;
    for (int i = 0; i < m; ++i) {
      fwd[i + 1] = fwd[i] + Dist(t[i], t[i + 1]);
      bwd[i + 1] = bwd[i] + Dist(t[i + 1], t[i]);
    }
    double best = -kMinImprovement;
    int kind = 0;  // 1: reverse t[i..j]; 2: move t[i..j] after t[q] (reversed if rev).
    int bi = 0, bj = 0, bq = 0;
    bool brev = false;
    // 2-opt on an open path: reverse t[i..j].
    for (int i = 1; i < m; ++i) {
      for (int j = i + 1; j <= m; ++j) {
        double delta =
            Dist(t[i - 1], t[j]) - Dist(t[i - 1], t[i]) + (bwd[j] - bwd[i]) - (fwd[j] - fwd[i]);
        if (j < m) delta += Dist(t[i], t[j + 1]) - Dist(t[j], t[j + 1]);
        if (delta < best) {
          best = delta;
          kind = 1;
          bi = i;
          bj = j;
        }
      }
    }
    // Or-opt: move a segment of 1 to 3 positions elsewhere, either way round.
    for (int len = 1; len <= 3; ++len) {
      for (int i = 1; i + len - 1 <= m; ++i) {
        const int j = i + len - 1;
        const int a = t[i - 1];
        double removed = Dist(a, t[i]);
        if (j < m) removed += Dist(t[j], t[j + 1]) - Dist(a, t[j + 1]);
        const double reversal = (bwd[j] - bwd[i]) - (fwd[j] - fwd[i]);
        for (int q = 0; q <= m; ++q) {
          if (q >= i - 1 && q <= j) continue;
          const bool has_next = q < m;
          for (int rev = 0; rev < 2; ++rev) {
            const int first = rev ? t[j] : t[i];
            const int last = rev ? t[i] : t[j];
            double added = Dist(t[q], first) + (rev ? reversal : 0.0);
            if (has_next) added += Dist(last, t[q + 1]) - Dist(t[q], t[q + 1]);
            const double delta = added - removed;
            if (delta < best) {
              best = delta;
              kind = 2;
              bi = i;
              bj = j;
              bq = q;
              brev = rev;
            }
          }
        }
      }
    }
    if (kind == 0) return;
    if (kind == 1) {
      std::reverse(t + bi, t + bj + 1);
      continue;
    }
    int32_t* out = scratch_;
    int n = 0;
    for (int p = 0; p <= m; ++p) {
      if (p >= bi && p <= bj) continue;
      out[n++] = t[p];
      if (p != bq) continue;
      if (brev) {
        for (int s = bj; s >= bi; --s) out[n++] = t[s];
      } else {
        for (int s = bi; s <= bj; ++s) out[n++] = t[s];
      }
    }
    std::copy(out, out + m + 1, t);
  }
}

Status TareLocalPlanner::Plan(const GridView& /*belief*/, const ObservationBuilder& observation,
                              int* next_node) {
  return PlanInHorizon(observation, {}, -1, next_node);
}

Status TareLocalPlanner::PlanInHorizon(const ObservationBuilder& observation,
                                       std::span<const uint8_t> horizon, int exit_node,
                                       int* next_node) {
  ARIADNE_ENSURE(max_nodes_ > 0, kFailedPrecondition, "TareLocalPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  ARIADNE_ENSURE(horizon.empty() || horizon.size() >= size_t(observation.node_count()),
                 kInvalidArgument, "horizon flags fewer than the graph's nodes");
  ARIADNE_ENSURE(exit_node < observation.node_count(), kOutOfRange, "exit node is not a node");
  horizon_ = horizon;
  ARIADNE_ENSURE(int(observation.frontiers().size()) <= max_frontiers_, kCapacityExceeded,
                 "more frontiers than the planner's capacity");
  const int robot = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(search_->Run(observation, robot));
  // The last decision's path, for reuse.
  std::copy(best_tour_, best_tour_ + best_count_, previous_);
  previous_count_ = best_count_;
  best_count_ = 0;
  best_length_ = 0.0;
  last_target_ = -1;
  capped_ = false;
  for (int r = 0; r < row_count_; ++r) row_of_[row_node_[r]] = -1;
  row_count_ = 0;
  CollectViewpoints(observation);

  double best = std::numeric_limits<double>::infinity();
  for (int it = 0; it < config_.iterations && candidate_count_ > 0; ++it) {
    SelectCover(it > 0);
    const int m = cover_count_;
    if (m == 0) break;
    matrix_node_[0] = robot;
    for (int j = 1; j <= m; ++j) matrix_node_[j] = candidate_[cover_[j - 1]];
    for (int j = 1; j <= m; ++j) {
      const double* row = nullptr;
      ARIADNE_RETURN_IF_ERROR(RowOf(observation, matrix_node_[j], it, &row));
      double* out = matrix_ + size_t(j) * matrix_side_;
      for (int x = 0; x <= m; ++x) {
        const double d = row[matrix_node_[x]];
        out[x] = d == planning::GraphSearch::kUnreachable ? kNoPath : d;
      }
      matrix_[j] = search_->distance(matrix_node_[j]);
    }
    matrix_[0] = 0.0;
    // The exit ends the path: every edge out of it costs kNoPath, so the
    // local search keeps it last, and the path's length includes the leg to it.
    int solved = m;
    if (exit_node >= 0 && search_->reachable(exit_node)) {
      solved = m + 1;
      matrix_node_[solved] = exit_node;
      double* out = matrix_ + size_t(solved) * matrix_side_;
      std::fill(out, out + solved + 1, kNoPath);
      matrix_[solved] = search_->distance(exit_node);
      for (int j = 1; j <= m; ++j) {
        const double* row = rows_ + size_t(row_of_[matrix_node_[j]]) * max_nodes_;
        const double d = row[exit_node];
        matrix_[size_t(j) * matrix_side_ + solved] =
            d == planning::GraphSearch::kUnreachable ? kNoPath : d;
      }
    }
    const double length = SolvePath(solved);
    if (length < best) {
      best = length;
      int kept = 0;
      for (int p = 1; p <= solved; ++p) {
        if (tour_[p] <= m) best_tour_[kept++] = matrix_node_[tour_[p]];
      }
      best_count_ = m;
      best_length_ = length;
    }
  }

  int target = best_count_ > 0 ? best_tour_[0] : -1;
  if (target < 0) {
    // No viewpoint adds min_new_frontiers: the nearest node with utility.
    const auto utility = observation.utilities();
    for (int i = 0; i < observation.node_count(); ++i) {
      if (i == robot || utility[i] <= 0 || !search_->reachable(i) || !InHorizon(i)) continue;
      if (target < 0 || search_->distance(i) < search_->distance(target)) target = i;
    }
    ARIADNE_ENSURE(target >= 0, kFailedPrecondition,
                   horizon_.empty() ? "no reachable node has utility > 0"
                                    : "no reachable node in the horizon has utility > 0");
  }
  last_target_ = target;
  *next_node = search_->FirstStep(target);
  return Status::Ok();
}

}  // namespace ariadne::baselines
