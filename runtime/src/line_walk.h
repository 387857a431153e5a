// The line test of the published code (reference-setting.md, "Viewpoint
// graph"): a 4-connected Bresenham walk that steps in x or in y, never both.
// Private to the runtime.
#ifndef ARIADNE_SRC_LINE_WALK_H_
#define ARIADNE_SRC_LINE_WALK_H_

#include <cstdlib>

#include "ariadne/cell_values.h"
#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"

namespace ariadne::internal {

// True when the walk from `a` to `b` meets an occupied or unknown cell before
// reaching `b` (whose own cell is not checked; `a`'s is). A walk that leaves
// the map stops there without a collision, as in the published code.
inline bool LineBlocked(const GridView& grid, const CellClassifier& classify, Point a, Point b) {
  int x = a.x;
  int y = a.y;
  int dx = std::abs(b.x - a.x);
  int dy = std::abs(b.y - a.y);
  int error = dx - dy;
  const int x_inc = b.x > a.x ? 1 : -1;
  const int y_inc = b.y > a.y ? 1 : -1;
  dx *= 2;
  dy *= 2;
  while (x >= 0 && x < grid.width && y >= 0 && y < grid.height) {
    if (x == b.x && y == b.y) return false;
    if (classify(grid.cells[size_t(y) * grid.stride + x]) != kCellFree) return true;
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

}  // namespace ariadne::internal

#endif  // ARIADNE_SRC_LINE_WALK_H_
