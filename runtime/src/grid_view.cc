#include "ariadne/grid_view.h"

namespace ariadne {

CellClassifier::CellClassifier(const GridView& view) {
  for (int raw = 0; raw < 256; ++raw) {
    uint8_t value = kCellOccupied;
    if (view.encoding == CellEncoding::kPublished) {
      if (raw == kCellFree) value = kCellFree;
      if (raw == kCellUnknown) value = kCellUnknown;
    } else {
      const int occupancy = static_cast<int8_t>(raw);
      if (occupancy < 0 || occupancy > 100) {
        value = kCellUnknown;
      } else if (occupancy < view.occupied_threshold) {
        value = kCellFree;
      }
    }
    table_[raw] = value;
  }
}

}  // namespace ariadne
