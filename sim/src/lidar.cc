#include "ariadne/sim/lidar.h"

#include <cmath>
#include <cstdlib>

namespace ariadne::sim {
namespace {

// One ray of the published sensor (sensor.py, collision_check).
void CastRay(const GroundTruth& truth, Point from, Point to, int max_wall_cells, uint8_t* belief,
             ScanResult* result) {
  int x = from.x;
  int y = from.y;
  int dx = std::abs(to.x - from.x);
  int dy = std::abs(to.y - from.y);
  int error = dx - dy;
  const int x_inc = to.x > from.x ? 1 : -1;
  const int y_inc = to.y > from.y ? 1 : -1;
  dx *= 2;
  dy *= 2;
  int wall_cells = 0;
  while (x >= 0 && x < truth.width && y >= 0 && y < truth.height) {
    const uint8_t value = truth.at(x, y);
    if (value == kCellOccupied) {
      if (++wall_cells > max_wall_cells) break;
    } else if (wall_cells > 0) {
      break;
    }
    if (x == to.x && y == to.y) break;
    uint8_t& cell = belief[size_t(y) * truth.width + x];
    if (cell != value) {
      result->newly_free += value == kCellFree;
      result->newly_occupied += value == kCellOccupied;
      result->changed.Include({x, y});
      cell = value;
    }
    if (error > 0) {
      x += x_inc;
      error -= dy;
    } else {
      y += y_inc;
      error += dx;
    }
  }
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
