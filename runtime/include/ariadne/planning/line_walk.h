// The line walk of the published code (../shared/docs/reference-setting.md,
// "Viewpoint graph"; the sensor's collision_check): a 4-connected Bresenham
// walk that steps in x or in y, never both. One walk for the observation's
// line test and the simulator's lidar rays, so the two cannot drift apart.
//
// For the planners and the simulator built with the runtime, not for robots:
// the robot's surface is the headers directly in ariadne/.
#ifndef ARIADNE_PLANNING_LINE_WALK_H_
#define ARIADNE_PLANNING_LINE_WALK_H_

#include <cstdlib>

#include "ariadne/cell_values.h"
#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"

namespace ariadne::planning {

// Calls visit(x, y) on each cell of the walk from `a` towards `b`, `a`'s
// first and `b`'s last, while the cells lie inside width x height, until
// visit returns false. Returns true when visit stopped the walk, false when
// it reached past `b`'s cell or left the map.
template <typename Visit>
inline bool WalkLine(Point a, Point b, int width, int height, Visit&& visit) {
  int x = a.x;
  int y = a.y;
  int dx = std::abs(b.x - a.x);
  int dy = std::abs(b.y - a.y);
  int error = dx - dy;
  const int x_inc = b.x > a.x ? 1 : -1;
  const int y_inc = b.y > a.y ? 1 : -1;
  dx *= 2;
  dy *= 2;
  while (x >= 0 && x < width && y >= 0 && y < height) {
    if (!visit(x, y)) return true;
    if (error > 0) {
      x += x_inc;
      error -= dy;
    } else {
      y += y_inc;
      error += dx;
    }
  }
  return false;
}

// True when the walk from `a` to `b` meets an occupied or unknown cell before
// reaching `b` (whose own cell is not checked; `a`'s is). A walk that leaves
// the map stops there without a collision, as in the published code.
inline bool LineBlocked(const GridView& grid, const CellClassifier& classify, Point a, Point b) {
  bool blocked = false;
  WalkLine(a, b, grid.width, grid.height, [&](int x, int y) {
    if (x == b.x && y == b.y) return false;
    blocked = classify(grid.cells[size_t(y) * grid.stride + x]) != kCellFree;
    return !blocked;
  });
  return blocked;
}

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_LINE_WALK_H_
