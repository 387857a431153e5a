// Builds the policy's observation from a partial occupancy map: frontiers,
// the collision-free viewpoint graph, node utilities and guideposts
// (Cao et al., "ARiADNE", ICRA 2023, Sec. III-B; ../shared/docs/reference-setting.md).
//
// Two phases, as in TFLite Micro:
//   Init()   sizes every buffer from the config and takes its memory, once;
//   Reset() / Step()  never allocate.
//
// Arena layout (one block, carved in this order, each part 64-byte aligned):
//   +------------------+----------------+------------------------------------+
//   | down-sampled map | frontier flags | nodes: coords, utility, flags,     |
//   | + frontier lists | + diff lists   | neighbour lists, observed bitsets  |
//   +------------------+----------------+------------------------------------+
//
// Incremental by design: Step() re-examines only the cells inside the window
// the caller says changed (the sensor footprint), the frontier cells near it,
// the lattice points in it, and the edges whose k-nearest disc touches it. The
// same call with UpdateMode::kFullRebuild recomputes everything and is the
// reference the incremental path is tested against.
//
// Lifetime: the builder keeps no pointer to the grid between calls. Accessors
// return views into the arena that stay valid until the next Reset() or Step().
#ifndef ARIADNE_OBSERVATION_BUILDER_H_
#define ARIADNE_OBSERVATION_BUILDER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"
#include "ariadne/observation_config.h"
#include "ariadne/status.h"

namespace ariadne {

enum class UpdateMode : uint8_t {
  kIncremental = 0,  // Re-examine only what the changed window can affect.
  kFullRebuild = 1,  // Recompute frontiers, new nodes and every edge over the whole map.
};

inline constexpr int kNodeFeatureDim = 4;

class ObservationBuilder {
 public:
  ObservationBuilder();
  ~ObservationBuilder();
  ObservationBuilder(const ObservationBuilder&) = delete;
  ObservationBuilder& operator=(const ObservationBuilder&) = delete;

  // Bytes Init() needs for `config` (0 if the config is invalid).
  static size_t RequiredArenaBytes(const ObservationConfig& config);

  // Validates `config` and carves the buffers. With an empty `arena` the
  // builder allocates RequiredArenaBytes() itself, here and only here; a
  // caller's arena must outlive the builder and be at least that large.
  Status Init(const ObservationConfig& config, std::span<std::byte> arena = {});

  // Starts an episode with the robot at `start` (a free cell of `grid`), which
  // becomes node 0 and the first point of the route. The grid is the
  // configured map_width x map_height; with a spaced lattice
  // (ObservationConfig::lattice_spacing) any size up to that capacity, from
  // cell (0, 0), the rest of the capacity unknown. Past it: kInvalidArgument.
  Status Reset(const GridView& grid, Point start);

  // The robot has moved to the existing node at `robot`, which is marked
  // visited, and the belief changed only inside `changed` (cells, clipped to
  // the map; pass Window::Full() when unsure). Updates the observation in the
  // published order: visit, frontiers, new nodes, edges, utilities. On error
  // nothing has changed. With a spaced lattice the grid may have grown since
  // (never shrunk): its new cells count as changed.
  Status Step(const GridView& grid, Point robot, Window changed,
              UpdateMode mode = UpdateMode::kIncremental);

  // Makes this builder a copy of `other`, indistinguishable from it: the next
  // Reset() or Step() on either gives the same observation. Both must have
  // been Init()ed with equal configs (kInvalidArgument otherwise;
  // kFailedPrecondition when this one was not). Never allocates: equal configs
  // carve equal layouts, so the used arena bytes are copied in one block and
  // each builder keeps its own buffer pointers (and arena). Like Step(), it
  // ends the validity of the views this builder returned before.
  Status CopyFrom(const ObservationBuilder& other);

  const ObservationConfig& config() const { return config_; }
  bool initialized() const { return initialized_; }
  size_t arena_used_bytes() const { return arena_used_; }

  int node_count() const { return state_.node_count; }
  // Index of the node the robot stands on.
  int current_node() const { return state_.current_node; }
  // Node coordinates in index order: node 0 is the start, then lattice points
  // in the order they became free (ascending x, then y, within one update).
  std::span<const Point> node_coords() const { return {coords_, size_t(state_.node_count)}; }
  std::span<const int32_t> utilities() const { return {utility_, size_t(state_.node_count)}; }
  // 1 for nodes on the robot's route so far (the start included), else 0.
  std::span<const uint8_t> guidepost() const { return {guidepost_, size_t(state_.node_count)}; }
  // `node`'s neighbours, nearest first (ties by index), itself first.
  std::span<const int32_t> neighbors(int node) const {
    return {neighbors_ + size_t(node) * config_.k, size_t(neighbor_count_[node])};
  }
  // All lists as one node_count() x config().k table (row i holds
  // neighbor_counts()[i] entries), the layout GraphInput takes.
  const int32_t* neighbor_table() const { return neighbors_; }
  const uint8_t* neighbor_counts() const { return neighbor_count_; }
  // Frontier cells at full resolution (down-sampled cell times the factor),
  // ascending x, then y.
  std::span<const Point> frontiers() const { return {frontiers_, size_t(state_.frontier_count)}; }
  // Frontiers of the previous state that are gone after the last Step().
  int frontiers_removed() const { return state_.frontiers_removed; }
  int64_t total_utility() const;
  // The frontiers `node`'s utility counts that are still frontiers, as indices
  // into frontiers(), each once, in the node's window order (rows of
  // down-sampled cells). Writes the first out.size() of them and returns how
  // many there are (at most max_observed_frontiers()); 0 when the node's
  // utility is 0. Under the published rule this can be fewer than the
  // utility: a node beyond the update radius keeps counting frontiers that
  // have disappeared, and does not count new ones (nor does a node whose
  // utility has reached 0). Never allocates; `node` must be below
  // node_count().
  int ObservedFrontiers(int node, std::span<int32_t> out) const;
  // The most frontiers one node can count: the cells of its window.
  int max_observed_frontiers() const { return bitset_side_ * bitset_side_; }
  // Index of the node at exactly `p`, or -1.
  int FindNode(Point p) const;

  // Writes node_count() x kNodeFeatureDim floats, row-major:
  // (x / coord_scale, y / coord_scale, utility / utility_scale, guidepost),
  // x and y from the robot's position with robot_relative_coords.
  Status FillNodeFeatures(std::span<float> out) const;

 private:
  Status ValidateGrid(const GridView& grid) const;
  // Index into lattice_node_ of the lattice point at exactly `p`, or -1.
  int LatticeSlot(Point p) const;
  void UpdateFrontiers(const GridView& grid, Window changed);
  void RebuildFrontierList();
  // Counts the lattice points in `changed` that are free but not yet nodes;
  // kCapacityExceeded if they do not fit.
  Status CollectNewNodes(const GridView& grid, Window changed, int* new_count) const;
  void AppendNewNodes(const GridView& grid, Window changed);
  void UpdateEdges(const GridView& grid, Window changed, int first_new, bool all);
  int NearestCandidates(Point p, int take, uint64_t* keys) const;
  void ComputeNeighbors(const GridView& grid, const CellClassifier& classify, int node);
  void UpdateUtilities(const GridView& grid, Window changed, int first_new, bool all);
  // Sets `bits` to the frontiers `node` observes now and returns their number.
  int CountObservable(const GridView& grid, const CellClassifier& classify, int node,
                      uint64_t* bits) const;

  ObservationConfig config_;
  bool initialized_ = false;
  std::unique_ptr<std::byte[]> owned_arena_;
  std::byte* arena_base_ = nullptr;  // First aligned byte of the arena in use; buffers follow.
  size_t arena_used_ = 0;

  // Derived sizes.
  int down_width_ = 0;
  int down_height_ = 0;
  int bitset_side_ = 0;   // Side of a node's observable-frontier window, in down-sampled cells.
  int bitset_words_ = 0;  // uint64 words per node.
  int bitset_half_ = 0;

  // Buffers in the arena.
  uint8_t* down_ = nullptr;            // down_width_ * down_height_ min-pooled cells.
  uint8_t* is_frontier_ = nullptr;     // Same size; 1 for frontier cells.
  Point* frontiers_ = nullptr;         // Full-resolution frontier list.
  int32_t* removed_ = nullptr;         // Down-sampled indices of frontiers gone this step.
  int32_t* added_ = nullptr;           // Down-sampled indices of frontiers new this step.
  int16_t* lattice_x_ = nullptr;       // lattice_cols values.
  int16_t* lattice_y_ = nullptr;       // lattice_rows values.
  int32_t* lattice_node_ = nullptr;    // cols * rows; node index or -1, x-major.
  Point* coords_ = nullptr;
  int32_t* utility_ = nullptr;
  uint8_t* frozen_ = nullptr;          // kPublished: utility reached 0, never updated again.
  uint8_t* guidepost_ = nullptr;
  int32_t* neighbors_ = nullptr;       // max_nodes * k.
  uint8_t* neighbor_count_ = nullptr;
  int64_t* reach2_ = nullptr;          // Squared distance to the k-th nearest node; -1 if fewer than k.
  uint64_t* observed_ = nullptr;       // max_nodes * bitset_words_: frontiers counted by each node.
  uint64_t* scratch_key_ = nullptr;    // max_nodes kNN candidates: (distance^2 << 24) | index.

  // Everything an exploration changes is in the arena or here, so that
  // CopyFrom() copies the arena's bytes and this struct and cannot miss a
  // member added later: add it here.
  struct EpisodeState {
    bool has_episode = false;
    int node_count = 0;
    int current_node = 0;
    int frontier_count = 0;
    int removed_count = 0;
    int added_count = 0;
    int frontiers_removed = 0;
    Point robot{};
    int grid_width = 0;  // The grid of the last Reset() or Step().
    int grid_height = 0;
  };
  EpisodeState state_;
};

}  // namespace ariadne

#endif  // ARIADNE_OBSERVATION_BUILDER_H_
