// The true map of a simulated episode, in the published belief encoding.
#ifndef ARIADNE_SIM_GROUND_TRUTH_H_
#define ARIADNE_SIM_GROUND_TRUTH_H_

#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"

namespace ariadne::sim {

struct GroundTruth {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> cells;  // width * height, row-major: kCellFree or kCellOccupied.
  Point start;                 // A free cell.
  int free_cells = 0;          // Number of kCellFree cells.
  std::string name;            // File name or generator description, for reports.

  uint8_t at(int x, int y) const { return cells[size_t(y) * width + x]; }
  GridView view() const { return {cells.data(), width, height, width, CellEncoding::kPublished}; }
};

// Builds a ground truth from cells (kCellFree / kCellOccupied) and a start;
// returns false with a message when the start is outside the map or not free.
bool MakeGroundTruth(int width, int height, std::vector<uint8_t> cells, Point start,
                     std::string name, GroundTruth* out, std::string* error);

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_GROUND_TRUTH_H_
