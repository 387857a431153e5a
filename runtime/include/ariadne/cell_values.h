// The one definition of occupancy cell values (../shared/docs/reference-setting.md, "Belief").
//
// The belief the published code keeps, and the value every internal grid of the
// runtime stores, use these three values. They are ordered so that the minimum
// of a block is its most pessimistic class: occupied < unknown < free, which is
// what the 4x down-sampling for frontiers relies on.
#ifndef ARIADNE_CELL_VALUES_H_
#define ARIADNE_CELL_VALUES_H_

#include <cstdint>

namespace ariadne {

inline constexpr uint8_t kCellOccupied = 1;
inline constexpr uint8_t kCellUnknown = 127;
inline constexpr uint8_t kCellFree = 255;

static_assert(kCellOccupied < kCellUnknown && kCellUnknown < kCellFree,
              "min-pooling needs occupied < unknown < free");

}  // namespace ariadne

#endif  // ARIADNE_CELL_VALUES_H_
