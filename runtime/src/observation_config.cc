#include "ariadne/observation_config.h"

#include <algorithm>
#include <cstdint>

namespace ariadne {

Status ObservationConfig::Validate() const {
  ARIADNE_ENSURE(map_width >= 2 && map_width <= 32767, kInvalidArgument,
                 "map_width must be in [2, 32767]");
  ARIADNE_ENSURE(map_height >= 2 && map_height <= 32767, kInvalidArgument,
                 "map_height must be in [2, 32767]");
  ARIADNE_ENSURE(frontier_downsample >= 1 && frontier_downsample <= 64, kInvalidArgument,
                 "frontier_downsample must be in [1, 64]");
  ARIADNE_ENSURE(frontier_min_unknown >= 0 && frontier_min_unknown <= frontier_max_unknown &&
                     frontier_max_unknown <= 8,
                 kInvalidArgument,
                 "frontier unknown-neighbour bounds must satisfy 0 <= min <= max <= 8");
  ARIADNE_ENSURE(lattice_cols >= 2 && lattice_cols <= map_width, kInvalidArgument,
                 "lattice_cols must be in [2, map_width]");
  ARIADNE_ENSURE(lattice_rows >= 2 && lattice_rows <= map_height, kInvalidArgument,
                 "lattice_rows must be in [2, map_height]");
  ARIADNE_ENSURE(lattice_spacing >= 0 && lattice_spacing <= 32767, kInvalidArgument,
                 "lattice_spacing must be in [0, 32767]");
  ARIADNE_ENSURE(
      lattice_spacing == 0 || (lattice_cols == SpacedLatticePoints(map_width, lattice_spacing) &&
                               lattice_rows == SpacedLatticePoints(map_height, lattice_spacing)),
      kInvalidArgument,
      "lattice_cols and lattice_rows must be (map side - 1) / lattice_spacing + 1 "
      "with lattice_spacing > 0");
  ARIADNE_ENSURE(k >= 1 && k <= 255, kInvalidArgument, "k must be in [1, 255]");
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 20, kInvalidArgument,
                 "max_nodes must be in [1, 2^20] (a spaced lattice has room for every point: "
                 "a larger lattice_spacing or a smaller map)");
  // The graph's nodes are lattice points and the start: a larger capacity
  // (say from a model file) would only size buffers that are never used.
  ARIADNE_ENSURE(int64_t{max_nodes} <= int64_t{lattice_cols} * lattice_rows + 1, kInvalidArgument,
                 "max_nodes must be at most lattice_cols * lattice_rows + 1 (every lattice "
                 "point and the start)");
  ARIADNE_ENSURE(utility_range >= 1 && utility_range <= 1024, kInvalidArgument,
                 "utility_range must be in [1, 1024]");
  ARIADNE_ENSURE(utility_update_range >= 0 && utility_update_range <= utility_range,
                 kInvalidArgument, "utility_update_range must be in [0, utility_range]");
  // Distances in cells: 65536 is beyond any map's diagonal (sides <= 32767).
  ARIADNE_ENSURE(utility_update_radius >= 0 && utility_update_radius <= 65536, kInvalidArgument,
                 "utility_update_radius must be in [0, 65536]");
  ARIADNE_ENSURE(utility_zero_threshold >= 0 && utility_zero_threshold <= 65536,
                 kInvalidArgument, "utility_zero_threshold must be in [0, 65536]");
  ARIADNE_ENSURE(utility_rule == UtilityRule::kPublished || utility_rule == UtilityRule::kExact,
                 kInvalidArgument, "utility_rule is not a known rule");
  // Written so that NaN fails too; an infinite scale would zero every feature.
  ARIADNE_ENSURE(coord_scale > 0.0f && coord_scale <= 1e9f, kInvalidArgument,
                 "coord_scale must be in (0, 1e9]");
  ARIADNE_ENSURE(utility_scale > 0.0f && utility_scale <= 1e9f, kInvalidArgument,
                 "utility_scale must be in (0, 1e9]");
  ARIADNE_RETURN_IF_ERROR(ValidatePolicyWindow());
  return Status::Ok();
}

Status ObservationConfig::ValidatePolicyWindow() const {
  if (policy_window == 0) {
    ARIADNE_ENSURE(key_cluster_cells == 0 && max_policy_nodes == 0, kInvalidArgument,
                   "key_cluster_cells and max_policy_nodes must be 0 without a policy_window");
    return Status::Ok();
  }
  ARIADNE_ENSURE(policy_window > 0 && policy_window <= 32767, kInvalidArgument,
                 "policy_window must be in [0, 32767]");
  ARIADNE_ENSURE(lattice_spacing > 0, kInvalidArgument,
                 "policy_window > 0 needs lattice_spacing > 0 (a lattice that does not move "
                 "as the map grows)");
  ARIADNE_ENSURE(robot_relative_coords, kInvalidArgument,
                 "policy_window > 0 needs robot_relative_coords (the window moves with the robot)");
  ARIADNE_ENSURE(key_cluster_cells >= lattice_spacing && key_cluster_cells <= 32767,
                 kInvalidArgument, "key_cluster_cells must be in [lattice_spacing, 32767]");
  ARIADNE_ENSURE(int64_t{max_policy_nodes} > WindowNodeBound() && max_policy_nodes <= 1 << 20,
                 kInvalidArgument,
                 "max_policy_nodes must exceed WindowNodeBound() (every node the window can "
                 "hold) and be at most 2^20");
  return Status::Ok();
}

int64_t ObservationConfig::WindowNodeBound() const {
  if (policy_window <= 0 || lattice_spacing <= 0) return 0;
  const int64_t side = 2 * int64_t{policy_window} / lattice_spacing + 1;
  return side * side + 1 + (k - 1);
}

Status ObservationConfig::ForMapOfSize(int width, int height, ObservationConfig* out) const {
  if (width == map_width && height == map_height) {
    *out = *this;
    return Status::Ok();
  }
  ARIADNE_ENSURE(lattice_spacing > 0, kInvalidArgument,
                 "the setting's lattice_spacing is 0 (the published lattice, stretched over its "
                 "map_width x map_height): it takes no map of another size");
  const ObservationConfig sized = WithSpacedLattice(width, height, lattice_spacing);
  ARIADNE_RETURN_IF_ERROR(sized.Validate());
  *out = sized;
  return Status::Ok();
}

ObservationConfig ObservationConfig::WithSpacedLattice(int width, int height, int spacing) const {
  ObservationConfig c = *this;
  c.map_width = width;
  c.map_height = height;
  c.lattice_spacing = spacing;
  if (width >= 1 && height >= 1 && spacing >= 1) {
    c.lattice_cols = SpacedLatticePoints(width, spacing);
    c.lattice_rows = SpacedLatticePoints(height, spacing);
    // Not clamped: a lattice past Validate()'s limit is refused there, by
    // name, and not cut to a capacity that a growing map would overrun.
    c.max_nodes = int(std::min<int64_t>(int64_t{c.lattice_cols} * c.lattice_rows + 1, INT32_MAX));
  }
  return c;
}

}  // namespace ariadne
