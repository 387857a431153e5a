#include "ariadne/sim/ground_truth.h"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "ariadne/checked_size.h"

namespace ariadne::sim {
namespace {

bool Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

}  // namespace

bool MakeGroundTruth(int width, int height, std::vector<uint8_t> cells, Point start,
                     std::string name, GroundTruth* out, std::string* error) {
  if (width <= 0 || height <= 0) {
    return Fail(error, name + ": map size " + std::to_string(width) + "x" + std::to_string(height) +
                           " is not positive");
  }
  size_t expected = 0;
  if (!CheckedMul(width, height, &expected) || cells.size() != expected) {
    return Fail(error, name + ": " + std::to_string(cells.size()) + " cells for a " +
                           std::to_string(width) + "x" + std::to_string(height) + " map");
  }
  int free_cells = 0;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] == kCellFree) {
      ++free_cells;
    } else if (cells[i] != kCellOccupied) {
      // A ground truth is binary; an unknown cell here would leak into the belief.
      return Fail(error, name + ": cell (" + std::to_string(i % size_t(width)) + ", " +
                             std::to_string(i / size_t(width)) + ") has value " +
                             std::to_string(cells[i]) + ", neither free nor occupied");
    }
  }
  const std::string start_text =
      "start (" + std::to_string(start.x) + ", " + std::to_string(start.y) + ")";
  if (!Window::Full(width, height).Contains(start)) {
    return Fail(error, name + ": " + start_text + " is outside the map");
  }
  if (cells[size_t(start.y) * size_t(width) + size_t(start.x)] != kCellFree) {
    return Fail(error, name + ": " + start_text + " is not in free space");
  }
  out->width = width;
  out->height = height;
  out->cells = std::move(cells);
  out->start = start;
  out->free_cells = free_cells;
  out->name = std::move(name);
  return true;
}

}  // namespace ariadne::sim
