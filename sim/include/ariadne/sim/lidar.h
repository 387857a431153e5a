// The published 2-D lidar (../shared/docs/reference-setting.md, "Belief"): rays every
// `angle_step_deg` from angle 0 up to 2 pi, each a 4-connected Bresenham walk
// from the rounded robot position to the rounded end point, copying ground
// truth cells into the belief. Quirk kept: a ray passes through up to
// `max_wall_cells` consecutive occupied cells (it marks them) and stops without
// marking at the next one, at the first free cell behind them, at the end
// point (never marked), or at the map border.
#ifndef ARIADNE_SIM_LIDAR_H_
#define ARIADNE_SIM_LIDAR_H_

#include <cstdint>

#include "ariadne/geometry.h"
#include "ariadne/sim/ground_truth.h"

namespace ariadne::sim {

struct LidarConfig {
  int range = 80;              // d_s, cells.
  double angle_step_deg = 0.5;
  int max_wall_cells = 9;
};

struct ScanResult {
  Window changed;         // Cells whose belief value changed (empty if none).
  int newly_free = 0;     // Cells that became kCellFree.
  int newly_occupied = 0; // Cells that became kCellOccupied.
};

// `belief` has the ground truth's size and the published encoding.
ScanResult ApplyLidarScan(const GroundTruth& truth, Point position, const LidarConfig& config,
                          uint8_t* belief);

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_LIDAR_H_
