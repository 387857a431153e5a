// One planning cycle of the robot-side Planner along a recorded episode:
// the observation update after the move, the policy forward pass and the
// action choice (an `init` model: the weights do not change the cost).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "ariadne/planner.h"
#include "ariadne/sim/lidar.h"
#include "bench/recorded_episode.h"
#include "model_io/model_writer.h"

namespace ariadne {
namespace {

void BM_PlannerStep(benchmark::State& state) {
  const RecordedEpisode& r = Recorded(int(state.range(0)));
  std::vector<uint8_t> bytes;
  std::string error;
  const NetworkConfig network;
  ObservationConfig observation;
  if (r.positions.empty() ||
      !model_io::BuildModelFile(network, observation, 80,
                             model_io::InitTensors(network, NetworkRole::kPolicy, 1), {},
                             model_io::Provenance{}, &bytes, &error)) {
    state.SkipWithError("could not record an episode or build the model");
    return;
  }
  Model model;
  Planner planner;
  // The graph capacity is the whole lattice: a robot's graph may outgrow 360.
  if (!model.Load(bytes).ok() || !planner.Init(model, PlannerConfig{.max_nodes = 901}).ok()) {
    state.SkipWithError("Init failed");
    return;
  }
  std::vector<uint8_t> belief(r.truth.cells.size());
  const GridView view{belief.data(), r.truth.width, r.truth.height, r.truth.width};
  std::vector<double> step_us;
  for (auto _ : state) {
    std::fill(belief.begin(), belief.end(), kCellUnknown);
    sim::ApplyLidarScan(r.truth, r.truth.start, sim::LidarConfig{}, belief.data());
    if (!planner.Reset(view, r.truth.start).ok()) {
      state.SkipWithError("Reset failed");
      return;
    }
    double total = 0.0;
    for (const Point p : r.positions) {
      const sim::ScanResult scan = sim::ApplyLidarScan(r.truth, p, sim::LidarConfig{}, belief.data());
      const auto start = std::chrono::steady_clock::now();
      PlanResult plan;
      const Status update = planner.Update(view, p, scan.changed);
      const Status planned = update.ok() ? planner.Plan(&plan) : update;
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!planned.ok()) {
        state.SkipWithError(planned.message());
        return;
      }
      total += seconds;
      step_us.push_back(seconds * 1e6);
    }
    state.SetIterationTime(total);
  }
  std::sort(step_us.begin(), step_us.end());
  state.counters["median_ms"] = step_us[step_us.size() / 2] / 1000;
  state.counters["p99_ms"] = step_us[std::min(step_us.size() - 1, step_us.size() * 99 / 100)] / 1000;
  state.counters["nodes_end"] = planner.observation().node_count();
  state.counters["arena_MiB"] = double(planner.arena_used_bytes()) / (1 << 20);
  state.SetLabel(r.truth.name);
}
BENCHMARK(BM_PlannerStep)
    ->Arg(0)  // img_10000 (or generated complex, seed 11): manual time = the episode's cycles
    ->Arg(1)  // img_10030 (or generated complex, seed 12)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ariadne
