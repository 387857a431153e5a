// ariadne-model: makes, inspects, validates and runs model files
// (schema/model.fbs): imports the published network's weights (the shared
// fixture manifests or a PyTorch checkpoint), writes the published
// initialisation, compares a model with the published network's outputs, and
// exports a model as a C array for firmware without a file system.
//
// Exit status: 0 on success, 2 for a bad command line, 1 for a failure (an
// unreadable or invalid file, a network that fails, a comparison that could
// not be made).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "ariadne/model.h"
#include "ariadne/observation_builder.h"
#include "ariadne/planner.h"
#include "ariadne/planning/attention_network.h"
#include "ariadne/schema/model_generated.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/lidar.h"
#include "cli/cli.h"
#include "cli/output_paths.h"
#include "cli/tool_main.h"
#include "model_io/model_writer.h"
#include "model_io/pth_reader.h"

namespace ariadne::tools {
using namespace model_io;  // The model file reader, writer and initialisation.
namespace {

constexpr char kUsage[] =
    "usage: ariadne-model COMMAND ...\n"
    "\n"
    "  import --policy-weights P.json [--critic-weights C.json] --out M.ariadne\n"
    "      a model from weight manifests in the shared fixture format (.json + .bin)\n"
    "  import --pth CHECKPOINT.pth [--critic-pth C.pth] --out M.ariadne\n"
    "      a model from PyTorch checkpoints: a policy state_dict or a training\n"
    "      checkpoint (its policy_model); the critic from a QNet state_dict or a\n"
    "      training checkpoint's q_net1_model\n"
    "  inspect M.ariadne\n"
    "      architecture, observation settings, tensors, provenance, arena sizes\n"
    "  validate M.ariadne\n"
    "      load checks and one forward pass of each network on a synthetic graph;\n"
    "      exit 0 only if all pass\n"
    "  run --model M.ariadne --cases CASES.json\n"
    "      run the cases (../shared/fixtures/reference/network_cases.json format)\n"
    "      and compare with their expected outputs\n"
    "  init --seed S --out M.ariadne [--scale-free]\n"
    "      the published initialisation of the policy and the critic; in the\n"
    "      scale-free observation (maps of any size) with --scale-free\n"
    "  quantize M.ariadne --dtype int8|bf16 [--keep-float32 PREFIX ...] --out Q.ariadne\n"
    "      every weight of both networks as int8 (symmetric, one scale per output\n"
    "      channel) or bfloat16, but those whose names start with a PREFIX; biases\n"
    "      and LayerNorm stay float32. The runtime widens the weights to float32\n"
    "      at Init (its arena holds the copies)\n"
    "  export-c M.ariadne --out MODEL_DATA.c [--name SYMBOL]\n"
    "      after validate's checks, the model as a const, 64-byte aligned C array\n"
    "      for a firmware image without a file system: MODEL_DATA.c and beside it\n"
    "      MODEL_DATA.h, declaring SYMBOL[] and SYMBOL_size for\n"
    "      ariadne_planner_create() (ariadne/ariadne.h). SYMBOL, a C identifier\n"
    "      starting with a letter, neither a keyword, a standard library name, a\n"
    "      reserved name (_X, a__b, x_t, E1, strx, ...) nor in the C API's\n"
    "      ariadne_ namespace, defaults to the model's file name with each run\n"
    "      of characters that cannot be in one made '_' (m.ariadne: m_ariadne).\n"
    "      See docs/firmware.md\n"
    "\n"
    "Networks are sized from the weights; k, max_nodes, tanh_clip and the\n"
    "observation settings are the published ones.\n";

// The options of `import`; empty when not given.
struct ImportArgs {
  std::string policy_weights;
  std::string critic_weights;
  std::string pth;
  std::string critic_pth;
  std::string out;
};

struct InitArgs {
  uint64_t seed = 0;
  std::string out;
  bool scale_free = false;
};

struct QuantizeArgs {
  std::string model;
  std::string dtype;
  std::vector<std::string> keep_float32;
  std::string out;
};

struct RunArgs {
  std::string model;
  std::string cases;
};

struct ExportCArgs {
  std::string model;
  std::string out;   // The .c file; the .h goes beside it.
  std::string name;  // The array's C identifier; empty: from the model's file name.
};

int Fail(const std::string& message) {
  std::fprintf(stderr, "ariadne-model: error: %s\n", message.c_str());
  return 1;
}

// A loaded model with the bytes it reads in place.
struct LoadedModel {
  std::vector<uint8_t> bytes;
  Model model;
};

bool LoadModel(const std::string& path, LoadedModel* out, std::string* error) {
  return LoadModelFile(path, &out->bytes, &out->model, error);
}

std::string FileName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

// Writes a model with the published observation settings and lidar range.
int WriteModel(const NetworkConfig& network, const std::vector<NamedTensor>& policy,
               const std::vector<NamedTensor>& critic, const Provenance& provenance,
               const std::string& out_path,
               const ObservationConfig& observation = ObservationConfig{}) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!BuildModelFile(network, observation, sim::LidarConfig{}.range, policy, critic, provenance,
                      &bytes, &error) ||
      !WriteFileBytes(out_path, bytes, &error)) {
    return Fail(error);
  }
  std::printf("wrote %s: %zu bytes, policy %zu tensors, critic %zu tensors\n", out_path.c_str(),
              bytes.size(), policy.size(), critic.size());
  return 0;
}

// The .bin file beside a weights manifest; empty for none.
std::string BinPath(const std::string& manifest) {
  return manifest.empty() ? "" : WeightsBinPath(manifest);
}

int Import(const ImportArgs& args) {
  const bool manifests = !args.policy_weights.empty();
  const bool pth = !args.pth.empty();
  if (manifests == pth)
    throw cli::UsageError("import: give exactly one of --policy-weights and --pth");
  if (manifests && !args.critic_pth.empty()) {
    throw cli::UsageError("import: --critic-pth goes with --pth (use --critic-weights)");
  }
  if (pth && !args.critic_weights.empty()) {
    throw cli::UsageError("import: --critic-weights goes with --policy-weights (use --critic-pth)");
  }
  cli::CheckOutputPaths({{"--policy-weights", args.policy_weights},
                         {"--policy-weights' .bin", BinPath(args.policy_weights)},
                         {"--critic-weights", args.critic_weights},
                         {"--critic-weights' .bin", BinPath(args.critic_weights)},
                         {"--pth", args.pth},
                         {"--critic-pth", args.critic_pth}},
                        {{"--out", args.out}});

  std::vector<NamedTensor> policy;
  std::vector<NamedTensor> critic;
  std::string error;
  Provenance provenance;
  provenance.created = IsoTimestampNow();
  if (manifests) {
    const std::string& policy_path = args.policy_weights;
    if (!ReadWeightsManifest(policy_path, &policy, &error)) return Fail(error);
    provenance.source = "imported from " + FileName(policy_path);
    if (!args.critic_weights.empty()) {
      const std::string& critic_path = args.critic_weights;
      if (!ReadWeightsManifest(critic_path, &critic, &error)) return Fail(error);
      provenance.source += " and " + FileName(critic_path);
    }
  } else {
    const std::string& policy_path = args.pth;
    if (!ReadPthStateDict(policy_path, &policy, &error)) return Fail(policy_path + ": " + error);
    provenance.source = "imported from " + FileName(policy_path);
    if (!args.critic_pth.empty()) {
      const std::string& critic_path = args.critic_pth;
      // A training checkpoint keeps its first critic under q_net1_model; else
      // the file is a QNet state_dict.
      if (!ReadPthStateDict(critic_path, &critic, &error, "q_net1_model") &&
          !ReadPthStateDict(critic_path, &critic, &error)) {
        return Fail(critic_path + ": " + error);
      }
      provenance.source += " and " + FileName(critic_path);
    }
  }
  NetworkConfig network;
  if (!InferNetworkConfig(policy, &network, &error)) return Fail("policy: " + error);
  return WriteModel(network, policy, critic, provenance, args.out);
}

int Init(const InitArgs& args) {
  cli::CheckOutputPaths({}, {{"--out", args.out}});
  const uint64_t seed = args.seed;
  const NetworkConfig network;
  Provenance provenance;
  provenance.trainer_version = "ariadne-model " ARIADNE_VERSION;
  provenance.seed = seed;
  provenance.created = IsoTimestampNow();
  provenance.source = "init seed " + std::to_string(seed);
  return WriteModel(network, InitTensors(network, NetworkRole::kPolicy, seed),
                    InitTensors(network, NetworkRole::kCritic, seed), provenance, args.out,
                    args.scale_free ? sim::ScaleFreeObservation() : ObservationConfig{});
}

int Quantize(const QuantizeArgs& args) {
  cli::CheckOutputPaths({{"M.ariadne", args.model}}, {{"--out", args.out}});
  std::vector<uint8_t> in, out;
  std::string error;
  if (!ReadFileBytes(args.model, &in, &error)) return Fail(error);
  const TensorType type = args.dtype == "int8" ? TensorType::kInt8 : TensorType::kBFloat16;
  if (!QuantiseModelFile(in, type, args.keep_float32, &out, &error)) {
    return Fail(args.model + ": " + error);
  }
  if (!WriteFileBytes(args.out, out, &error)) return Fail(error);
  std::printf("wrote %s: %zu bytes (%s weights), from %zu bytes\n", args.out.c_str(), out.size(),
              args.dtype.c_str(), in.size());
  return 0;
}

std::string ShapeText(const flatbuffers::Vector<int32_t>* shape) {
  std::string text = "[";
  for (uint32_t i = 0; shape != nullptr && i < shape->size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape->Get(i));
  }
  return text + "]";
}

std::string Text(const flatbuffers::String* s) { return s == nullptr ? "" : s->str(); }

// Prints one network's tensors; returns its parameter count.
uint64_t PrintTensors(const char* role,
                      const flatbuffers::Vector<flatbuffers::Offset<schema::Tensor>>* tensors) {
  uint64_t parameters = 0;
  uint64_t bytes = 0;
  const uint32_t count = tensors == nullptr ? 0 : tensors->size();
  for (uint32_t i = 0; i < count; ++i) {
    const schema::Tensor* t = tensors->Get(i);
    const uint64_t scales = t->channel_scales() == nullptr ? 0 : t->channel_scales()->size();
    const uint64_t size = t->data()->size() + scales * sizeof(float);
    uint64_t elements = 1;
    for (uint32_t d = 0; t->shape() != nullptr && d < t->shape()->size(); ++d) {
      elements *= uint64_t(t->shape()->Get(d));
    }
    std::printf("  %-55s %-15s %-8s %10llu bytes\n", t->name()->c_str(),
                ShapeText(t->shape()).c_str(), schema::EnumNameDType(t->dtype()),
                static_cast<unsigned long long>(size));
    parameters += elements;
    bytes += size;
  }
  std::printf("%s: %u tensors, %llu parameters, %llu bytes\n", role, count,
              static_cast<unsigned long long>(parameters), static_cast<unsigned long long>(bytes));
  return parameters;
}

int Inspect(const std::string& path) {
  LoadedModel loaded;
  std::string error;
  if (!LoadModel(path, &loaded, &error)) return Fail(error);
  const Model& model = loaded.model;
  const schema::Model& fb = *schema::GetModel(loaded.bytes.data());  // Verified by Load().
  const NetworkConfig& n = model.network();
  const ObservationConfig& o = model.observation_config();
  const schema::Observation& fo = *fb.observation();

  std::printf("file: %s (%zu bytes)\n", path.c_str(), loaded.bytes.size());
  std::printf("schema_version: %u (runtime reads up to %u)\n", fb.schema_version(),
              kModelSchemaVersion);
  std::printf(
      "architecture: input_dim %d, embedding_dim %d, heads %d, encoder_layers %d, "
      "decoder_layers %d, feed_forward_dim %d, k %d, max_nodes %d, tanh_clip %g\n",
      n.input_dim, n.embedding_dim, n.heads, n.encoder_layers, n.decoder_layers, n.feed_forward_dim,
      n.k, n.max_nodes, n.tanh_clip);
  std::printf(
      "observation: map %d x %d, frontier_downsample %d, frontier unknown neighbours %d..%d, "
      "lattice %d x %d, k %d, max_nodes %d\n",
      o.map_width, o.map_height, o.frontier_downsample, o.frontier_min_unknown,
      o.frontier_max_unknown, o.lattice_cols, o.lattice_rows, o.k, o.max_nodes);
  std::printf(
      "  utility_range %d, utility_rule %s, utility_update_radius %d, utility_update_range %d, "
      "utility_zero_threshold %d, coord_scale %g, utility_scale %g\n",
      o.utility_range, o.utility_rule == UtilityRule::kPublished ? "published" : "exact",
      o.utility_update_radius, o.utility_update_range, o.utility_zero_threshold, o.coord_scale,
      o.utility_scale);
  std::printf("  sensor_range %d, cells free %u unknown %u occupied %u\n", fo.sensor_range(),
              fo.cell_free(), fo.cell_unknown(), fo.cell_occupied());
  std::printf("  lattice_spacing %d (0: the published lattice), coordinates from %s\n",
              o.lattice_spacing, o.robot_relative_coords ? "the robot" : "the map's corner");
  if (o.policy_window > 0) {
    std::printf("  policy window %d cells, key nodes per %d-cell square, %d policy nodes at most\n",
                o.policy_window, o.key_cluster_cells, o.max_policy_nodes);
  } else {
    std::printf("  the policy sees every node (no policy window)\n");
  }

  uint64_t parameters = PrintTensors("policy", fb.policy());
  if (model.has_critic()) {
    parameters += PrintTensors("critic", fb.critic());
  } else {
    std::printf("critic: none\n");
  }
  std::printf("total parameters: %llu\n", static_cast<unsigned long long>(parameters));
  std::printf("checksum: 0x%016llx (FNV-1a 64 over the tensor data, verified)\n",
              static_cast<unsigned long long>(fb.checksum()));

  if (const schema::Provenance* p = fb.provenance(); p != nullptr) {
    std::printf("provenance:\n");
    std::printf("  source: %s\n", Text(p->source()).c_str());
    std::printf("  created: %s\n", Text(p->created()).c_str());
    std::printf("  trainer_version: %s\n", Text(p->trainer_version()).c_str());
    std::printf("  seed: %llu\n", static_cast<unsigned long long>(p->seed()));
    std::printf("  steps: %llu\n", static_cast<unsigned long long>(p->steps()));
    std::printf("  data: %s\n", Text(p->data()).c_str());
    std::printf("  evaluation: %s\n", Text(p->evaluation()).c_str());
    std::printf("  config: %s\n", Text(p->config()).c_str());
  } else {
    std::printf("provenance: none\n");
  }

  // Sized, as the Planner does, for graphs of the observation's max_nodes.
  // A quantised model's arena also holds the float32 copies of its weights.
  const size_t network_bytes =
      planning::AttentionNetwork::RequiredArenaBytes(model, NetworkRole::kPolicy, o.max_nodes);
  const size_t builder_bytes = ObservationBuilder::RequiredArenaBytes(o);
  std::printf("arena bytes at %d nodes:\n", o.max_nodes);
  std::printf("  policy network: %zu\n", network_bytes);
  if (model.has_critic()) {
    std::printf("  critic network: %zu\n", planning::AttentionNetwork::RequiredArenaBytes(
                                               model, NetworkRole::kCritic, o.max_nodes));
  }
  std::printf("  observation builder: %zu\n", builder_bytes);
  std::printf("  network + observation builder: %zu\n", network_bytes + builder_bytes);
  std::printf("  planner (builder, policy, features): %zu\n",
              Planner::RequiredArenaBytes(model, PlannerConfig{}));
  return 0;
}

// Neighbour lists and features of a graph, laid out for planning::GraphInput.
struct Graph {
  int node_count = 0;
  int stride = 0;
  int current = 0;
  std::vector<float> features;
  std::vector<int32_t> neighbors;
  std::vector<uint8_t> counts;

  planning::GraphInput input() const {
    planning::GraphInput in;
    in.node_count = node_count;
    in.features = features.data();
    in.neighbors = neighbors.data();
    in.neighbor_counts = counts.data();
    in.neighbor_stride = stride;
    in.current = current;
    return in;
  }
};

// 30 viewpoints on a 6 x 5 lattice 40 cells apart, each linked to its k
// nearest (itself first, ties to the lower index), some with utility, the
// robot in the middle.
Graph SyntheticGraph(const Model& model) {
  constexpr int kCols = 6;
  constexpr int kRows = 5;
  constexpr float kSpacing = 40.0f;
  const ObservationConfig& o = model.observation_config();
  Graph g;
  g.node_count = kCols * kRows;
  g.stride = model.network().k;
  g.current = 14;
  std::vector<float> xs(g.node_count), ys(g.node_count);
  for (int i = 0; i < g.node_count; ++i) {
    xs[i] = 100.0f + kSpacing * static_cast<float>(i % kCols);
    ys[i] = 100.0f + kSpacing * static_cast<float>(i / kCols);
    const float utility = static_cast<float>((i * 7) % 11);
    g.features.insert(g.features.end(), {xs[i] / o.coord_scale, ys[i] / o.coord_scale,
                                         utility / o.utility_scale, i == 3 ? 1.0f : 0.0f});
  }
  g.neighbors.assign(size_t(g.node_count) * g.stride, 0);
  g.counts.assign(g.node_count, 0);
  for (int i = 0; i < g.node_count; ++i) {
    std::vector<int> order(g.node_count);
    for (int j = 0; j < g.node_count; ++j) order[j] = j;
    const auto dist = [&](int j) {
      return (xs[j] - xs[i]) * (xs[j] - xs[i]) + (ys[j] - ys[i]) * (ys[j] - ys[i]);
    };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist(a) < dist(b); });
    const int count = std::min(g.node_count, g.stride);
    for (int j = 0; j < count; ++j) g.neighbors[size_t(i) * g.stride + j] = order[j];
    g.counts[i] = static_cast<uint8_t>(count);
  }
  return g;
}

// One forward pass of `role` on `graph`; an empty string if every output is
// finite (and, for the policy, the probabilities sum to 1), else what failed.
std::string CheckForward(const Model& model, NetworkRole role, const Graph& graph) {
  planning::AttentionNetwork net;
  if (const Status s = net.Init(model, role, model.observation_config().max_nodes); !s.ok()) {
    return std::string("init failed: ") + s.message();
  }
  if (const Status s = net.Forward(graph.input()); !s.ok()) {
    return std::string("forward failed: ") + s.message();
  }
  const std::span<const float> out =
      role == NetworkRole::kPolicy ? net.log_probs() : net.q_values();
  double probability = 0.0;
  int unmasked = 0;
  for (size_t j = 0; j < out.size(); ++j) {
    if (!std::isfinite(out[j])) return "output " + std::to_string(j) + " is not finite";
    if (net.action_mask()[j] == 0) {
      probability += std::exp(double(out[j]));
      ++unmasked;
    }
  }
  if (unmasked == 0) return "every action is masked";
  if (role == NetworkRole::kPolicy && std::abs(probability - 1.0) > 1e-3) {
    return "the action probabilities sum to " + std::to_string(probability);
  }
  return "";
}

// The checks `validate` makes after loading: one forward pass of each network
// in the file on the synthetic graph. Prints each failure on stderr and, when
// `report`, each result on stdout; true if every pass succeeded.
bool CheckForwardPasses(const std::string& path, const Model& model, bool report) {
  const Graph graph = SyntheticGraph(model);
  bool ok = true;
  for (const NetworkRole role : {NetworkRole::kPolicy, NetworkRole::kCritic}) {
    const char* name = role == NetworkRole::kPolicy ? "policy" : "critic";
    if (role == NetworkRole::kCritic && !model.has_critic()) {
      if (report) std::printf("critic: none in the file\n");
      continue;
    }
    const std::string problem = CheckForward(model, role, graph);
    if (problem.empty()) {
      if (report) {
        std::printf("%s: forward pass on a %d-node synthetic graph: outputs finite\n", name,
                    graph.node_count);
      }
    } else {
      std::fprintf(stderr, "ariadne-model: error: %s: %s: %s\n", path.c_str(), name,
                   problem.c_str());
      ok = false;
    }
  }
  return ok;
}

int Validate(const std::string& path) {
  LoadedModel loaded;
  std::string error;
  if (!LoadModel(path, &loaded, &error)) return Fail(error);
  std::printf("%s: load checks passed (verifier, schema_version, shapes, finite, checksum)\n",
              path.c_str());
  const bool ok = CheckForwardPasses(path, loaded.model, /*report=*/true);
  std::printf("%s\n", ok ? "valid" : "INVALID");
  return ok ? 0 : 1;
}

// Keywords of C (C23 included) and C++, which the header is also read as.
// clang-format off
constexpr std::string_view kCKeywords[] = {
    "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break",
    "case", "catch", "char", "char8_t", "char16_t", "char32_t", "class", "co_await", "co_return",
    "co_yield", "compl", "concept", "const", "const_cast", "consteval", "constexpr", "constinit",
    "continue", "decltype", "default", "delete", "do", "double", "dynamic_cast", "else", "enum",
    "explicit", "export", "extern", "false", "float", "for", "friend", "goto", "if", "inline",
    "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq", "nullptr",
    "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
    "requires", "restrict", "return", "short", "signed", "sizeof", "static", "static_assert",
    "static_cast", "struct", "switch", "template", "this", "thread_local", "throw", "true", "try",
    "typedef", "typeid", "typename", "typeof", "typeof_unqual", "union", "unsigned", "using",
    "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq"};
// clang-format on

// Names a firmware's C code already has or may get from the standard headers
// (C11 7.1.3: identifiers of the library with external linkage are reserved,
// and the array has external linkage): <stddef.h>, which the exported header
// includes, and what the headers a firmware most often includes with it
// define. The reserved patterns are in ReservedPatternProblem().
// clang-format off
constexpr std::string_view kStandardNames[] = {
    // <stddef.h> (C23's nullptr_t and unreachable included).
    "NULL", "offsetof", "size_t", "ptrdiff_t", "max_align_t", "nullptr_t", "unreachable",
    // <stdio.h>, <errno.h>, <assert.h>, <stdlib.h>, <limits.h>, <math.h>, <stdarg.h>, <setjmp.h>.
    "EOF", "FILE", "BUFSIZ", "FILENAME_MAX", "FOPEN_MAX", "L_tmpnam", "SEEK_CUR", "SEEK_END",
    "SEEK_SET", "TMP_MAX", "stdin", "stdout", "stderr", "errno", "assert", "EXIT_SUCCESS",
    "EXIT_FAILURE", "RAND_MAX", "MB_CUR_MAX", "CHAR_BIT", "CHAR_MAX", "CHAR_MIN", "NAN",
    "INFINITY", "HUGE_VAL", "va_list", "va_start", "va_arg", "va_end", "va_copy", "jmp_buf",
    "setjmp", "longjmp", "main",
    // Functions with external linkage that the patterns do not cover.
    "abort", "abs", "atexit", "atof", "atoi", "atol", "atoll", "bsearch", "calloc", "div", "exit",
    "free", "getenv", "labs", "ldiv", "llabs", "malloc", "qsort", "rand", "realloc", "srand",
    "system", "clearerr", "fclose", "feof", "ferror", "fflush", "fgetc", "fgets", "fopen",
    "fprintf", "fputc", "fputs", "fread", "freopen", "fscanf", "fseek", "ftell", "fwrite", "getc",
    "getchar", "perror", "printf", "putc", "putchar", "puts", "remove", "rename", "rewind",
    "scanf", "setbuf", "setvbuf", "snprintf", "sprintf", "sscanf", "tmpfile", "tmpnam", "ungetc",
    "vfprintf", "vprintf", "vsnprintf", "vsprintf", "acos", "asin", "atan", "atan2", "cbrt",
    "ceil", "cos", "cosh", "exp", "exp2", "fabs", "floor", "fma", "fmax", "fmin", "fmod", "frexp",
    "hypot", "ldexp", "log", "log10", "log2", "modf", "nan", "pow", "round", "sin", "sinh", "sqrt",
    "tan", "tanh", "trunc", "clock", "difftime", "gmtime", "localtime", "mktime", "time",
    "raise", "signal", "localeconv", "setlocale"};
// clang-format on

bool IsIdentifierChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// Whether `name` is `prefix` followed by a character `next` accepts.
template <typename Next>
bool PrefixThen(std::string_view name, std::string_view prefix, Next next) {
  return name.size() > prefix.size() && name.starts_with(prefix) &&
         next(static_cast<unsigned char>(name[prefix.size()]));
}

// Empty unless `name` matches a pattern that C or C++ reserves; else which.
std::string ReservedPatternProblem(std::string_view name) {
  const auto upper = [](int c) { return std::isupper(c) != 0; };
  const auto lower = [](int c) { return std::islower(c) != 0; };
  const auto upper_or_digit = [](int c) { return std::isupper(c) || std::isdigit(c); };
  const auto lower_or_x = [](int c) { return std::islower(c) || c == 'X'; };
  if (name[0] == '_') return "starts with _, which C reserves for names at file scope";
  if (name.find("__") != std::string_view::npos) return "holds __, which C++ reserves";
  if (name.ends_with("_t")) return "ends in _t, which POSIX reserves for types";
  // C11 7.31, future library directions: names the standard headers may add.
  if (PrefixThen(name, "E", upper_or_digit)) return "is E and a capital or digit (errno.h)";
  if (PrefixThen(name, "is", lower) || PrefixThen(name, "to", lower)) {
    return "is is or to and a lower-case letter (ctype.h)";
  }
  for (const std::string_view prefix : {"str", "mem", "wcs"}) {
    if (PrefixThen(name, prefix, lower)) return "is str, mem or wcs and a lower-case letter";
  }
  for (const std::string_view prefix : {"SIG", "LC_", "FE_", "TIME_"}) {
    if (PrefixThen(name, prefix, upper)) return "is SIG, LC_, FE_ or TIME_ and a capital";
  }
  if (PrefixThen(name, "PRI", lower_or_x) || PrefixThen(name, "SCN", lower_or_x)) {
    return "is PRI or SCN and a lower-case letter or X (inttypes.h)";
  }
  for (const std::string_view prefix :
       {"atomic_", "memory_order_", "cnd_", "mtx_", "thrd_", "tss_"}) {
    if (name.starts_with(prefix)) return "starts with a prefix of stdatomic.h or threads.h";
  }
  const bool int_limit = name.starts_with("INT") || name.starts_with("UINT");
  if (int_limit && (name.ends_with("_MAX") || name.ends_with("_MIN") || name.ends_with("_C"))) {
    return "is an INT or UINT limit or constant macro (stdint.h)";
  }
  return "";
}

// Whether `name` is in the C API's namespace: ariadne.h declares ariadne_*
// and ARIADNE_* names, and the exported files define ARIADNE_* macros.
bool InApiNamespace(std::string_view name) {
  std::string lower(name.substr(0, 8));
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower == "ariadne_";
}

// Empty if `name` can name the array in C and C++ beside the standard
// headers and ariadne.h: letters, digits and '_', a letter first, not a
// keyword, not a standard library name or reserved pattern, not in the C
// API's namespace; else what is wrong.
std::string IdentifierProblem(const std::string& name) {
  if (name.empty()) return "needs a value";
  const std::string quoted = "'" + name + "'";
  if (!std::all_of(name.begin(), name.end(), IsIdentifierChar) ||
      std::isdigit(static_cast<unsigned char>(name[0]))) {
    return quoted + " is not a C identifier (letters, digits and _, not a digit first)";
  }
  if (std::find(std::begin(kCKeywords), std::end(kCKeywords), name) != std::end(kCKeywords)) {
    return quoted + " is a C or C++ keyword";
  }
  if (std::find(std::begin(kStandardNames), std::end(kStandardNames), name) !=
      std::end(kStandardNames)) {
    return quoted + " is a name of the C standard library (a macro, type, object or function)";
  }
  if (const std::string problem = ReservedPatternProblem(name); !problem.empty()) {
    return quoted + " is reserved: it " + problem;
  }
  if (InApiNamespace(name)) {
    return quoted + " is in the ariadne_/ARIADNE_ namespace of the C API (ariadne/ariadne.h)";
  }
  return "";
}

CLI::Validator CIdentifier() { return CLI::Validator(IdentifierProblem, "", "C_IDENTIFIER"); }

// The default array name: the model's file name with every run of
// characters that cannot be in an identifier made one '_' ("default.ariadne":
// default_ariadne), "model_" in front if it would not start with a letter,
// and "_model" behind or "model_" in front when it is still not a name
// IdentifierProblem() accepts (a file named "int", "stdin" or "ariadne").
std::string DefaultSymbol(const std::string& model_path) {
  std::string name;
  for (const char c : FileName(model_path)) {
    const char mapped = IsIdentifierChar(c) ? c : '_';
    if (mapped != '_' || name.empty() || name.back() != '_') name += mapped;
  }
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) name = "model_" + name;
  while (name.find("__") != std::string::npos) name.erase(name.find("__"), 1);
  if (!IdentifierProblem(name).empty()) name += "_model";
  if (!IdentifierProblem(name).empty()) name = "model_" + name;
  return name;
}

// `text` made safe inside a /* */ comment on one line.
std::string CommentText(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool printable = c >= ' ' && c <= '~';
    // Neither "*/" (it would end the comment) nor "/*" (-Wcomment).
    if (!out.empty() && ((out.back() == '*' && c == '/') || (out.back() == '/' && c == '*'))) {
      out += ' ';
    }
    out += printable ? c : '?';
  }
  return out;
}

// "init seed 3; ariadne-model 0.1.0; created ...; 0 training steps", or "none".
std::string ProvenanceLine(const schema::Model& fb) {
  const schema::Provenance* p = fb.provenance();
  if (p == nullptr) return "none";
  std::string line;
  const auto add = [&line](const std::string& part) {
    if (part.empty()) return;
    if (!line.empty()) line += "; ";
    line += part;
  };
  add(Text(p->source()));
  add(Text(p->trainer_version()));
  if (!Text(p->created()).empty()) add("created " + Text(p->created()));
  add(std::to_string(p->steps()) + " training steps");
  return CommentText(line);
}

// The files export-c writes, with @KEY@ for the values Fill() puts in.
// Both open with kExportComment; the .c file's body follows kExportSourceHead.
constexpr char kExportComment[] = R"(/* @FILE@: the ariadne model @MODEL@ as a C array, for a
 * firmware image without a file system (docs/firmware.md). Written by
 * `ariadne-model export-c`: do not edit, export again.
 *   source: @MODEL@, @BYTES@ bytes, schema_version @VERSION@, weights checksum @CHECKSUM@
 *   provenance: @PROVENANCE@
 * Load it in place: ariadne_planner_create(@SYMBOL@, @SYMBOL@_size, ...)
 * (ariadne/ariadne.h); the planner reads the array for as long as it lives. */
)";

constexpr char kExportHeader[] = R"(#ifndef @GUARD@
#define @GUARD@

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The model file's bytes, 64-byte aligned, and their count. */
extern const unsigned char @SYMBOL@[];
extern const size_t @SYMBOL@_size;

#ifdef __cplusplus
}  /* extern "C" */
#endif

#endif  /* @GUARD@ */
)";

// The header comes first: compiled as C++, its extern "C" declarations give
// the const definitions below external C linkage (a namespace-scope const
// would otherwise be internal to this file).
constexpr char kExportSourceHead[] = R"(#include "@HEADER@"

/* Model::Load (ariadne/model.h) reads the flatbuffer in place, so the
 * array must be at least 4-byte aligned, 16 for the schema's tensor data
 * (force_align: 16 in schema/model.fbs); 64 also starts it on a cache
 * line. Without an alignment the compiler may place it at any byte. */
#if defined(__cplusplus) && __cplusplus >= 201103L
#define ARIADNE_MODEL_ALIGN alignas(64)
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define ARIADNE_MODEL_ALIGN _Alignas(64)
#elif defined(__GNUC__) || defined(__clang__)
#define ARIADNE_MODEL_ALIGN __attribute__((aligned(64)))
#else
#error "no 64-byte alignment for the model array on this compiler: add one"
#endif

ARIADNE_MODEL_ALIGN const unsigned char @SYMBOL@[@BYTES@] = {
)";

constexpr char kExportSourceTail[] = R"(};
const size_t @SYMBOL@_size = sizeof @SYMBOL@;

#undef ARIADNE_MODEL_ALIGN
)";

struct FillValue {
  std::string_view key;
  std::string value;
};

// `text` with each @KEY@ of `values` replaced, in one pass (a value that
// holds "@...@" stays as it is).
std::string Fill(std::string_view text, std::initializer_list<FillValue> values) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const FillValue* match = nullptr;
    if (text[i] == '@') {
      for (const FillValue& v : values) {
        if (text.substr(i + 1, v.key.size() + 1) == std::string(v.key) + "@") match = &v;
      }
    }
    if (match == nullptr) {
      out += text[i++];
    } else {
      out += match->value;
      i += match->key.size() + 2;
    }
  }
  return out;
}

// The 16-bytes-a-line hex initialiser of `bytes`: "  0x24, 0x00, ...,\n".
std::string HexLines(std::span<const uint8_t> bytes) {
  constexpr char kHex[] = "0123456789abcdef";
  constexpr size_t kPerLine = 16;
  std::string text;
  text.reserve(bytes.size() * 6 + bytes.size() / kPerLine * 2 + 4);
  for (size_t i = 0; i < bytes.size(); ++i) {
    text += i % kPerLine == 0 ? "  0x" : " 0x";
    text += kHex[bytes[i] >> 4];
    text += kHex[bytes[i] & 0xf];
    text += ',';
    if (i % kPerLine == kPerLine - 1 || i + 1 == bytes.size()) text += '\n';
  }
  return text;
}

// The two files' text; the same model, names and symbol give the same bytes.
struct ExportedFiles {
  std::string header;
  std::string source;
};

ExportedFiles ExportFiles(const std::string& model_path, const LoadedModel& loaded,
                          const std::string& header_name, const std::string& source_name,
                          const std::string& symbol) {
  const schema::Model& fb = *schema::GetModel(loaded.bytes.data());  // Verified by Load().
  char checksum[24];
  std::snprintf(checksum, sizeof checksum, "0x%016llx",
                static_cast<unsigned long long>(fb.checksum()));
  std::string guard = "ARIADNE_EXPORT_" + symbol + "_H_";
  std::transform(guard.begin(), guard.end(), guard.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  const std::string model = CommentText(FileName(model_path));
  const std::string bytes = std::to_string(loaded.bytes.size());
  const auto comment = [&](const std::string& file) {
    return Fill(kExportComment, {{"FILE", CommentText(file)},
                                 {"MODEL", model},
                                 {"BYTES", bytes},
                                 {"VERSION", std::to_string(fb.schema_version())},
                                 {"CHECKSUM", checksum},
                                 {"PROVENANCE", ProvenanceLine(fb)},
                                 {"SYMBOL", symbol}});
  };
  ExportedFiles files;
  files.header = comment(header_name) + Fill(kExportHeader, {{"GUARD", guard}, {"SYMBOL", symbol}});
  files.source =
      comment(source_name) +
      Fill(kExportSourceHead, {{"HEADER", header_name}, {"SYMBOL", symbol}, {"BYTES", bytes}}) +
      HexLines(loaded.bytes) + Fill(kExportSourceTail, {{"SYMBOL", symbol}});
  return files;
}

bool WriteText(const std::string& path, const std::string& text, std::string* error) {
  return WriteFileBytes(path, {reinterpret_cast<const uint8_t*>(text.data()), text.size()}, error);
}

int ExportC(const ExportCArgs& args) {
  namespace fs = std::filesystem;
  const fs::path source_path(args.out);
  if (source_path.extension() != ".c" || source_path.stem().empty()) {
    throw cli::UsageError("export-c: --out must name a .c file (the .h goes beside it)");
  }
  const fs::path header_path = fs::path(source_path).replace_extension(".h");
  cli::CheckOutputPaths({{"M.ariadne", args.model}}, {{"--out", source_path.string()},
                                                      {"--out's header", header_path.string()}});

  LoadedModel loaded;
  std::string error;
  if (!LoadModel(args.model, &loaded, &error)) return Fail(error);
  if (!CheckForwardPasses(args.model, loaded.model, /*report=*/false)) {
    return Fail(args.model + ": fails validate's forward pass; not exported");
  }

  const std::string symbol = args.name.empty() ? DefaultSymbol(args.model) : args.name;
  const ExportedFiles files = ExportFiles(args.model, loaded, header_path.filename().string(),
                                          source_path.filename().string(), symbol);
  if (!WriteText(header_path.string(), files.header, &error) ||
      !WriteText(source_path.string(), files.source, &error)) {
    return Fail(error);
  }
  std::printf("wrote %s and %s: %s[%zu], %s_size\n", source_path.string().c_str(),
              header_path.string().c_str(), symbol.c_str(), loaded.bytes.size(), symbol.c_str());
  return 0;
}

// One case of the shared network_cases.json format.
struct Case {
  std::string label;
  Graph graph;
  std::vector<int> neighbor_list;
  std::vector<double> expected_logp;
  std::vector<double> expected_q;
};

// Empty when the fields of `parsed` (read from `c`) agree with each other,
// else the first that does not, by name: the recorded node count and
// padding, each node's neighbour list starting at the node itself (entry 0,
// which the network masks), and neighbor_list, which must be the current
// node's list padded with 0, naming nodes of the graph.
std::string CaseProblem(const nlohmann::json& c, const Case& parsed, int k) {
  const Graph& g = parsed.graph;
  const std::string nodes = std::to_string(g.node_count);
  if (c.contains("n_nodes") && c.at("n_nodes").get<int64_t>() != g.node_count) {
    return "n_nodes is " + c.at("n_nodes").dump() + ", node_inputs has " + nodes + " nodes";
  }
  const nlohmann::json& padded_to = c.at("padded_to");
  if (!padded_to.is_null() && padded_to.get<int64_t>() < g.node_count) {
    return "padded_to " + padded_to.dump() + " is below the " + nodes + " nodes";
  }
  for (int i = 0; i < g.node_count; ++i) {
    if (g.neighbors[size_t(i) * k] != i) {
      return "node_neighbors[" + std::to_string(i) + "] does not start with node " +
             std::to_string(i) + " itself";
    }
  }
  for (int j = 0; j < k; ++j) {
    const int node = parsed.neighbor_list[j];
    if (node < 0 || node >= g.node_count) {
      return "neighbor_list[" + std::to_string(j) + "] is node " + std::to_string(node) +
             ", past the " + nodes + " nodes";
    }
  }
  const int32_t* row = g.neighbors.data() + size_t(g.current) * k;
  std::vector<int> padded(k, 0);
  std::copy(row, row + g.counts[g.current], padded.begin());
  if (padded != parsed.neighbor_list) {
    return "neighbor_list is not node_neighbors[current_index] padded with 0";
  }
  return "";
}

// Reads case `index` of a cases file for a network with `k` actions. The JSON
// accessors throw nlohmann::json::exception on a missing key or a wrong type;
// the caller turns that into a message.
bool ParseCase(const nlohmann::json& c, size_t index, int k, Case* out, std::string* error) {
  out->label = "case " + std::to_string(index) + " " + c.at("map").get<std::string>() + " step " +
               std::to_string(c.at("step").get<int>()) + " padded_to " +
               (c.at("padded_to").is_null() ? std::string("none") : c.at("padded_to").dump());
  const auto fail = [&](const std::string& what) {
    *error = out->label + ": " + what;
    return false;
  };
  Graph& g = out->graph;
  const nlohmann::json& inputs = c.at("node_inputs");
  const nlohmann::json& neighbors = c.at("node_neighbors");
  g.node_count = static_cast<int>(inputs.size());
  g.stride = k;
  g.current = c.at("current_index").get<int>();
  if (g.node_count == 0) return fail("no nodes");
  if (static_cast<int>(neighbors.size()) != g.node_count) {
    return fail("node_neighbors and node_inputs differ in length");
  }
  if (g.current < 0 || g.current >= g.node_count) return fail("current_index names no node");
  for (const nlohmann::json& row : inputs) {
    if (row.size() != size_t(kNodeFeatureDim)) return fail("a node input is not 4 values");
    for (const nlohmann::json& v : row) g.features.push_back(v.get<float>());
  }
  g.neighbors.assign(size_t(g.node_count) * k, 0);
  g.counts.assign(g.node_count, 0);
  for (int i = 0; i < g.node_count; ++i) {
    const nlohmann::json& row = neighbors[i];
    if (row.empty() || row.size() > size_t(k)) {
      return fail("a neighbour list is empty or longer than k");
    }
    for (size_t j = 0; j < row.size(); ++j) {
      const int node = row[j].get<int>();
      if (node < 0 || node >= g.node_count) return fail("a neighbour names no node");
      g.neighbors[size_t(i) * k + j] = node;
    }
    g.counts[i] = static_cast<uint8_t>(row.size());
  }
  out->neighbor_list = c.at("neighbor_list").get<std::vector<int>>();
  out->expected_logp = c.at("expected_policy_logp").get<std::vector<double>>();
  out->expected_q = c.at("expected_q").get<std::vector<double>>();
  if (out->neighbor_list.size() != size_t(k) || out->expected_logp.size() != size_t(k) ||
      out->expected_q.size() != size_t(k)) {
    return fail("neighbor_list, expected_policy_logp and expected_q must have k entries");
  }
  const std::string problem = CaseProblem(c, *out, k);
  return problem.empty() || fail(problem);
}

bool ReadCases(const std::string& path, int k, std::vector<Case>* cases, std::string* error) {
  std::vector<uint8_t> text;
  if (!ReadFileBytes(path, &text, error)) return false;
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) {
    *error = path + " is not valid JSON";
    return false;
  }
  try {
    const nlohmann::json& list = doc.at("cases");
    for (size_t i = 0; i < list.size(); ++i) {
      Case c;
      if (!ParseCase(list[i], i, k, &c, error)) return false;
      cases->push_back(std::move(c));
    }
  } catch (const nlohmann::json::exception& e) {
    *error = path + ": not a network cases file (" + e.what() + ")";
    return false;
  }
  if (cases->empty()) {
    *error = path + " holds no cases";
    return false;
  }
  return true;
}

// max(a, b), except that a NaN in either wins: std::max(0.0, NaN) is 0, which
// would read a NaN output as a perfect match.
double MaxKeepingNaN(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::numeric_limits<double>::quiet_NaN();
  return std::max(a, b);
}

int RunCases(const RunArgs& args) {
  LoadedModel loaded;
  std::string error;
  if (!LoadModel(args.model, &loaded, &error)) return Fail(error);
  const Model& model = loaded.model;
  const int k = model.network().k;
  std::vector<Case> cases;
  if (!ReadCases(args.cases, k, &cases, &error)) return Fail(error);

  int max_nodes = 1;
  for (const Case& c : cases) max_nodes = std::max(max_nodes, c.graph.node_count);
  planning::AttentionNetwork policy;
  planning::AttentionNetwork critic;
  if (const Status s = policy.Init(model, NetworkRole::kPolicy, max_nodes); !s.ok()) {
    return Fail(std::string("policy init: ") + s.message());
  }
  if (model.has_critic()) {
    if (const Status s = critic.Init(model, NetworkRole::kCritic, max_nodes); !s.ok()) {
      return Fail(std::string("critic init: ") + s.message());
    }
  }

  double max_policy = 0.0;
  double max_q = 0.0;
  double max_rel_q = 0.0;
  int inconsistent = 0;
  int not_finite = 0;  // Cases with a NaN or infinite error: failures, never matches.
  for (const Case& c : cases) {
    const planning::GraphInput input = c.graph.input();
    // The published mask: entry 0 (the node itself) and every entry naming node 0.
    std::vector<uint8_t> mask(k);
    for (int j = 0; j < k; ++j) mask[j] = j == 0 || c.neighbor_list[j] == 0;
    std::string notes;  // ParseCase() checked neighbor_list against node_neighbors.

    if (const Status s = policy.Forward(input); !s.ok()) {
      return Fail(c.label + ": policy forward: " + s.message());
    }
    if (!std::equal(mask.begin(), mask.end(), policy.action_mask().begin())) {
      notes += " [the network's action mask differs from the case's]";
      ++inconsistent;
    }
    double policy_error = 0.0;
    for (int j = 0; j < k; ++j) {
      if (mask[j]) continue;
      policy_error =
          MaxKeepingNaN(policy_error, std::abs(policy.log_probs()[j] - c.expected_logp[j]));
    }
    max_policy = MaxKeepingNaN(max_policy, policy_error);
    bool finite = std::isfinite(policy_error);
    char text[160];
    std::snprintf(text, sizeof(text), " nodes %d: policy max_abs_error=%.3e", c.graph.node_count,
                  policy_error);
    std::string line = c.label + text;

    if (model.has_critic()) {
      if (const Status s = critic.Forward(input); !s.ok()) {
        return Fail(c.label + ": critic forward: " + s.message());
      }
      double q_error = 0.0;
      double largest_q = 0.0;
      for (int j = 0; j < k; ++j) {
        largest_q = std::max(largest_q, std::abs(c.expected_q[j]));
        if (mask[j]) continue;
        q_error = MaxKeepingNaN(q_error, std::abs(critic.q_values()[j] - c.expected_q[j]));
      }
      const double rel = largest_q > 0.0 ? q_error / largest_q : q_error;
      max_q = MaxKeepingNaN(max_q, q_error);
      max_rel_q = MaxKeepingNaN(max_rel_q, rel);
      finite = finite && std::isfinite(q_error) && std::isfinite(rel);
      std::snprintf(text, sizeof(text), " q max_abs_error=%.3e rel=%.3e (largest |Q| %.3f)",
                    q_error, rel, largest_q);
      line += text;
    }
    if (!finite) {
      notes += " [an output or its error is NaN or infinite]";
      ++not_finite;
    }
    std::printf("%s%s\n", line.c_str(), notes.c_str());
  }
  if (not_finite > 0) {
    std::fprintf(stderr,
                 "ariadne-model: error: %s: %d cases with a NaN or infinite output or error (see "
                 "the case lines)\n",
                 args.cases.c_str(), not_finite);
  }
  if (inconsistent > 0) {
    std::fprintf(stderr,
                 "ariadne-model: error: %d cases whose mask differs from the network's (see "
                 "the case lines)\n",
                 inconsistent);
  }
  if (model.has_critic()) {
    std::printf("max_abs_error_policy=%.6e max_abs_error_q=%.6e max_rel_error_q=%.6e\n", max_policy,
                max_q, max_rel_q);
  } else {
    std::printf("max_abs_error_policy=%.6e max_abs_error_q=n/a max_rel_error_q=n/a\n", max_policy);
  }
  return inconsistent > 0 || not_finite > 0 ? 1 : 0;
}

int Main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  CLI::App app;
  cli::SetUpApp(app, cli::RepeatedOption::kError);
  app.require_subcommand(0, 1);

  ImportArgs import_args;
  CLI::App* import_cmd = app.add_subcommand("import");
  import_cmd->add_option("--policy-weights", import_args.policy_weights)->check(cli::NonEmpty());
  import_cmd->add_option("--critic-weights", import_args.critic_weights)->check(cli::NonEmpty());
  import_cmd->add_option("--pth", import_args.pth)->check(cli::NonEmpty());
  import_cmd->add_option("--critic-pth", import_args.critic_pth)->check(cli::NonEmpty());
  import_cmd->add_option("--out", import_args.out)->required()->check(cli::NonEmpty());

  std::string inspect_path;
  CLI::App* inspect_cmd = app.add_subcommand("inspect");
  inspect_cmd->add_option("M.ariadne", inspect_path)->required()->check(cli::NonEmpty());

  std::string validate_path;
  CLI::App* validate_cmd = app.add_subcommand("validate");
  validate_cmd->add_option("M.ariadne", validate_path)->required()->check(cli::NonEmpty());

  RunArgs run_args;
  CLI::App* run_cmd = app.add_subcommand("run");
  run_cmd->add_option("--model", run_args.model)->required()->check(cli::NonEmpty());
  run_cmd->add_option("--cases", run_args.cases)->required()->check(cli::NonEmpty());

  InitArgs init_args;
  CLI::App* init_cmd = app.add_subcommand("init");
  cli::AddSeedOption(*init_cmd, "--seed", &init_args.seed)->required();
  init_cmd->add_option("--out", init_args.out)->required()->check(cli::NonEmpty());
  init_cmd->add_flag("--scale-free", init_args.scale_free,
                     "the scale-free observation (sim::ScaleFreeObservation()), for maps of any "
                     "size");

  QuantizeArgs quantize_args;
  CLI::App* quantize_cmd = app.add_subcommand("quantize");
  quantize_cmd->add_option("M.ariadne", quantize_args.model)->required()->check(cli::NonEmpty());
  quantize_cmd->add_option("--dtype", quantize_args.dtype)
      ->required()
      ->check(CLI::IsMember({"int8", "bf16"}));
  quantize_cmd->add_option("--keep-float32", quantize_args.keep_float32)->check(cli::NonEmpty());
  quantize_cmd->add_option("--out", quantize_args.out)->required()->check(cli::NonEmpty());

  ExportCArgs export_c_args;
  CLI::App* export_c_cmd = app.add_subcommand("export-c");
  export_c_cmd->add_option("M.ariadne", export_c_args.model)->required()->check(cli::NonEmpty());
  export_c_cmd->add_option("--out", export_c_args.out)->required()->check(cli::NonEmpty());
  export_c_cmd->add_option("--name", export_c_args.name)->check(CIdentifier());

  if (!cli::ParseCommandLine(app, argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (import_cmd->parsed()) return Import(import_args);
  if (inspect_cmd->parsed()) return Inspect(inspect_path);
  if (validate_cmd->parsed()) return Validate(validate_path);
  if (run_cmd->parsed()) return RunCases(run_args);
  if (init_cmd->parsed()) return Init(init_args);
  if (quantize_cmd->parsed()) return Quantize(quantize_args);
  if (export_c_cmd->parsed()) return ExportC(export_c_args);
  throw cli::UsageError("no command given");
}

}  // namespace
}  // namespace ariadne::tools

int main(int argc, char** argv) {
  using namespace ariadne::tools;
  return ariadne::cli::ToolMain("ariadne-model", kUsage, [&] { return Main(argc, argv); });
}
