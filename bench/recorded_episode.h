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

}  // namespace ariadne

#endif  // ARIADNE_BENCH_RECORDED_EPISODE_H_
