// The attention network's forward pass at the published sizes (d = 128,
// 8 heads, 6 encoder layers, k = 20), single thread, with the machine's limits
// beside it: a register-only FMA loop (the core's peak) and our GEMM kernel at
// the network's shapes.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "ariadne/planning/attention_network.h"
#include "dense_kernels.h"
#include "model_io/model_writer.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace ariadne {
namespace {

// Floating-point operations of one policy forward pass with n nodes
// (multiply-adds count 2; softmax, LayerNorm and tanh are left out).
double PolicyFlops(const NetworkConfig& c, int n) {
  const double d = c.embedding_dim;
  const double ff = c.feed_forward_dim;
  const double encoder = 2.0 * n * (4 * d * d + 2 * d * ff) + 4.0 * n * c.k * d;
  const double decoder = 2.0 * n * 2 * d * d + 4.0 * n * d + 2.0 * (4 * d * d + 2 * d * ff);
  const double head = 2.0 * (3 * d * d + c.k * d);
  return c.encoder_layers * encoder + c.decoder_layers * decoder + head + 2.0 * n * 4 * d;
}

const std::vector<uint8_t>& InitModelBytes() {
  static const std::vector<uint8_t> bytes = [] {
    std::vector<uint8_t> out;
    std::string error;
    const NetworkConfig config;
    model_io::BuildModelFile(config, ObservationConfig{}, 80,
                          model_io::InitTensors(config, NetworkRole::kPolicy, 1),
                          model_io::InitTensors(config, NetworkRole::kCritic, 1), model_io::Provenance{},
                          &out, &error);
    return out;
  }();
  return bytes;
}

// n nodes on a lattice, each linked to its k nearest (itself first), as the
// viewpoint graph is.
struct LatticeGraph {
  std::vector<float> features;
  std::vector<int32_t> neighbors;
  std::vector<uint8_t> counts;
  planning::GraphInput input;
  LatticeGraph(int n, int k) : features(size_t(n) * 4), neighbors(size_t(n) * k), counts(n, uint8_t(k)) {
    const int cols = 20;
    for (int i = 0; i < n; ++i) {
      features[i * 4 + 0] = float(i % cols) * 22.0f / 640.0f;
      features[i * 4 + 1] = float(i / cols) * 16.5f / 640.0f;
      features[i * 4 + 2] = float((i * 13) % 40) / 50.0f;
      features[i * 4 + 3] = float(i % 9 == 0);
      std::vector<std::pair<float, int>> by_distance;
      for (int j = 0; j < n; ++j) {
        const float dx = features[i * 4] - features[j * 4];
        const float dy = features[i * 4 + 1] - features[j * 4 + 1];
        by_distance.push_back({dx * dx + dy * dy, j});
      }
      std::partial_sort(by_distance.begin(), by_distance.begin() + std::min(n, k), by_distance.end());
      counts[i] = uint8_t(std::min(n, k));
      for (int a = 0; a < counts[i]; ++a) neighbors[size_t(i) * k + a] = by_distance[a].second;
    }
    input = {n, features.data(), neighbors.data(), counts.data(), k, n / 2};
  }
};

// The init model as a quantised file of `type` (ariadne-model quantize).
const std::vector<uint8_t>& ModelBytesOfType(TensorType type) {
  static std::vector<uint8_t> files[3];
  std::vector<uint8_t>& out = files[int(type) % 3];
  if (type == TensorType::kFloat32) return InitModelBytes();
  if (out.empty()) {
    std::string error;
    model_io::QuantiseModelFile(InitModelBytes(), type, {}, &out, &error);
  }
  return out;
}

// The forward pass of the model file `bytes` on `kernels` (null: the set
// Init() chooses).
void PolicyForward(benchmark::State& state, const char* kernels,
                   const std::vector<uint8_t>& bytes = InitModelBytes()) {
  const int n = int(state.range(0));
  Model model;
  planning::AttentionNetwork policy;
  if (!model.Load(bytes).ok() || !policy.Init(model, NetworkRole::kPolicy, 360).ok()) {
    state.SkipWithError("could not build the init model");
    return;
  }
  if (kernels != nullptr && !policy.UseKernels(kernels).ok()) {
    state.SkipWithError("the CPU cannot run these kernels");
    return;
  }
  state.SetLabel(policy.kernels());
  const LatticeGraph graph(n, model.network().k);
  for (auto _ : state) {
    if (!policy.Forward(graph.input).ok()) {
      state.SkipWithError("Forward failed");
      return;
    }
    benchmark::DoNotOptimize(policy.log_probs().data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(
      PolicyFlops(model.network(), n) * double(state.iterations()), benchmark::Counter::kIsRate,
      benchmark::Counter::kIs1000);
  state.counters["arena_MiB"] = double(policy.arena_used_bytes()) / (1 << 20);
}

void BM_PolicyForward(benchmark::State& state) { PolicyForward(state, nullptr); }

// The same pass from the float32, int8 and bfloat16 files (range(1): 0, 1,
// 2): int8 runs the encoder's feed-forward products in int8, bfloat16 its
// weights widened to float32 at Init().
void BM_PolicyForwardOfType(benchmark::State& state) {
  const TensorType types[] = {TensorType::kFloat32, TensorType::kInt8, TensorType::kBFloat16};
  const TensorType type = types[state.range(1)];
  const std::vector<uint8_t>& bytes = ModelBytesOfType(type);
  PolicyForward(state, nullptr, bytes);
  state.counters["file_KiB"] = double(bytes.size()) / 1024;
}
BENCHMARK(BM_PolicyForwardOfType)
    ->ArgsProduct({{100, 360}, {0, 1, 2}})
    ->ArgNames({"nodes", "type"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PolicyForward)
    ->Arg(50)   // a young graph
    ->Arg(100)
    ->Arg(200)  // a typical mid-episode graph
    ->Arg(360)  // the training padding, the published worst case
    ->Unit(benchmark::kMillisecond);

// The published worst case on each kernel set this build holds, in one run
// (BM_PolicyForwardKernels/NAME/360; skipped where the CPU lacks the set).
const bool kPerKernelForward = [] {
  for (const internal::DenseKernels* k : internal::CompiledDenseKernels()) {
    const char* name = k->name;
    benchmark::RegisterBenchmark(
        (std::string("BM_PolicyForwardKernels/") + name).c_str(),
        [name](benchmark::State& state) { PolicyForward(state, name); })
        ->Arg(360)
        ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

// The network's dense shapes through our GEMM kernel (the set Init() would
// choose), 368 node columns.
void BM_Gemm(benchmark::State& state) {
  const int out = int(state.range(0));
  const int in = int(state.range(1));
  const int cols = 360;
  const int ld = internal::PaddedColumns(cols);
  std::vector<float> w(size_t(out) * in, 0.01f);
  std::vector<float> bias(out, 0.1f);
  std::vector<float> x(size_t(in) * ld, 0.5f);
  std::vector<float> y(size_t(out) * ld);
  const internal::DenseKernels& kernels = internal::BestDenseKernels();
  state.SetLabel(kernels.name);
  for (auto _ : state) {
    kernels.gemm({w.data(), in, 1}, bias.data(), out, in, x.data(), ld, cols, y.data(), ld,
                 internal::GemmOutput::kStore);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * out * in * cols * double(state.iterations()),
                         benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Gemm)
    ->Args({512, 128})  // feed-forward 0
    ->Args({128, 512})  // feed-forward 2
    ->Args({128, 128})  // attention output
    ->Args({16, 128});  // one head's projection

// The same shapes through the int8 product, with and without quantising the
// activations first (range(2): 1 quantises, as the network does each call).
void BM_GemmS8(benchmark::State& state) {
  const int out = int(state.range(0));
  const int in = int(state.range(1));
  const bool quantise = state.range(2) != 0;
  const int cols = 360;
  const int ld = internal::PaddedColumns(cols);
  std::vector<int8_t> w(size_t(out) * in, 3);
  std::vector<float> w_scales(out, 0.01f);
  std::vector<int32_t> sums(out, 3 * in);
  std::vector<float> bias(out, 0.1f);
  std::vector<float> x(size_t(in) * ld, 0.5f);
  std::vector<int8_t> packed(size_t(internal::PaddedDepth(in)) * ld);
  std::vector<float> x_scales(ld);
  std::vector<float> y(size_t(out) * ld);
  const internal::DenseKernels& kernels = internal::BestDenseKernels();
  kernels.quantise_columns(x.data(), in, ld, cols, packed.data(), x_scales.data());
  state.SetLabel(kernels.name);
  for (auto _ : state) {
    if (quantise) {
      kernels.quantise_columns(x.data(), in, ld, cols, packed.data(), x_scales.data());
    }
    kernels.gemm_s8(w.data(), w_scales.data(), sums.data(), bias.data(), out, in, packed.data(),
                    x_scales.data(), ld, cols, y.data(), ld, internal::GemmOutput::kStore);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GOP/s"] =
      benchmark::Counter(2.0 * out * in * cols * double(state.iterations()),
                         benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_GemmS8)->ArgsProduct({{512}, {128}, {0, 1}})->Args({128, 512, 0})->Args({128, 512, 1});

// The core's limit: independent FMA chains held in registers, no memory.
void BM_FmaPeak(benchmark::State& state) {
#if defined(__AVX512F__)
  constexpr int kChains = 16;
  constexpr int kSteps = 1024;
  __m512 acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_ps(float(i));
  const __m512 a = _mm512_set1_ps(0.999f);
  const __m512 b = _mm512_set1_ps(0.001f);
  for (auto _ : state) {
    for (int s = 0; s < kSteps; ++s) {
      for (int i = 0; i < kChains; ++i) acc[i] = _mm512_fmadd_ps(acc[i], a, b);
    }
    for (int i = 0; i < kChains; ++i) benchmark::DoNotOptimize(acc[i]);
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * 16 * kChains * kSteps * double(state.iterations()),
                         benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
#else
  state.SkipWithError("built without AVX-512");
  for (auto _ : state) {
  }
#endif
}
BENCHMARK(BM_FmaPeak);

}  // namespace
}  // namespace ariadne
