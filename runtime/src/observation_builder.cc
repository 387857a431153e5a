#include "ariadne/observation_builder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/line_walk.h"

namespace ariadne {
namespace {

// Sizes derived from a validated config.
struct Layout {
  int down_width, down_height, bitset_half, bitset_side, bitset_words;
};

Layout MakeLayout(const ObservationConfig& c) {
  Layout l;
  const int s = c.frontier_downsample;
  l.down_width = (c.map_width + s - 1) / s;
  l.down_height = (c.map_height + s - 1) / s;
  // Down-sampled cells c with |s * c - v| < R satisfy |c - floor(v / s)| <= R / s + 1.
  l.bitset_half = (c.utility_range + s - 1) / s + 1;
  l.bitset_side = 2 * l.bitset_half + 1;
  l.bitset_words = (l.bitset_side * l.bitset_side + 63) / 64;
  return l;
}

// Every buffer, in arena order; the same code sizes and carves.
template <typename Fn>
void ForEachBuffer(const ObservationConfig& c, const Layout& l, Fn&& take) {
  // In 64 bits: RequiredArenaBytes() refuses what a 32-bit size_t cannot hold.
  const uint64_t down = uint64_t(l.down_width) * uint64_t(l.down_height);
  const uint64_t lattice = uint64_t(c.lattice_cols) * uint64_t(c.lattice_rows);
  const uint64_t nodes = uint64_t(c.max_nodes);
  take.template operator()<uint8_t>("down", down);
  take.template operator()<uint8_t>("is_frontier", down);
  take.template operator()<Point>("frontiers", down);
  take.template operator()<int32_t>("removed", down);
  take.template operator()<int32_t>("added", down);
  take.template operator()<int16_t>("lattice_x", uint64_t(c.lattice_cols));
  take.template operator()<int16_t>("lattice_y", uint64_t(c.lattice_rows));
  take.template operator()<int32_t>("lattice_node", lattice);
  take.template operator()<Point>("coords", nodes);
  take.template operator()<int32_t>("utility", nodes);
  take.template operator()<uint8_t>("frozen", nodes);
  take.template operator()<uint8_t>("guidepost", nodes);
  take.template operator()<int32_t>("neighbors", nodes * uint64_t(c.k));
  take.template operator()<uint8_t>("neighbor_count", nodes);
  take.template operator()<int64_t>("reach2", nodes);
  take.template operator()<uint64_t>("observed", nodes * uint64_t(l.bitset_words));
  take.template operator()<uint64_t>("scratch_key", nodes);
}

// kNN candidates sort by (squared distance, node index), packed in one key.
inline uint64_t NeighborKey(int64_t d2, int index) {
  return (uint64_t(d2) << 24) | uint64_t(index);
}

}  // namespace

ObservationBuilder::ObservationBuilder() = default;
ObservationBuilder::~ObservationBuilder() = default;

size_t ObservationBuilder::RequiredArenaBytes(const ObservationConfig& config) {
  if (!config.Validate().ok()) return 0;
  const Layout layout = MakeLayout(config);
  planning::ArenaCursor counter;
  ForEachBuffer(config, layout, [&]<typename T>(const char*, uint64_t n) { counter.Take<T>(n); });
  return planning::ArenaBytesFor(counter.used());
}

Status ObservationBuilder::Init(const ObservationConfig& config, std::span<std::byte> arena) {
  ARIADNE_ENSURE(!initialized_, kFailedPrecondition, "ObservationBuilder::Init called twice");
  ARIADNE_RETURN_IF_ERROR(config.Validate());
  // Node indices share a 24-bit field with the distance in NeighborKey.
  ARIADNE_ENSURE(config.max_nodes < (1 << 24), kInvalidArgument, "max_nodes must be < 2^24");
  planning::ArenaCursor carver;
  ARIADNE_RETURN_IF_ERROR(planning::AcquireArena(
      RequiredArenaBytes(config), arena, &owned_arena_,
      "arena smaller than ObservationBuilder::RequiredArenaBytes()", &carver));

  config_ = config;
  const Layout layout = MakeLayout(config);
  down_width_ = layout.down_width;
  down_height_ = layout.down_height;
  bitset_half_ = layout.bitset_half;
  bitset_side_ = layout.bitset_side;
  bitset_words_ = layout.bitset_words;

  void* slots[] = {&down_,      &is_frontier_, &frontiers_,      &removed_, &added_,
                   &lattice_x_, &lattice_y_,   &lattice_node_,   &coords_,  &utility_,
                   &frozen_,    &guidepost_,   &neighbors_,      &neighbor_count_,
                   &reach2_,    &observed_,    &scratch_key_};
  int slot = 0;
  arena_base_ = carver.base();
  ForEachBuffer(config, layout, [&]<typename T>(const char*, uint64_t n) {
    *static_cast<T**>(slots[slot++]) = carver.Take<T>(n);
  });
  arena_used_ = carver.used();

  if (config.lattice_spacing > 0) {
    for (int i = 0; i < config.lattice_cols; ++i)
      lattice_x_[i] = int16_t(i * config.lattice_spacing);
    for (int i = 0; i < config.lattice_rows; ++i)
      lattice_y_[i] = int16_t(i * config.lattice_spacing);
  } else {
    const double step_x = double(config.map_width - 1) / (config.lattice_cols - 1);
    const double step_y = double(config.map_height - 1) / (config.lattice_rows - 1);
    // numpy's round(linspace(...)): round half to even under the default rounding mode.
    for (int i = 0; i < config.lattice_cols; ++i) {
      lattice_x_[i] = int16_t(std::nearbyint(i * step_x));
    }
    for (int i = 0; i < config.lattice_rows; ++i) {
      lattice_y_[i] = int16_t(std::nearbyint(i * step_y));
    }
  }
  initialized_ = true;
  return Status::Ok();
}

Status ObservationBuilder::CopyFrom(const ObservationBuilder& other) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "ObservationBuilder used before Init()");
  ARIADNE_ENSURE(other.initialized_, kInvalidArgument,
                 "ObservationBuilder::CopyFrom: the source builder is not initialised");
  ARIADNE_ENSURE(other.config_ == config_, kInvalidArgument,
                 "ObservationBuilder::CopyFrom: the builders' configs differ");
  if (&other == this) return Status::Ok();
  // The derived sizes and arena_used_ follow from the config, so they are
  // equal already; every buffer sits at the same offset from each base.
  std::memcpy(arena_base_, other.arena_base_, arena_used_);
  state_ = other.state_;
  return Status::Ok();
}

Status ObservationBuilder::ValidateGrid(const GridView& grid) const {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "ObservationBuilder used before Init()");
  ARIADNE_ENSURE(grid.cells != nullptr, kInvalidArgument, "grid has no cells");
  if (config_.lattice_spacing == 0) {
    ARIADNE_ENSURE(grid.width == config_.map_width && grid.height == config_.map_height,
                   kInvalidArgument, "grid size differs from the configured map size");
  } else {
    // A spaced lattice takes any grid up to the capacity, from cell (0, 0).
    ARIADNE_ENSURE(grid.width >= 1 && grid.height >= 1 && grid.width <= config_.map_width &&
                       grid.height <= config_.map_height,
                   kInvalidArgument,
                   "grid larger than the capacity (map_width x map_height) the builder was "
                   "initialised with");
  }
  ARIADNE_ENSURE(grid.stride >= grid.width, kInvalidArgument, "grid stride is below its width");
  ARIADNE_ENSURE(grid.encoding == CellEncoding::kPublished ||
                     grid.encoding == CellEncoding::kRosOccupancy,
                 kInvalidArgument, "grid cell encoding is not a known encoding");
  ARIADNE_ENSURE(grid.encoding != CellEncoding::kRosOccupancy ||
                     (grid.occupied_threshold >= 1 && grid.occupied_threshold <= 100),
                 kInvalidArgument, "ROS occupied_threshold must be in [1, 100]");
  return Status::Ok();
}

int64_t ObservationBuilder::total_utility() const {
  int64_t sum = 0;
  for (int i = 0; i < state_.node_count; ++i) sum += utility_[i];
  return sum;
}

int ObservationBuilder::ObservedFrontiers(int node, std::span<int32_t> out) const {
  if (utility_[node] == 0) return 0;
  const int s = config_.frontier_downsample;
  const Point v = coords_[node];
  const int ox = v.x / s - bitset_half_;
  const int oy = v.y / s - bitset_half_;
  const uint64_t* bits = observed_ + size_t(node) * bitset_words_;
  const Point* list = frontiers_;
  const Point* list_end = frontiers_ + state_.frontier_count;
  int count = 0;
  for (int w = 0; w < bitset_words_; ++w) {
    for (uint64_t word = bits[w]; word != 0; word &= word - 1) {
      const int bit = w * 64 + std::countr_zero(word);
      const int cx = ox + bit % bitset_side_;
      const int cy = oy + bit / bitset_side_;
      if (!is_frontier_[cy * down_width_ + cx]) continue;
      // The list is sorted by x, then y.
      const Point f = {cx * s, cy * s};
      const Point* it = std::lower_bound(list, list_end, f, [](Point a, Point b) {
        return a.x < b.x || (a.x == b.x && a.y < b.y);
      });
      if (size_t(count) < out.size()) out[count] = int32_t(it - list);
      ++count;
    }
  }
  return count;
}

int ObservationBuilder::LatticeSlot(Point p) const {
  const int16_t* xs = lattice_x_;
  const int16_t* ys = lattice_y_;
  const int16_t* ix = std::lower_bound(xs, xs + config_.lattice_cols, p.x);
  const int16_t* iy = std::lower_bound(ys, ys + config_.lattice_rows, p.y);
  if (ix == xs + config_.lattice_cols || *ix != p.x) return -1;
  if (iy == ys + config_.lattice_rows || *iy != p.y) return -1;
  return int(ix - xs) * config_.lattice_rows + int(iy - ys);
}

int ObservationBuilder::FindNode(Point p) const {
  if (state_.node_count == 0) return -1;
  if (coords_[0] == p) return 0;
  const int slot = LatticeSlot(p);
  return slot < 0 ? -1 : lattice_node_[slot];
}

Status ObservationBuilder::FillNodeFeatures(std::span<float> out) const {
  ARIADNE_ENSURE(out.size() >= size_t(state_.node_count) * kNodeFeatureDim, kCapacityExceeded,
                 "feature buffer smaller than node_count() x kNodeFeatureDim");
  const Point origin = config_.robot_relative_coords ? state_.robot : Point{0, 0};
  for (int i = 0; i < state_.node_count; ++i) {
    float* f = out.data() + size_t(i) * kNodeFeatureDim;
    f[0] = float(coords_[i].x - origin.x) / config_.coord_scale;
    f[1] = float(coords_[i].y - origin.y) / config_.coord_scale;
    f[2] = float(utility_[i]) / config_.utility_scale;
    f[3] = float(guidepost_[i]);
  }
  return Status::Ok();
}

// ---------------------------------------------------------------- frontiers

void ObservationBuilder::UpdateFrontiers(const GridView& grid, Window changed) {
  state_.removed_count = 0;
  state_.added_count = 0;
  state_.frontiers_removed = 0;
  if (changed.empty()) return;
  const CellClassifier classify(grid);
  const int s = config_.frontier_downsample;
  const Window down_changed = {changed.x0 / s, changed.y0 / s, changed.x1 / s, changed.y1 / s};
  // Min-pool the blocks the change touches; a block that overhangs the map
  // counts as occupied there, as skimage's block_reduce pads with 0.
  for (int cy = down_changed.y0; cy <= down_changed.y1; ++cy) {
    for (int cx = down_changed.x0; cx <= down_changed.x1; ++cx) {
      uint8_t m = kCellFree;
      const int x_end = std::min(cx * s + s, grid.width);
      const int y_end = std::min(cy * s + s, grid.height);
      // Past the capacity a block overhangs the map; past a smaller grid, the
      // part of the map not yet known.
      if (x_end - cx * s < s || y_end - cy * s < s) {
        const bool past_map = cx * s + s > config_.map_width || cy * s + s > config_.map_height;
        m = past_map ? kCellOccupied : kCellUnknown;
      }
      for (int y = cy * s; y < y_end; ++y) {
        const uint8_t* row = grid.cells + size_t(y) * grid.stride;
        for (int x = cx * s; x < x_end; ++x) m = std::min(m, classify(row[x]));
      }
      down_[cy * down_width_ + cx] = m;
    }
  }
  // A cell's frontier flag depends on its 3 x 3 neighbourhood.
  const Window flags = Window{down_changed.x0 - 1, down_changed.y0 - 1, down_changed.x1 + 1,
                              down_changed.y1 + 1}
                           .Clipped(down_width_, down_height_);
  for (int cy = flags.y0; cy <= flags.y1; ++cy) {
    for (int cx = flags.x0; cx <= flags.x1; ++cx) {
      const int index = cy * down_width_ + cx;
      uint8_t frontier = 0;
      if (down_[index] == kCellFree) {
        int unknown = 0;
        for (int ny = std::max(cy - 1, 0); ny <= std::min(cy + 1, down_height_ - 1); ++ny) {
          for (int nx = std::max(cx - 1, 0); nx <= std::min(cx + 1, down_width_ - 1); ++nx) {
            unknown += down_[ny * down_width_ + nx] == kCellUnknown;
          }
        }
        frontier = unknown >= config_.frontier_min_unknown &&
                   unknown <= config_.frontier_max_unknown;
      }
      if (frontier != is_frontier_[index]) {
        if (frontier) {
          added_[state_.added_count++] = index;
        } else {
          removed_[state_.removed_count++] = index;
        }
        is_frontier_[index] = frontier;
      }
    }
  }
  state_.frontiers_removed = state_.removed_count;
  if (state_.removed_count > 0 || state_.added_count > 0) RebuildFrontierList();
}

void ObservationBuilder::RebuildFrontierList() {
  // The list is in column-major order, ascending x, then y (the published
  // list's): a down-sampled cell's rank is cx * down_height + cy. It changes
  // by this step's removed and added cells only, so it is edited, not
  // rescanned: a cost in frontiers, not in map area.
  const int s = config_.frontier_downsample;
  const auto rank = [&](int32_t down_index) {
    return int64_t(down_index % down_width_) * down_height_ + down_index / down_width_;
  };
  const auto rank_of = [&](Point f) { return int64_t(f.x / s) * down_height_ + f.y / s; };
  const auto by_rank = [&](int32_t a, int32_t b) { return rank(a) < rank(b); };
  std::sort(removed_, removed_ + state_.removed_count, by_rank);
  std::sort(added_, added_ + state_.added_count, by_rank);
  // Drop the removed cells in one pass (both lists ascend).
  int kept = 0;
  for (int i = 0, r = 0; i < state_.frontier_count; ++i) {
    const int64_t here = rank_of(frontiers_[i]);
    while (r < state_.removed_count && rank(removed_[r]) < here) ++r;
    if (r < state_.removed_count && rank(removed_[r]) == here) continue;
    frontiers_[kept++] = frontiers_[i];
  }
  // Merge the added cells in from the back, into the room the list has.
  int out = kept + state_.added_count;
  state_.frontier_count = out;
  for (int i = kept - 1, a = state_.added_count - 1; a >= 0;) {
    if (i >= 0 && rank_of(frontiers_[i]) > rank(added_[a])) {
      frontiers_[--out] = frontiers_[i--];
    } else {
      const int32_t d = added_[a--];
      frontiers_[--out] = {d % down_width_ * s, d / down_width_ * s};
    }
  }
}

// ---------------------------------------------------------------- nodes

Status ObservationBuilder::CollectNewNodes(const GridView& grid, Window changed,
                                           int* new_count) const {
  const CellClassifier classify(grid);
  int count = 0;
  for (int ix = 0; ix < config_.lattice_cols; ++ix) {
    if (lattice_x_[ix] < changed.x0 || lattice_x_[ix] > changed.x1) continue;
    for (int iy = 0; iy < config_.lattice_rows; ++iy) {
      if (lattice_y_[iy] < changed.y0 || lattice_y_[iy] > changed.y1) continue;
      if (lattice_node_[ix * config_.lattice_rows + iy] >= 0) continue;
      const uint8_t raw = grid.cells[size_t(lattice_y_[iy]) * grid.stride + lattice_x_[ix]];
      count += classify(raw) == kCellFree;
    }
  }
  ARIADNE_ENSURE(state_.node_count + count <= config_.max_nodes, kCapacityExceeded,
                 "viewpoint graph would exceed max_nodes");
  *new_count = count;
  return Status::Ok();
}

void ObservationBuilder::AppendNewNodes(const GridView& grid, Window changed) {
  const CellClassifier classify(grid);
  for (int ix = 0; ix < config_.lattice_cols; ++ix) {
    if (lattice_x_[ix] < changed.x0 || lattice_x_[ix] > changed.x1) continue;
    for (int iy = 0; iy < config_.lattice_rows; ++iy) {
      if (lattice_y_[iy] < changed.y0 || lattice_y_[iy] > changed.y1) continue;
      int32_t& slot = lattice_node_[ix * config_.lattice_rows + iy];
      if (slot >= 0) continue;
      const Point p = {lattice_x_[ix], lattice_y_[iy]};
      if (classify(grid.cells[size_t(p.y) * grid.stride + p.x]) != kCellFree) continue;
      slot = state_.node_count;
      coords_[state_.node_count] = p;
      utility_[state_.node_count] = 0;
      frozen_[state_.node_count] = 0;
      guidepost_[state_.node_count] = 0;
      neighbor_count_[state_.node_count] = 0;
      reach2_[state_.node_count] = -1;
      ++state_.node_count;
    }
  }
}

// ---------------------------------------------------------------- edges

// The nodes the `take` nearest to `p` are among, as NeighborKey()s in
// `keys`; returns how many. Lattice rings around p's nearest lattice point,
// outward, until `take` candidates are nearer than any point outside the rings
// can be: the same `take` smallest keys as over every node, at a cost that
// does not grow with the map. Node 0 (the start) is always a candidate.
int ObservationBuilder::NearestCandidates(Point p, int take, uint64_t* keys) const {
  const int cols = config_.lattice_cols, rows = config_.lattice_rows;
  const int cx = int(std::lower_bound(lattice_x_, lattice_x_ + cols, p.x) - lattice_x_);
  const int cy = int(std::lower_bound(lattice_y_, lattice_y_ + rows, p.y) - lattice_y_);
  int count = 0;
  keys[count++] = NeighborKey(SquaredDistance(p, coords_[0]), 0);
  auto visit = [&](int ix, int iy) {
    const int node = lattice_node_[ix * rows + iy];
    if (node > 0) keys[count++] = NeighborKey(SquaredDistance(p, coords_[node]), node);
  };
  // Ring r holds the lattice points whose index is r columns or rows from
  // (cx - 1 .. cx, cy - 1 .. cy), the cell of the lattice that holds p.
  int x0 = cx - 1, x1 = cx, y0 = cy - 1, y1 = cy;  // The band visited, inclusive.
  for (int ix = std::max(x0, 0); ix <= std::min(x1, cols - 1); ++ix) {
    for (int iy = std::max(y0, 0); iy <= std::min(y1, rows - 1); ++iy) visit(ix, iy);
  }
  while (x0 > 0 || y0 > 0 || x1 < cols - 1 || y1 < rows - 1) {
    // Every point outside the band is at least this far along x or y.
    int64_t gap = std::numeric_limits<int64_t>::max();
    if (x0 > 0) gap = std::min<int64_t>(gap, p.x - lattice_x_[x0 - 1]);
    if (x1 < cols - 1) gap = std::min<int64_t>(gap, lattice_x_[x1 + 1] - p.x);
    if (y0 > 0) gap = std::min<int64_t>(gap, p.y - lattice_y_[y0 - 1]);
    if (y1 < rows - 1) gap = std::min<int64_t>(gap, lattice_y_[y1 + 1] - p.y);
    if (count >= take && gap > 0) {
      std::nth_element(keys, keys + take - 1, keys + count);
      // Strictly nearer: an outside point at the same distance could win the tie.
      if (int64_t(keys[take - 1] >> 24) < gap * gap) return count;
    }
    const int nx0 = std::max(x0 - 1, 0), nx1 = std::min(x1 + 1, cols - 1);
    const int ny0 = std::max(y0 - 1, 0), ny1 = std::min(y1 + 1, rows - 1);
    for (int ix = nx0; ix <= nx1; ++ix) {
      for (int iy = ny0; iy <= ny1; ++iy) {
        if (ix >= x0 && ix <= x1 && iy >= y0 && iy <= y1) continue;  // Visited.
        visit(ix, iy);
      }
    }
    x0 = nx0, x1 = nx1, y0 = ny0, y1 = ny1;
  }
  return count;
}

void ObservationBuilder::ComputeNeighbors(const GridView& grid, const CellClassifier& classify,
                                          int node) {
  const Point p = coords_[node];
  const int take = std::min(config_.k, state_.node_count);
  uint64_t* keys = scratch_key_;
  const int candidates = NearestCandidates(p, take, keys);
  if (take < candidates) std::nth_element(keys, keys + take - 1, keys + candidates);
  std::sort(keys, keys + take);
  // With fewer than k nodes any new node joins the list; -1 marks that.
  reach2_[node] = take < config_.k ? -1 : int64_t(keys[take - 1] >> 24);
  int32_t* out = neighbors_ + size_t(node) * config_.k;
  int count = 0;
  for (int i = 0; i < take; ++i) {
    const int j = int(keys[i] & 0xFFFFFF);
    if (j == node || !planning::LineBlocked(grid, classify, p, coords_[j])) out[count++] = j;
  }
  neighbor_count_[node] = uint8_t(count);
}

void ObservationBuilder::UpdateEdges(const GridView& grid, Window changed, int first_new,
                                     bool all) {
  const CellClassifier classify(grid);
  const bool grew = first_new < state_.node_count;
  for (int i = 0; i < state_.node_count; ++i) {
    bool recompute = all || i >= first_new;
    if (!recompute) {
      if (reach2_[i] < 0) {
        recompute = grew;
      } else {
        // Every line to a candidate stays inside the square of half-side
        // sqrt(reach2) around the node, and so does every new node that could
        // displace one.
        const int r = int(std::sqrt(double(reach2_[i]))) + 1;
        const Point p = coords_[i];
        recompute = changed.Intersects({p.x - r, p.y - r, p.x + r, p.y + r});
      }
    }
    if (recompute) ComputeNeighbors(grid, classify, i);
  }
}

// ---------------------------------------------------------------- utilities

int ObservationBuilder::CountObservable(const GridView& grid, const CellClassifier& classify,
                                        int node, uint64_t* bits) const {
  std::memset(bits, 0, sizeof(uint64_t) * bitset_words_);
  const int s = config_.frontier_downsample;
  const Point v = coords_[node];
  const int ox = v.x / s - bitset_half_;
  const int oy = v.y / s - bitset_half_;
  const int64_t range2 = int64_t(config_.utility_range) * config_.utility_range;
  int count = 0;
  for (int by = 0; by < bitset_side_; ++by) {
    const int cy = oy + by;
    if (cy < 0 || cy >= down_height_) continue;
    for (int bx = 0; bx < bitset_side_; ++bx) {
      const int cx = ox + bx;
      if (cx < 0 || cx >= down_width_ || !is_frontier_[cy * down_width_ + cx]) continue;
      const Point f = {cx * s, cy * s};
      if (SquaredDistance(f, v) >= range2 || planning::LineBlocked(grid, classify, v, f)) continue;
      const int bit = by * bitset_side_ + bx;
      bits[bit >> 6] |= uint64_t(1) << (bit & 63);
      ++count;
    }
  }
  return count;
}

void ObservationBuilder::UpdateUtilities(const GridView& grid, Window changed, int first_new,
                                         bool all) {
  const CellClassifier classify(grid);
  const int s = config_.frontier_downsample;
  if (config_.utility_rule == UtilityRule::kExact) {
    // A node's count depends on frontier flags and lines within utility_range of it.
    const Window reach = {changed.x0 - 2 * s, changed.y0 - 2 * s, changed.x1 + 2 * s,
                          changed.y1 + 2 * s};
    const int r = config_.utility_range;
    for (int i = 0; i < state_.node_count; ++i) {
      const Point v = coords_[i];
      if (!all && i < first_new && !reach.Intersects({v.x - r, v.y - r, v.x + r, v.y + r})) {
        continue;
      }
      uint64_t* bits = observed_ + size_t(i) * bitset_words_;
      utility_[i] = guidepost_[i] ? 0 : CountObservable(grid, classify, i, bits);
    }
    return;
  }

  const int64_t radius2 = int64_t(config_.utility_update_radius) * config_.utility_update_radius;
  const int64_t range2 = int64_t(config_.utility_update_range) * config_.utility_update_range;
  for (int i = 0; i < first_new; ++i) {
    const Point v = coords_[i];
    if (frozen_[i] || SquaredDistance(v, state_.robot) > radius2) continue;
    uint64_t* bits = observed_ + size_t(i) * bitset_words_;
    const int ox = v.x / s - bitset_half_;
    const int oy = v.y / s - bitset_half_;
    auto bit_of = [&](int down_index) {
      const int bx = down_index % down_width_ - ox;
      const int by = down_index / down_width_ - oy;
      if (bx < 0 || by < 0 || bx >= bitset_side_ || by >= bitset_side_) return -1;
      return by * bitset_side_ + bx;
    };
    for (int r = 0; r < state_.removed_count; ++r) {
      const int bit = bit_of(removed_[r]);
      if (bit >= 0) bits[bit >> 6] &= ~(uint64_t(1) << (bit & 63));
    }
    for (int a = 0; a < state_.added_count; ++a) {
      const int bit = bit_of(added_[a]);
      if (bit < 0) continue;
      const Point f = {added_[a] % down_width_ * s, added_[a] / down_width_ * s};
      if (SquaredDistance(f, v) >= range2 || planning::LineBlocked(grid, classify, v, f)) continue;
      bits[bit >> 6] |= uint64_t(1) << (bit & 63);
    }
    int count = 0;
    for (int w = 0; w < bitset_words_; ++w) count += std::popcount(bits[w]);
    if (count <= config_.utility_zero_threshold) {
      count = 0;
      frozen_[i] = 1;
    }
    utility_[i] = count;
  }
  for (int i = first_new; i < state_.node_count; ++i) {
    utility_[i] = CountObservable(grid, classify, i, observed_ + size_t(i) * bitset_words_);
    frozen_[i] = utility_[i] == 0;
  }
}

// ---------------------------------------------------------------- episode

Status ObservationBuilder::Reset(const GridView& grid, Point start) {
  ARIADNE_RETURN_IF_ERROR(ValidateGrid(grid));
  ARIADNE_ENSURE(start.x >= 0 && start.x < grid.width && start.y >= 0 && start.y < grid.height,
                 kOutOfRange, "start position is outside the map");
  const CellClassifier classify(grid);
  ARIADNE_ENSURE(classify(grid.cells[size_t(start.y) * grid.stride + start.x]) == kCellFree,
                 kInvalidArgument, "start position is not a free cell of the grid");

  state_.has_episode = false;
  const size_t down_cells = size_t(down_width_) * down_height_;
  std::memset(down_, kCellUnknown, down_cells);
  std::memset(is_frontier_, 0, down_cells);
  state_.frontier_count = 0;
  std::fill(lattice_node_, lattice_node_ + size_t(config_.lattice_cols) * config_.lattice_rows, -1);

  // The start is node 0, whether or not it stands on a lattice point.
  state_.node_count = 1;
  coords_[0] = start;
  frozen_[0] = 0;
  guidepost_[0] = 1;
  const int start_slot = LatticeSlot(start);
  if (start_slot >= 0) lattice_node_[start_slot] = 0;
  const Window full = Window::Full(grid.width, grid.height);
  int new_count = 0;
  const Status capacity = CollectNewNodes(grid, full, &new_count);
  if (!capacity.ok()) {
    state_.node_count = 0;
    return capacity;
  }
  state_.robot = start;
  state_.current_node = 0;
  state_.grid_width = grid.width;
  state_.grid_height = grid.height;
  UpdateFrontiers(grid, full);
  state_.frontiers_removed = 0;
  AppendNewNodes(grid, full);
  UpdateEdges(grid, full, 0, true);
  UpdateUtilities(grid, full, 0, true);
  state_.has_episode = true;
  return Status::Ok();
}

Status ObservationBuilder::Step(const GridView& grid, Point robot, Window changed,
                                UpdateMode mode) {
  ARIADNE_RETURN_IF_ERROR(ValidateGrid(grid));
  ARIADNE_ENSURE(state_.has_episode, kFailedPrecondition, "Step called before a successful Reset");
  ARIADNE_ENSURE(mode == UpdateMode::kIncremental || mode == UpdateMode::kFullRebuild,
                 kInvalidArgument, "update mode is not a known mode");
  ARIADNE_ENSURE(robot.x >= 0 && robot.x < grid.width && robot.y >= 0 && robot.y < grid.height,
                 kOutOfRange, "robot position is outside the map");
  // A node's cell was free when it joined the graph; the caller's map may
  // have changed it since.
  const CellClassifier classify(grid);
  ARIADNE_ENSURE(classify(grid.cells[size_t(robot.y) * grid.stride + robot.x]) == kCellFree,
                 kInvalidArgument, "robot position is not a free cell of the grid");
  const int node = FindNode(robot);
  ARIADNE_ENSURE(node >= 0, kInvalidArgument, "robot position is not a node of the graph");
  ARIADNE_ENSURE(grid.width >= state_.grid_width && grid.height >= state_.grid_height,
                 kInvalidArgument, "grid is smaller than at the last Reset() or Step()");
  const bool all = mode == UpdateMode::kFullRebuild;
  // Cells a grown grid adds are changed too: the whole grid is looked at.
  const bool grew = grid.width > state_.grid_width || grid.height > state_.grid_height;
  const Window window = all || grew ? Window::Full(grid.width, grid.height)
                                    : changed.Clipped(grid.width, grid.height);
  int new_count = 0;
  ARIADNE_RETURN_IF_ERROR(CollectNewNodes(grid, window, &new_count));

  // Published order: visit, sense (done by the caller), frontiers, graph.
  utility_[node] = 0;
  frozen_[node] = 1;
  guidepost_[node] = 1;
  state_.current_node = node;
  state_.robot = robot;
  state_.grid_width = grid.width;
  state_.grid_height = grid.height;
  UpdateFrontiers(grid, window);
  const int first_new = state_.node_count;
  AppendNewNodes(grid, window);
  UpdateEdges(grid, window, first_new, all);
  UpdateUtilities(grid, window, first_new, all);
  return Status::Ok();
}

}  // namespace ariadne
