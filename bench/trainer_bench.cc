// Throughput of the trainer: simulated decisions per
// second with a classical planner and with the policy acting, rollout-labelled
// states per second, and SAC iterations per second with the learner's
// GFLOP/s, for the `paper` and `fast` networks, and the learner's products
// one by one. Compare GFLOP/s with BM_Gemm of the same run.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <omp.h>

#include <memory>
#include <random>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/sim/map_generator.h"
#include "trainer/discrete_sac.h"
#include "trainer/episode_collector.h"
#include "trainer/heap_settings.h"
#include "trainer/layers.h"
#include "trainer/replay_buffer.h"
#include "trainer/rollout_labeler.h"
#include "trainer/train_config.h"

namespace ariadne::trainer {
namespace {

// Generated maps for the trainer benches: their seeds, not the dev maps, so
// the bench runs without ../shared too.
const sim::GroundTruth& BenchMap(int index) {
  static const auto* maps = [] {
    auto* v = new std::vector<sim::GroundTruth>;
    for (int i = 0; i < 8; ++i) {
      sim::MapGeneratorConfig c;
      c.level = i % 2 ? sim::MapLevel::kComplex : sim::MapLevel::kMedium;
      c.seed = 500 + i;
      v->push_back(sim::GenerateDungeonMap(c));
    }
    return v;
  }();
  return (*maps)[index % maps->size()];
}

CollectOptions TrainingEpisodes() {
  CollectOptions options;
  options.episode.done_rule = sim::DoneRule::kTraining;
  return options;
}

NetworkConfig ConfigNetwork(const char* name) {
  TrainConfig config;
  TrainConfigByName(name, &config);
  return config.network;
}

// Runs a whole training episode with `actor` per iteration, map after map;
// counts decisions per second.
void CollectWhileTiming(benchmark::State& state, GraphPlanner& actor) {
  std::string error;
  int64_t decisions = 0;
  int map = 0;
  for (auto _ : state) {
    EpisodeRecord episode;
    if (!CollectEpisode(BenchMap(map++), actor, TrainingEpisodes(), nullptr, 1, &episode,
                        &error)) {
      state.SkipWithError(error.c_str());
      break;
    }
    decisions += int64_t(episode.steps.size());
  }
  state.counters["decisions/s"] =
      benchmark::Counter(double(decisions), benchmark::Counter::kIsRate);
}

// Whole training episodes with utility10 acting: decisions per second on one core.
void BM_CollectClassical(benchmark::State& state) {
  std::string error;
  auto planner = baselines::MakePlanner("utility10", nullptr, 901, 20, 1, &error);
  CollectWhileTiming(state, *planner);
}
BENCHMARK(BM_CollectClassical)->Unit(benchmark::kMillisecond);

// The same with the policy (initial weights, sampled) acting through the runtime:
// arg 0 the fast network, 1 the paper's.
void BM_CollectPolicy(benchmark::State& state) {
  const NetworkConfig network = ConfigNetwork(state.range(0) == 0 ? "fast" : "paper");
  PolicySnapshot snapshot;
  std::string error;
  const DiscreteSac sac(network, SacConfig{}, 1);
  if (!snapshot.Build(network, ObservationConfig{}, 80, sac.state().policy, 1, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  auto planner = snapshot.MakeActor(false, 3, &error);
  CollectWhileTiming(state, *planner);
}
BENCHMARK(BM_CollectPolicy)
    ->Arg(0)  // fast
    ->Arg(1)  // paper
    ->Unit(benchmark::kMillisecond);

// Rollout labels with utility10 as the base planner: every action of a third
// of the decisions of a utility10 episode labelled. Labelled states per second.
void BM_RolloutLabels(benchmark::State& state) {
  std::string error;
  auto actor = baselines::MakePlanner("utility10", nullptr, 901, 20, 1, &error);
  auto base = baselines::MakePlanner("utility10", nullptr, 901, 20, 2, &error);
  RolloutLabeler labeler(base.get(), 20);
  CollectOptions options = TrainingEpisodes();
  options.label_fraction = 0.3;
  int64_t labelled = 0;
  int map = 0;
  for (auto _ : state) {
    EpisodeRecord episode;
    if (!CollectEpisode(BenchMap(map++), *actor, options, &labeler, 1, &episode, &error)) {
      state.SkipWithError(error.c_str());
      break;
    }
    for (const StepRecord& s : episode.steps) labelled += !s.critic_target.empty();
  }
  state.counters["states/s"] = benchmark::Counter(double(labelled), benchmark::Counter::kIsRate);
  state.counters["rollout_steps/s"] =
      benchmark::Counter(double(labeler.rollout_steps()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RolloutLabels)->Unit(benchmark::kMillisecond)->Iterations(1);

// One SAC iteration at batch 128 on transitions of utility10 episodes.
// Args: network (0 fast, 1 paper), learner threads.
void BM_SacIteration(benchmark::State& state) {
  const NetworkConfig network = ConfigNetwork(state.range(0) == 0 ? "fast" : "paper");
  const int threads = int(state.range(1));
  omp_set_num_threads(threads);
  Eigen::setNbThreads(threads);
  static ReplayBuffer* replay = [] {
    auto* r = new ReplayBuffer(1200, 360, 20);
    std::string error;
    auto planner = baselines::MakePlanner("utility10", nullptr, 901, 20, 1, &error);
    for (int m = 0; m < 8; ++m) {
      EpisodeRecord episode;
      if (CollectEpisode(BenchMap(m), *planner, TrainingEpisodes(), nullptr, 1, &episode, &error)) {
        r->Add(episode);
      }
    }
    return r;
  }();
  KeepFreedMemory();
  SacConfig config;
  config.batch_size = 128;
  DiscreteSac sac(network, config, 1);
  std::mt19937_64 rng(1);
  TransitionBatch batch;
  double flops = 0.0, nodes = 0.0;
  // One untimed iteration first: it grows the workspace (first-touch page faults).
  replay->Sample(config.batch_size, rng, &batch);
  sac.Update(batch);
  for (auto _ : state) {
    state.PauseTiming();
    replay->Sample(config.batch_size, rng, &batch);
    nodes += batch.state.total_nodes();
    state.ResumeTiming();
    flops += sac.Update(batch).flops;
  }
  state.counters["iterations/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops, benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
  state.counters["nodes/batch"] = nodes / double(state.iterations());
  omp_set_num_threads(1);
  Eigen::setNbThreads(1);
}
BENCHMARK(BM_SacIteration)
    ->Args({0, 1})  // fast, one learner thread
    ->Args({0, 2})  // fast, two
    ->Args({1, 1})  // paper, one
    ->Args({1, 2})  // paper, two
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

// One product of the `paper` learner at a batch's 16,100 nodes, in float
// (the runtime's kernels): Args: input and output features, and which pass
// (0 forward y = x W^T, 1 input gradient dx = dy W, 2 weight gradient
// dW += dy^T x).
void BM_LearnerProduct(benchmark::State& state) {
  const int in = int(state.range(0)), out = int(state.range(1)), pass = int(state.range(2));
  const int n = 16100;
  std::vector<float> x(size_t(n) * in, 0.5f), y(size_t(n) * out, 0.25f);
  std::vector<float> w(size_t(out) * in, 0.01f), dw(w.size(), 0.0f);
  for (auto _ : state) {
    if (pass == 0) {
      LinearForward(x.data(), n, in, w.data(), static_cast<const float*>(nullptr), out, y.data());
    } else if (pass == 1) {
      LinearBackward(x.data(), n, in, w.data(), out, y.data(), x.data(),
                     static_cast<float*>(nullptr), static_cast<float*>(nullptr),
                     InputGradient::kOverwrite);
    } else {
      LinearBackward(x.data(), n, in, w.data(), out, y.data(), static_cast<float*>(nullptr),
                     dw.data(), static_cast<float*>(nullptr));
    }
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(dw.data());
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * n * in * out * double(state.iterations()),
                         benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_LearnerProduct)
    ->ArgsProduct({{128, 512}, {128, 512}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ariadne::trainer
