// A read-only view of the caller's occupancy grid, so that a robot does not copy
// its map to plan. The view does not own the cells; they must stay valid and
// unchanged for the duration of each call that takes the view.
#ifndef ARIADNE_GRID_VIEW_H_
#define ARIADNE_GRID_VIEW_H_

#include <array>
#include <cstddef>
#include <cstdint>

#include "ariadne/cell_values.h"

namespace ariadne {

enum class CellEncoding : uint8_t {
  // The published encoding (cell_values.h): 255 free, 127 unknown, anything
  // else occupied (the published maps only ever hold 1).
  kPublished = 0,
  // ROS nav_msgs/OccupancyGrid bytes: -1 unknown, 0..100 occupancy probability.
  // A value at or above `occupied_threshold` is occupied, below it free; any
  // other value (negative or above 100) is unknown.
  kRosOccupancy = 1,
};

struct GridView {
  const uint8_t* cells = nullptr;  // Row-major; cell (x, y) at cells[y * stride + x].
  int width = 0;                   // Cells per row.
  int height = 0;                  // Rows.
  int stride = 0;                  // Bytes between the starts of two rows (>= width).
  CellEncoding encoding = CellEncoding::kPublished;
  int occupied_threshold = 65;     // kRosOccupancy only, in [1, 100].
};

// Maps every possible byte of a view to a cell value of cell_values.h.
class CellClassifier {
 public:
  // `view`'s encoding and threshold; call IsValid() first when they are untrusted.
  explicit CellClassifier(const GridView& view);

  uint8_t operator()(uint8_t raw) const { return table_[raw]; }

 private:
  std::array<uint8_t, 256> table_{};
};

}  // namespace ariadne

#endif  // ARIADNE_GRID_VIEW_H_
