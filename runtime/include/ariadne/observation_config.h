// Settings of the observation the policy sees. The defaults are the published
// setting (../shared/docs/reference-setting.md, "Frontiers", "Viewpoint graph", "Utility and
// features"); a model file records the values it was trained with.
#ifndef ARIADNE_OBSERVATION_CONFIG_H_
#define ARIADNE_OBSERVATION_CONFIG_H_

#include <cstdint>

#include "ariadne/status.h"

namespace ariadne {

enum class UtilityRule : uint8_t {
  // The published update rule, quirks included: only nodes within
  // `utility_update_radius` of the robot are updated, a node whose utility
  // reached 0 is never updated again, an updated node drops the frontiers that
  // disappeared this step and adds the new ones within `utility_update_range`
  // and sight, and an updated utility of `utility_zero_threshold` or less
  // becomes 0. A visited node has utility 0 for good.
  kPublished = 0,
  // Every node's utility is the number of frontiers it observes now (within
  // `utility_range` and sight); visited nodes included. No history.
  kExact = 1,
};

struct ObservationConfig {
  int map_width = 640;   // Cells; the caller's grid must have exactly this size.
  int map_height = 480;

  // Frontiers: a cell of the belief min-pooled by `frontier_downsample` is a
  // frontier when it is free and has between `frontier_min_unknown` and
  // `frontier_max_unknown` unknown cells among its 8 neighbours.
  int frontier_downsample = 4;
  int frontier_min_unknown = 2;
  int frontier_max_unknown = 7;

  // Candidate viewpoints: a lattice of round(linspace(0, size - 1, n)) points,
  // or one every lattice_spacing cells (below).
  int lattice_cols = 30;
  int lattice_rows = 30;
  // Edges: each node links to those of its `k` nearest nodes (itself first)
  // that it sees along a clear line.
  int k = 20;
  // Capacity of the graph: the start plus every lattice point by default.
  int max_nodes = 901;

  // Utility: frontiers within `utility_range` (strictly) and in sight.
  int utility_range = 70;
  UtilityRule utility_rule = UtilityRule::kPublished;
  // kPublished only (see UtilityRule).
  int utility_update_radius = 160;
  int utility_update_range = 70;
  int utility_zero_threshold = 2;

  // Node features: (x / coord_scale, y / coord_scale, utility / utility_scale, guidepost),
  // x and y relative to the robot with robot_relative_coords.
  float coord_scale = 640.0f;
  float utility_scale = 50.0f;

  // 0: the published lattice above. > 0: a viewpoint at every x and y that is
  // a multiple of lattice_spacing (from cell 0), so that a larger map keeps
  // every point a smaller one had, at the same distance apart; lattice_cols
  // and lattice_rows must then be SpacedLatticePoints() of the map's sides
  // (WithSpacedLattice() sets them).
  int lattice_spacing = 0;
  // false: node coordinates from the map's corner (published). true: from the
  // robot's position, so that the same surroundings give the same features
  // wherever they are in the map (the scale-free setting, with a spacing).
  bool robot_relative_coords = false;

  // The policy's bounded input (planning/key_node_graph.h). 0: the policy
  // sees every node (published). > 0: it sees every node within a square of
  // half side policy_window cells around the robot, and outside it one key
  // node per key_cluster_cells square of the map holding nodes with utility,
  // linked to the square around the robot along its shortest path by path
  // nodes key_cluster_cells of path apart; max_policy_nodes bounds them all.
  // Needs a spaced lattice and robot-relative coordinates.
  int policy_window = 0;
  int key_cluster_cells = 0;
  int max_policy_nodes = 0;

  // Whether this setting needs schema_version 2 of the model file (model.h).
  bool UsesScaleFreeFields() const {
    return lattice_spacing > 0 || robot_relative_coords || policy_window > 0;
  }
  // The most nodes the policy sees: max_policy_nodes with a policy window,
  // else max_nodes.
  int PolicyNodeCapacity() const { return policy_window > 0 ? max_policy_nodes : max_nodes; }
  // The most nodes of the square around the robot a policy window can hold:
  // its lattice points, the start, and the robot's k - 1 neighbours outside it.
  int64_t WindowNodeBound() const;

  // The points of a spaced lattice along a side of `side` cells: 0, spacing,
  // 2 spacing, ... up to side - 1.
  static int SpacedLatticePoints(int side, int spacing) { return (side - 1) / spacing + 1; }
  // This setting for a map of width x height cells with a viewpoint every
  // `spacing` cells, and room for every one of them and the start.
  ObservationConfig WithSpacedLattice(int width, int height, int spacing) const;

  // Checks ranges and consistency; the message names the offending field.
  Status Validate() const;

  // This setting on a map of width x height cells: itself for its own size;
  // with a spaced lattice, WithSpacedLattice() of that size (the points
  // stay where they were); without one (the published lattice, stretched
  // over the map) kInvalidArgument naming the sizes.
  Status ForMapOfSize(int width, int height, ObservationConfig* out) const;

  // The policy window's fields alone (part of Validate()).
  Status ValidatePolicyWindow() const;

  friend bool operator==(const ObservationConfig&, const ObservationConfig&) = default;
};

}  // namespace ariadne

#endif  // ARIADNE_OBSERVATION_CONFIG_H_
