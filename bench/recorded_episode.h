// A nearest-frontier exploration episode recorded once per process, replayed
// by the benchmarks: the map and the robot position after every step.
#ifndef ARIADNE_BENCH_RECORDED_EPISODE_H_
#define ARIADNE_BENCH_RECORDED_EPISODE_H_

#include <vector>

#include "ariadne/geometry.h"
#include "ariadne/sim/ground_truth.h"

namespace ariadne {

struct RecordedEpisode {
  sim::GroundTruth truth;
  std::vector<Point> positions;  // Robot positions after each step.
};

// map 0: img_10000, map 1: img_10030 of ../shared/maps/dungeon-dev when
// present, else generated complex maps (seeds 11 and 12). Empty positions if
// the episode could not be run.
const RecordedEpisode& Recorded(int map);

// A generated complex floor of `area` times the paper's (sides 640 and 480
// times its square root: 1, 4, 16 or 64), seed 1, with a viewpoint every
// sim::kLargeMapLatticeSpacing cells (the scale-free model's, at 1 too), and
// the first `max_decisions` decisions of a nearest-frontier exploration of it.
const RecordedEpisode& RecordedFloor(int area, int max_decisions);

}  // namespace ariadne

#endif  // ARIADNE_BENCH_RECORDED_EPISODE_H_
