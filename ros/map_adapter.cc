#include "ros/map_adapter.h"

#include <algorithm>
#include <cmath>

#include "ariadne/cell_values.h"
#include "ariadne/checked_size.h"

namespace ariadne::ros {
namespace {

// Grid cells [*begin, *end) that window cells [start, start + size) metres
// cover along one axis, clipped to the grid's `count` cells. A window edge
// within kEdge grid cells of a grid edge counts as on it, so that it does not
// take the neighbour's cell: the message's resolution is a float32 (0.1 m
// arrives as 0.10000000149), which moves the 640th edge by 1e-5 cells.
void Cover(double start, double size, double origin, double resolution, int count, int* begin,
           int* end, int* full) {
  constexpr double kEdge = 1e-4;
  const double first = std::floor((start - origin) / resolution + kEdge);
  const double last = std::ceil((start + size - origin) / resolution - kEdge);
  *full = int(std::max(1.0, last - first));
  *begin = int(std::clamp(first, 0.0, double(count)));
  *end = int(std::clamp(last, 0.0, double(count)));
}

bool Known(int8_t v) { return v >= 0 && v <= 100; }

}  // namespace

Status MapAdapter::Init(const MapAdapterConfig& config) {
  ARIADNE_ENSURE(config.sensor_range_m > 0.0 && config.sensor_range_m <= 1e4, kInvalidArgument,
                 "sensor range must be in (0, 10000] metres");
  ARIADNE_ENSURE(config.model_sensor_range >= 1 && config.model_sensor_range <= 32767,
                 kInvalidArgument, "model sensor range must be in [1, 32767] cells");
  ARIADNE_ENSURE(config.window_width >= 2 && config.window_width <= 32767 &&
                     config.window_height >= 2 && config.window_height <= 32767,
                 kInvalidArgument, "window sides must be in [2, 32767] cells");
  ARIADNE_ENSURE(config.occupied_threshold >= 1 && config.occupied_threshold <= 100,
                 kInvalidArgument, "occupied threshold must be in [1, 100]");
  ARIADNE_ENSURE(config.align_cells >= 1 &&
                     config.align_cells <= std::min(config.window_width, config.window_height),
                 kInvalidArgument, "window alignment must be in [1, window side] cells");
  config_ = config;
  cell_size_ = config.sensor_range_m / config.model_sensor_range;
  cells_.assign(size_t(config.window_width) * config.window_height, kCellUnknown);
  col_begin_.assign(size_t(config.window_width), 0);
  col_end_.assign(size_t(config.window_width), 0);
  col_full_.assign(size_t(config.window_width), 0);
  Reset();
  return Status::Ok();
}

void MapAdapter::Reset() {
  placed_ = outgrown_ = false;
  std::fill(cells_.begin(), cells_.end(), kCellUnknown);
}

Status MapAdapter::Update(const OccupancyGridView& grid, Window* changed) {
  ARIADNE_ENSURE(!cells_.empty(), kFailedPrecondition, "MapAdapter used before Init()");
  ARIADNE_ENSURE(changed != nullptr, kInvalidArgument, "changed must not be null");
  *changed = Window::Empty();
  ARIADNE_ENSURE(grid.data != nullptr && grid.width > 0 && grid.height > 0, kInvalidArgument,
                 "map is empty");
  // 2^20 x 2^20 cells wrap around a 32-bit size_t: the product is checked.
  size_t cells = 0;
  ARIADNE_ENSURE(grid.width <= 1 << 20 && grid.height <= 1 << 20 &&
                     CheckedMul(grid.width, grid.height, &cells) && grid.size == cells,
                 kInvalidArgument, "map data size differs from width x height");
  ARIADNE_ENSURE(std::isfinite(grid.resolution) && grid.resolution > 0.0, kInvalidArgument,
                 "map resolution must be a positive number");
  ARIADNE_ENSURE(std::isfinite(grid.origin_x) && std::isfinite(grid.origin_y) &&
                     std::isfinite(grid.origin_yaw),
                 kInvalidArgument, "map origin is not finite");
  ARIADNE_ENSURE(std::abs(grid.origin_yaw) < 1e-6, kInvalidArgument,
                 "map origin is rotated; only axis-aligned maps are supported");

  // The known area, in grid cells.
  int kx0 = grid.width, ky0 = grid.height, kx1 = -1, ky1 = -1;
  for (int y = 0; y < grid.height; ++y) {
    const int8_t* row = grid.data + size_t(y) * grid.width;
    for (int x = 0; x < grid.width; ++x) {
      if (!Known(row[x])) continue;
      kx0 = std::min(kx0, x), kx1 = std::max(kx1, x);
      ky0 = std::min(ky0, y), ky1 = std::max(ky1, y);
    }
  }
  ARIADNE_ENSURE(kx1 >= 0, kFailedPrecondition, "map has no known cell yet");
  const double r = grid.resolution;
  const double known_x0 = grid.origin_x + kx0 * r, known_x1 = grid.origin_x + (kx1 + 1) * r;
  const double known_y0 = grid.origin_y + ky0 * r, known_y1 = grid.origin_y + (ky1 + 1) * r;
  const double width_m = config_.window_width * cell_size_;
  const double height_m = config_.window_height * cell_size_;
  const double slack = 1e-4 * cell_size_;  // As kEdge: float32 resolutions.
  if (!placed_) {
    // Along an axis the whole grid fits, the window centres the grid (a map
    // of the model's size at its scale then maps cell for cell); along one it
    // does not, the known area.
    const double grid_w = grid.width * r, grid_h = grid.height * r;
    window_x_ = grid_w <= width_m + slack ? grid.origin_x + 0.5 * (grid_w - width_m)
                                          : 0.5 * (known_x0 + known_x1 - width_m);
    window_y_ = grid_h <= height_m + slack ? grid.origin_y + 0.5 * (grid_h - height_m)
                                           : 0.5 * (known_y0 + known_y1 - height_m);
    // The grid's corner down to a multiple of the alignment in the window: a
    // grid that fits keeps fitting, as it only moves towards the window's
    // corner. The tolerance keeps a float32 resolution's offset of a
    // millionth of a cell where it is.
    if (config_.align_cells > 1) {
      const double step = config_.align_cells * cell_size_;
      window_x_ = grid.origin_x - std::floor((grid.origin_x - window_x_) / step + 1e-3) * step;
      window_y_ = grid.origin_y - std::floor((grid.origin_y - window_y_) / step + 1e-3) * step;
    }
    placed_ = true;
  }
  if (known_x0 < window_x_ - slack || known_x1 > window_x_ + width_m + slack ||
      known_y0 < window_y_ - slack || known_y1 > window_y_ + height_m + slack) {
    outgrown_ = true;
  }

  for (int i = 0; i < config_.window_width; ++i) {
    Cover(window_x_ + i * cell_size_, cell_size_, grid.origin_x, r, grid.width, &col_begin_[i],
          &col_end_[i], &col_full_[i]);
  }
  const int threshold = config_.occupied_threshold;
  for (int j = 0; j < config_.window_height; ++j) {
    int row_begin, row_end, row_full;
    Cover(window_y_ + j * cell_size_, cell_size_, grid.origin_y, r, grid.height, &row_begin,
          &row_end, &row_full);
    uint8_t* out = cells_.data() + size_t(j) * config_.window_width;
    for (int i = 0; i < config_.window_width; ++i) {
      int free = 0;
      bool occupied = false;
      for (int y = row_begin; y < row_end && !occupied; ++y) {
        const int8_t* row = grid.data + size_t(y) * grid.width;
        for (int x = col_begin_[i]; x < col_end_[i]; ++x) {
          if (!Known(row[x])) continue;
          if (row[x] >= threshold) {
            occupied = true;
            break;
          }
          ++free;
        }
      }
      // Grid cells outside the grid count as unknown.
      const int covered = row_full * col_full_[i];
      const uint8_t v = occupied ? kCellOccupied : 2 * free >= covered ? kCellFree : kCellUnknown;
      if (v != out[i]) {
        out[i] = v;
        changed->Include({i, j});
      }
    }
  }
  return outgrown_ ? Status(StatusCode::kOutOfRange,
                            "known area outgrew the window; it holds the part that fits")
                   : Status::Ok();
}

GridView MapAdapter::view() const {
  return {cells_.data(), config_.window_width, config_.window_height, config_.window_width,
          CellEncoding::kPublished};
}

bool MapAdapter::ToCell(double x, double y, Point* cell) const {
  if (!placed_ || !std::isfinite(x) || !std::isfinite(y)) return false;
  const double i = std::floor((x - window_x_) / cell_size_);
  const double j = std::floor((y - window_y_) / cell_size_);
  if (i < 0 || j < 0 || i >= config_.window_width || j >= config_.window_height) return false;
  *cell = {int(i), int(j)};
  return true;
}

void MapAdapter::ToMetres(Point cell, double* x, double* y) const {
  *x = window_x_ + (cell.x + 0.5) * cell_size_;
  *y = window_y_ + (cell.y + 0.5) * cell_size_;
}

}  // namespace ariadne::ros
