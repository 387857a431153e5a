#include "trainer/privileged_features.h"

#include <algorithm>
#include <cstdint>

#include "ariadne/cell_values.h"

namespace ariadne::trainer {

void AppendPrivilegedFeatures(const sim::Episode& episode, std::vector<float>* out) {
  const sim::GroundTruth& truth = episode.truth();
  const GridView belief = episode.belief();
  const int w = truth.width, h = truth.height;
  // Summed-area table of "free in truth, unknown in the belief"; one per
  // thread, kept between calls (collection runs in worker threads).
  thread_local std::vector<int32_t> sums;
  sums.assign(size_t(w + 1) * (h + 1), 0);
  const auto at = [&](int x, int y) -> int32_t& { return sums[size_t(y) * (w + 1) + x]; };
  for (int y = 0; y < h; ++y) {
    int32_t row = 0;
    for (int x = 0; x < w; ++x) {
      row += truth.at(x, y) == kCellFree && belief.cells[size_t(y) * belief.stride + x] == kCellUnknown;
      at(x + 1, y + 1) = at(x + 1, y) + row;
    }
  }
  const float left = float(at(w, h)) / 10000.0f;
  const ObservationBuilder& obs = episode.observation();
  const int r = obs.config().utility_range;
  for (const Point p : obs.node_coords()) {
    const int x0 = std::max(0, p.x - r), x1 = std::min(w, p.x + r + 1);
    const int y0 = std::max(0, p.y - r), y1 = std::min(h, p.y + r + 1);
    const int32_t near = at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
    out->push_back(float(near) / 1000.0f);
    out->push_back(left);
  }
}

}  // namespace ariadne::trainer
