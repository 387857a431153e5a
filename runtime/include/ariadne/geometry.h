// Integer map geometry shared by the runtime and the simulator. Coordinates are
// cells of the full-resolution map: x to the right (column), y down (row).
#ifndef ARIADNE_GEOMETRY_H_
#define ARIADNE_GEOMETRY_H_

#include <algorithm>
#include <cstdint>

namespace ariadne {

struct Point {
  int x = 0;
  int y = 0;
  friend bool operator==(const Point&, const Point&) = default;
};

inline int64_t SquaredDistance(Point a, Point b) {
  const int64_t dx = a.x - b.x;
  const int64_t dy = a.y - b.y;
  return dx * dx + dy * dy;
}

// An axis-aligned box of cells, both corners inclusive. Empty when x0 > x1 or y0 > y1.
struct Window {
  int x0 = 0;
  int y0 = 0;
  int x1 = -1;
  int y1 = -1;

  static Window Full(int width, int height) { return {0, 0, width - 1, height - 1}; }
  static Window Empty() { return {}; }
  bool empty() const { return x0 > x1 || y0 > y1; }
  bool Contains(Point p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
  void Include(Point p) {
    if (empty()) {
      *this = {p.x, p.y, p.x, p.y};
      return;
    }
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  bool Intersects(const Window& o) const {
    return !empty() && !o.empty() && x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1;
  }
  Window Clipped(int width, int height) const {
    return {std::max(x0, 0), std::max(y0, 0), std::min(x1, width - 1), std::min(y1, height - 1)};
  }
  friend bool operator==(const Window&, const Window&) = default;
};

}  // namespace ariadne

#endif  // ARIADNE_GEOMETRY_H_
