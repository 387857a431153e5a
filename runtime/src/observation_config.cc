#include "ariadne/observation_config.h"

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
  ARIADNE_ENSURE(k >= 1 && k <= 255, kInvalidArgument, "k must be in [1, 255]");
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 20, kInvalidArgument,
                 "max_nodes must be in [1, 2^20]");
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
  return Status::Ok();
}

}  // namespace ariadne
