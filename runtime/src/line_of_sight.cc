#include "ariadne/line_of_sight.h"

#include "ariadne/planning/line_walk.h"

namespace ariadne {

bool LineOfSightClear(const GridView& grid, Point a, Point b) {
  if (grid.cells == nullptr) return false;
  return !planning::LineBlocked(grid, CellClassifier(grid), a, b);
}

}  // namespace ariadne
