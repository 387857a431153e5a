// Writing model files (schema/model.fbs) and reading the weight formats they
// are made from, for ariadne-model and the tests. Tools-side: allocates
// freely; every function reports failure as false plus a one-line message.
#ifndef ARIADNE_MODEL_IO_MODEL_WRITER_H_
#define ARIADNE_MODEL_IO_MODEL_WRITER_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/observation_config.h"
#include "model_io/named_tensor.h"

namespace ariadne::model_io {

// Where a model's weights come from (the schema's Provenance table).
struct Provenance {
  std::string trainer_version;  // Trainer or tool that made the weights.
  std::string config;           // The training configuration, e.g. JSON.
  uint64_t seed = 0;            // Training or initialisation seed.
  uint64_t steps = 0;           // Training steps behind the weights; 0 untrained.
  std::string created;          // ISO 8601 date, e.g. from IsoTimestampNow().
  std::string data;             // The maps trained on.
  std::string evaluation;       // Evaluation summary.
  std::string source;           // How the file was made, e.g. "init seed 1".
};

// Serialises a model file into `out`: `network` and `observation` (plus the
// lidar range `sensor_range` in cells and the cell encoding of cell_values.h),
// the `policy` tensors and, when `critic` is not empty, the critic tensors,
// each list reordered into ExpectedTensor() order, the checksum and
// `provenance`. Fails, naming the tensor, when a list is not exactly the
// network's tensors (a name missing, unknown or repeated, a wrong shape, data
// of the wrong size, a NaN or infinite value), and when the configs are
// invalid; as a last check the result must pass ariadne::Model::Load().
bool BuildModelFile(const NetworkConfig& network, const ObservationConfig& observation,
                    int sensor_range, const std::vector<NamedTensor>& policy,
                    const std::vector<NamedTensor>& critic, const Provenance& provenance,
                    std::vector<uint8_t>* out, std::string* error);

// A model file with every weight of both networks stored as `type` (int8 or
// bfloat16; ChannelLayout says which tensors are weights): int8 symmetric per
// output channel (scale = the channel's largest |w| / 127, values rounded to
// nearest and clamped to [-127, 127]), bfloat16 rounded to nearest even.
// Biases, LayerNorm and everything else are as in `in`, which must load; the
// result says schema_version 3 and its provenance source names the
// conversion, and it must pass ariadne::Model::Load() as a last check.
// Weights whose names start with one of `keep_float32` stay float32 (a
// mixed-precision file: the first and last layers are the usual ones).
// Fails on a tensor that is already quantised, naming it.
bool QuantiseModelFile(std::span<const uint8_t> in, TensorType type,
                       const std::vector<std::string>& keep_float32, std::vector<uint8_t>* out,
                       std::string* error);

// Reads a weights manifest in the shared fixture format
// (../shared/fixtures/reference/policy_weights.json):
//   {"dtype": "float32 little-endian" (or "float32"), "total_floats": N,
//    "tensors": [{"name", "shape", "offset_floats"}, ...]}
// with the values, float32 little-endian, in the file beside it with the
// extension .bin. Tensors come out in the manifest's order. Fails, with
// nothing in `out`, when total_floats is not the .bin file's size (however
// large the count) or a tensor's shape overflows or reaches past it.
bool ReadWeightsManifest(const std::string& json_path, std::vector<NamedTensor>* out,
                         std::string* error);

// The .bin file beside the manifest `json_path`: its extension made .bin.
std::string WeightsBinPath(const std::string& json_path);

// The same from the two files' bytes, already read (the file version reads
// them and calls this; the fuzzer calls it directly); `json_name` and
// `bin_name` name them in messages.
bool ReadWeightsManifest(std::span<const uint8_t> json, std::span<const uint8_t> bin,
                         const std::string& json_name, const std::string& bin_name,
                         std::vector<NamedTensor>* out, std::string* error);

// The sizes a PolicyNet or QNet state_dict implies: input_dim, embedding_dim,
// heads, feed_forward_dim and the encoder and decoder layer counts come from
// the tensors' names and shapes; k, max_nodes and tanh_clip, which no tensor
// records, are the published values of NetworkConfig{}. The names and the
// remaining shapes are checked later by BuildModelFile().
bool InferNetworkConfig(const std::vector<NamedTensor>& tensors, NetworkConfig* out,
                        std::string* error);

// The published initialisation of a `role` network (../shared/docs/reference-setting.md,
// "Network"): attention parameters (multiHeadAttention.*, pointer.*) uniform in
// [-1/sqrt(n), 1/sqrt(n)] with n their last dimension; nn.Linear weights [out,
// in] and biases uniform in [-1/sqrt(in), 1/sqrt(in)] (PyTorch's default,
// kaiming_uniform with a = sqrt(5)); LayerNorm weight 1, bias 0. Drawn from
// std::mt19937_64 seeded with `seed` (the critic with a different stream than
// the policy of the same seed), through a float conversion of our own, so the
// values are the same on every platform. `config` must be valid (an empty list
// otherwise).
std::vector<NamedTensor> InitTensors(const NetworkConfig& config, NetworkRole role, uint64_t seed);

// The current UTC time as "YYYY-MM-DDTHH:MM:SSZ".
std::string IsoTimestampNow();

// The largest file ReadFileBytes() reads: a model, weights file, .pth or
// checkpoint of the published sizes is tens of megabytes; a larger input is
// refused rather than allowed to exhaust memory.
inline constexpr uint64_t kMaxInputFileBytes = uint64_t{1} << 30;  // 1 GiB.

// Reads the whole file; fails with a one-line message naming `path` when it
// does not exist, is not a regular file (a directory, a device, a FIFO) or
// holds more than kMaxInputFileBytes. The bytes live in a std::vector's storage, which
// ::operator new aligns for std::max_align_t (16 bytes on x86-64 and aarch64,
// 8 on armhf), enough for Model::Load() (4 bytes); the kernels read the
// schema's 16-byte aligned tensors with unaligned loads, so 8 is enough too.
bool ReadFileBytes(const std::string& path, std::vector<uint8_t>* out, std::string* error);

// Reads the model file at `path` into `bytes` and loads `model` from them
// (which then reads `bytes` in place: keep them alive). The message says the
// path, what is wrong and, for a bad tensor, its name.
bool LoadModelFile(const std::string& path, std::vector<uint8_t>* bytes, Model* model,
                   std::string* error);

// Writes `bytes` to `path`, replacing the file.
bool WriteFileBytes(const std::string& path, std::span<const uint8_t> bytes, std::string* error);

}  // namespace ariadne::model_io

#endif  // ARIADNE_MODEL_IO_MODEL_WRITER_H_
