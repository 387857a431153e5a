#include "ariadne/line_of_sight.h"

#include "line_walk.h"

namespace ariadne {

bool LineOfSightClear(const GridView& grid, Point a, Point b) {
  if (grid.cells == nullptr) return false;
  return !internal::LineBlocked(grid, CellClassifier(grid), a, b);
}

}  // namespace ariadne
