// Observation building along a recorded exploration episode: the incremental
// update per step (the median over the episode's steps),
// the full rebuild beside it, and the lidar scan.
//
// The episode is the nearest-frontier run on a real DungeonMaps validation map
// when ../shared is present, else on a generated complex map (seed 11). The
// per-step times are collected over all iterations; the counters report their
// median, 99th percentile, mean and maximum in microseconds, and "Time" is one
// whole episode's updates.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "ariadne/observation_builder.h"
#include "ariadne/sim/lidar.h"
#include "bench/recorded_episode.h"

namespace ariadne {
namespace {

void Report(benchmark::State& state, std::vector<double> step_us, const RecordedEpisode& r) {
  if (step_us.empty()) return;
  std::sort(step_us.begin(), step_us.end());
  state.counters["median_us"] = step_us[step_us.size() / 2];
  state.counters["p99_us"] = step_us[std::min(step_us.size() - 1, step_us.size() * 99 / 100)];
  state.counters["max_us"] = step_us.back();
  double sum = 0.0;
  for (const double t : step_us) sum += t;
  state.counters["mean_us"] = sum / double(step_us.size());
  state.counters["steps"] = double(r.positions.size());
  state.SetLabel(r.truth.name);
}

void RunUpdates(benchmark::State& state, UpdateMode mode) {
  const RecordedEpisode& r = Recorded(int(state.range(0)));
  if (r.positions.empty()) {
    state.SkipWithError("could not record an episode");
    return;
  }
  ObservationBuilder builder;
  if (!builder.Init(ObservationConfig{}).ok()) {
    state.SkipWithError("Init failed");
    return;
  }
  const sim::LidarConfig lidar;
  std::vector<uint8_t> belief(r.truth.cells.size());
  const GridView view{belief.data(), r.truth.width, r.truth.height, r.truth.width};
  std::vector<double> step_us;
  for (auto _ : state) {
    std::fill(belief.begin(), belief.end(), kCellUnknown);
    sim::ApplyLidarScan(r.truth, r.truth.start, lidar, belief.data());
    if (!builder.Reset(view, r.truth.start).ok()) {
      state.SkipWithError("Reset failed");
      return;
    }
    double total = 0.0;
    for (const Point p : r.positions) {
      const sim::ScanResult scan = sim::ApplyLidarScan(r.truth, p, lidar, belief.data());
      const auto start = std::chrono::steady_clock::now();
      const Status s = builder.Step(view, p, scan.changed, mode);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!s.ok()) {
        state.SkipWithError(s.message());
        return;
      }
      total += seconds;
      step_us.push_back(seconds * 1e6);
    }
    state.SetIterationTime(total);
  }
  state.counters["nodes"] = builder.node_count();
  Report(state, std::move(step_us), r);
}

// Manual time: the updates of one whole episode; the counters give per step.
void BM_ObservationUpdate(benchmark::State& state) { RunUpdates(state, UpdateMode::kIncremental); }
// Same episode, everything recomputed every step: the reference path.
void BM_ObservationFullRebuild(benchmark::State& state) {
  RunUpdates(state, UpdateMode::kFullRebuild);
}

// One lidar scan (720 rays, range 80) per step of the same episode.
void BM_LidarScan(benchmark::State& state) {
  const RecordedEpisode& r = Recorded(int(state.range(0)));
  if (r.positions.empty()) {
    state.SkipWithError("could not record an episode");
    return;
  }
  std::vector<uint8_t> belief(r.truth.cells.size(), kCellUnknown);
  size_t i = 0;
  for (auto _ : state) {
    if (i == r.positions.size()) {
      state.PauseTiming();
      std::fill(belief.begin(), belief.end(), kCellUnknown);
      i = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(
        sim::ApplyLidarScan(r.truth, r.positions[i++], sim::LidarConfig{}, belief.data()));
  }
  state.counters["rays/s"] = benchmark::Counter(720.0 * double(state.iterations()),
                                                benchmark::Counter::kIsRate);
}

BENCHMARK(BM_ObservationUpdate)
    ->Arg(0)  // img_10000 (or generated complex, seed 11), nearest-frontier episode
    ->Arg(1)  // img_10030 (or generated complex, seed 12)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ObservationFullRebuild)
    ->Arg(0)  // as above
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LidarScan)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ariadne


