// One planning cycle of the robot-side Planner along a recorded episode:
// the observation update after the move, the policy forward pass and the
// action choice (an `init` model: the weights do not change the cost).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "ariadne/planner.h"
#include "ariadne/sim/episode.h"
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

void AddPercentiles(benchmark::State& state, const char* name, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  state.counters[std::string(name) + "_median_ms"] = ms[ms.size() / 2];
  state.counters[std::string(name) + "_p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
}

// The scale-free model (sim::ScaleFreeObservation(), the `fast` network's
// sizes) along a nearest-frontier exploration of a floor of range(0) times the
// paper's area, at that floor's capacity: the observation update and Plan()
// (the key-node view, the forward pass, the rules) timed apart, per decision.
// The exploration runs for up to 750 decisions per side's multiple (6,000 at
// 64x), so that the graph the view summarises grows with the floor.
void BM_ScaleFreePlannerAtScale(benchmark::State& state) {
  const int area = int(state.range(0));
  int side = 1;
  while (side * side < area) ++side;
  const RecordedEpisode& r = RecordedFloor(area, 750 * side);
  NetworkConfig network;  // `fast`: d 64, 4 heads, 3 encoder layers, ff 256.
  network.embedding_dim = 64;
  network.heads = 4;
  network.encoder_layers = 3;
  network.feed_forward_dim = 256;
  std::vector<uint8_t> bytes;
  std::string error;
  if (r.positions.empty() ||
      !model_io::BuildModelFile(network, sim::ScaleFreeObservation(), 80,
                                model_io::InitTensors(network, NetworkRole::kPolicy, 1), {},
                                model_io::Provenance{}, &bytes, &error)) {
    state.SkipWithError("could not record an episode or build the model");
    return;
  }
  Model model;
  Planner planner;
  const PlannerConfig config{.map_width = r.truth.width, .map_height = r.truth.height};
  if (!model.Load(bytes).ok() || !planner.Init(model, config).ok()) {
    state.SkipWithError("Init failed");
    return;
  }
  std::vector<uint8_t> belief(r.truth.cells.size());
  const GridView view{belief.data(), r.truth.width, r.truth.height, r.truth.width};
  std::vector<double> update_ms, plan_ms;
  int largest = 0;
  for (auto _ : state) {
    std::fill(belief.begin(), belief.end(), kCellUnknown);
    sim::ApplyLidarScan(r.truth, r.truth.start, sim::LidarConfig{}, belief.data());
    if (!planner.Reset(view, r.truth.start).ok()) {
      state.SkipWithError("Reset failed");
      return;
    }
    double total = 0.0;
    for (const Point p : r.positions) {
      const sim::ScanResult scan =
          sim::ApplyLidarScan(r.truth, p, sim::LidarConfig{}, belief.data());
      const auto start = std::chrono::steady_clock::now();
      const Status update = planner.Update(view, p, scan.changed);
      const auto updated = std::chrono::steady_clock::now();
      PlanResult plan;
      const Status planned = update.ok() ? planner.Plan(&plan) : update;
      const auto end = std::chrono::steady_clock::now();
      if (!planned.ok()) {
        state.SkipWithError(planned.message());
        return;
      }
      update_ms.push_back(std::chrono::duration<double, std::milli>(updated - start).count());
      plan_ms.push_back(std::chrono::duration<double, std::milli>(end - updated).count());
      total += std::chrono::duration<double>(end - start).count();
      largest = std::max(largest, planner.observation().node_count());
    }
    state.SetIterationTime(total);
  }
  AddPercentiles(state, "update", update_ms);
  AddPercentiles(state, "plan", plan_ms);
  state.counters["decisions"] = double(r.positions.size());
  state.counters["nodes_end"] = largest;
  state.counters["arena_MiB"] = double(planner.arena_used_bytes()) / (1 << 20);
  state.SetLabel(std::to_string(r.truth.width) + " x " + std::to_string(r.truth.height));
}
BENCHMARK(BM_ScaleFreePlannerAtScale)
    ->Arg(1)
    ->Arg(4)
    ->Arg(16)
    ->Arg(64)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ariadne
