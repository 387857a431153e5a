// Cheapest insertion into an open path that starts at a fixed first point,
// shared by TARE Local's viewpoint tour and TARE's subspace tour.
#ifndef ARIADNE_BASELINES_SRC_OPEN_PATH_H_
#define ARIADNE_BASELINES_SRC_OPEN_PATH_H_

#include <cstdint>

namespace ariadne::baselines {

// Inserts point `j` into path[0..*length) where it lengthens the path least
// under `dist(a, b)`: between two of its points or after the last (path[0]
// stays first); ties keep the earliest place. path has room for one more.
template <typename Dist>
void InsertCheapest(int32_t* path, int* length, int32_t j, const Dist& dist) {
  int at = *length;  // Insert before path[at]; *length appends.
  double best = dist(path[*length - 1], j);
  for (int p = 1; p < *length; ++p) {
    const double cost = dist(path[p - 1], j) + dist(j, path[p]) - dist(path[p - 1], path[p]);
    if (cost < best) {
      best = cost;
      at = p;
    }
  }
  for (int p = *length; p > at; --p) path[p] = path[p - 1];
  path[at] = j;
  ++*length;
}

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_SRC_OPEN_PATH_H_
