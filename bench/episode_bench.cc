// Cloning an exploration episode (Episode::CopyFrom): what a trainer pays
// before rolling out a base planner from each candidate action of one state.
// The source is the recorded nearest-frontier episode (bench/recorded_episode.h)
// stopped half-way; the target was Reset on the same map, so the clone copies
// into buffers it already has (no allocation).
//
// "Time" is one clone; the counters give the bytes it copies (the builder's
// used arena, the belief and the trajectory) and the copy rate.
#include <benchmark/benchmark.h>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "bench/recorded_episode.h"

namespace ariadne {
namespace {

void BM_EpisodeClone(benchmark::State& state) {
  const RecordedEpisode& r = Recorded(int(state.range(0)));
  const sim::EpisodeConfig config;
  sim::Episode source;
  sim::Episode target;
  baselines::NearestFrontierPlanner nearest;
  if (r.positions.empty() || !source.Reset(r.truth, config).ok() ||
      !target.Reset(r.truth, config).ok() ||
      !nearest.Init(config.observation.max_nodes, config.observation.k).ok()) {
    state.SkipWithError("could not record or start the episode");
    return;
  }
  const sim::RunOptions half{.max_steps = int(r.positions.size() / 2)};
  if (!sim::RunEpisode(source, nearest, half).ok()) {
    state.SkipWithError("could not run the episode half-way");
    return;
  }
  for (auto _ : state) {
    if (!target.CopyFrom(source).ok()) {
      state.SkipWithError("CopyFrom failed");
      return;
    }
    benchmark::DoNotOptimize(target.observation().node_count());
    benchmark::ClobberMemory();
  }
  const double bytes = double(source.observation().arena_used_bytes()) +
                       double(r.truth.cells.size()) +
                       double(source.trajectory().size() * sizeof(Point));
  state.counters["bytes"] = bytes;
  state.counters["bytes/s"] =
      benchmark::Counter(bytes * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["clones/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["nodes"] = source.observation().node_count();
  state.counters["step"] = source.steps();
  state.SetLabel(r.truth.name);
}

BENCHMARK(BM_EpisodeClone)
    ->Arg(0)  // img_10000 (or generated complex, seed 11), cloned at step 46 of 92
    ->Arg(1)  // img_10030 (or generated complex, seed 12), at step 32 of 65
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ariadne
