#include "ariadne/sim/lidar.h"

#include <cmath>
#include <cstdlib>

#include "ariadne/planning/line_walk.h"

namespace ariadne::sim {
namespace {

// One ray of the published sensor (sensor.py, collision_check): it passes
// free cells and up to max_wall_cells wall cells, and stops at the first
// free cell after a wall or at `to`.
void CastRay(const GroundTruth& truth, Point from, Point to, int max_wall_cells, uint8_t* belief,
             ScanResult* result) {
  int wall_cells = 0;
  planning::WalkLine(from, to, truth.width, truth.height, [&](int x, int y) {
    const uint8_t value = truth.at(x, y);
    if (value == kCellOccupied) {
      if (++wall_cells > max_wall_cells) return false;
    } else if (wall_cells > 0) {
      return false;
    }
    if (x == to.x && y == to.y) return false;
    uint8_t& cell = belief[size_t(y) * truth.width + x];
    if (cell != value) {
      result->newly_free += value == kCellFree;
      result->newly_occupied += value == kCellOccupied;
      result->changed.Include({x, y});
      cell = value;
    }
    return true;
  });
}

}  // namespace

ScanResult ApplyLidarScan(const GroundTruth& truth, Point position, const LidarConfig& config,
                          uint8_t* belief) {
  ScanResult result;
  // Same arithmetic as the published loop, so the rounded end points agree:
  // the angle accumulates in double and stops just below 2 pi.
  const double increment = config.angle_step_deg / 180 * M_PI;
  for (double angle = 0; angle < 2 * M_PI; angle += increment) {
    const Point end = {int(std::nearbyint(position.x + std::cos(angle) * config.range)),
                       int(std::nearbyint(position.y + std::sin(angle) * config.range))};
    CastRay(truth, position, end, config.max_wall_cells, belief, &result);
  }
  return result;
}

}  // namespace ariadne::sim
