// A model file: the attention networks' architecture, the observation
// settings they were trained with, their weights and their provenance, in the
// flatbuffers schema schema/model.fbs.
//
// Load() verifies the buffer once (flatbuffers Verifier, schema version,
// every tensor present with the shape the architecture implies, finite
// values, checksum) and then reads the weights in place: the caller's bytes
// must stay alive and unchanged, and 4-byte aligned, for as long as the Model
// and any network bound to it are used.
#ifndef ARIADNE_MODEL_H_
#define ARIADNE_MODEL_H_

#include <cstddef>
#include <cstdint>
#include <span>

#include "ariadne/observation_config.h"
#include "ariadne/status.h"

namespace ariadne {

namespace schema {
struct Model;
}  // namespace schema

// Files with a schema_version above this are rejected; older or equal are read.
inline constexpr uint32_t kModelSchemaVersion = 3;
// The version that added the scale-free fields (Observation.lattice_spacing,
// robot_relative_coords). A file that uses neither says version 1, which
// runtimes before them read alike.
inline constexpr uint32_t kScaleFreeSchemaVersion = 2;
// The version that added quantised weights (Int8 with per-channel scales,
// BFloat16); a file whose tensors are all Float32 says an older one.
inline constexpr uint32_t kQuantisedSchemaVersion = 3;

// Sizes of the published network (../shared/docs/reference-setting.md, "Network").
struct NetworkConfig {
  int input_dim = 4;
  int embedding_dim = 128;  // d.
  int heads = 8;            // d must be a multiple of heads.
  int encoder_layers = 6;
  int decoder_layers = 1;
  int feed_forward_dim = 512;
  int k = 20;               // Neighbour list length, the action count.
  int max_nodes = 360;      // Node padding used in training.
  float tanh_clip = 10.0f;  // Pointer logits are tanh_clip * tanh(q . k / sqrt(d)).

  Status Validate() const;
  friend bool operator==(const NetworkConfig&, const NetworkConfig&) = default;
};

enum class NetworkRole : uint8_t {
  kPolicy = 0,  // PolicyNet: log-probabilities over the current node's neighbours.
  kCritic = 1,  // QNet: one Q value per neighbour.
};

inline constexpr int kMaxTensorRank = 4;
inline constexpr int kMaxTensorName = 80;

// The element types of a tensor's data (schema/model.fbs, DType).
enum class TensorType : uint8_t {
  kFloat32 = 0,
  kInt8 = 2,      // Symmetric, one scale per output channel.
  kBFloat16 = 3,  // The top 16 bits of a float32.
};

// Which output channel each element of a weight feeds, for the per-channel
// scales of an int8 weight: how the network multiplies by it.
enum class ChannelLayout : uint8_t {
  kNone,         // Biases and LayerNorm: not quantisable, kept in float32.
  kRows,         // nn.Linear [out][in]: channel = the row.
  kColumns,      // Used as x W ([in][out]; the attention output [heads][head_dim][d] as
                 // (heads head_dim) x d): channel = the last index.
  kHeadColumns,  // Per-head projections [heads][in][head_dim]: channel = h head_dim + t.
};

// A tensor read in place; data is null when absent. `data` is the values of a
// float32 tensor (null for a quantised one); `raw` is the stored elements of
// `type` whatever it is, and `channel_scales` an int8 tensor's scales.
struct TensorView {
  const float* data = nullptr;
  int rank = 0;
  int32_t shape[kMaxTensorRank] = {};
  TensorType type = TensorType::kFloat32;
  const void* raw = nullptr;
  const float* channel_scales = nullptr;
  size_t size() const;  // The product of shape; 0 when raw is null.
};

// One tensor a network needs: its PyTorch state_dict name and shape, and how
// its elements map to output channels.
struct TensorSpec {
  char name[kMaxTensorName] = {};
  int rank = 0;
  int32_t shape[kMaxTensorRank] = {};
  ChannelLayout layout = ChannelLayout::kNone;
};

// The output channels of a weight of `spec` (0 for ChannelLayout::kNone), and
// the channel of its element `index` in row-major order.
int64_t OutputChannelCount(const TensorSpec& spec);
int64_t OutputChannel(const TensorSpec& spec, size_t index);
// The input that element `index` reads (0 for ChannelLayout::kNone): with
// OutputChannel(), its place in [out][in] rows, as the quantised products
// take a weight.
int64_t InputOfElement(const TensorSpec& spec, size_t index);

// The float32 values of `view` (any type; `spec` its tensor's) into
// out[0, view.size()): int8 scaled by its channel's scale, bfloat16 widened.
void DequantiseTensor(const TensorView& view, const TensorSpec& spec, float* out);

// The tensors a network of `role` with `config` consists of, in the
// state_dict's order: index in [0, ExpectedTensorCount()). The count is 0 and
// ExpectedTensor() fails (with config.Validate()'s status) for an invalid config.
int ExpectedTensorCount(const NetworkConfig& config, NetworkRole role);
Status ExpectedTensor(const NetworkConfig& config, NetworkRole role, int index, TensorSpec* out);

// Where a tensor sits in that order, for code that binds the tensors by
// index (the runtime network): the names and the order live in
// ExpectedTensor() alone. The head comes first, then the encoder's layers,
// the decoder's, and the two tail tensors (PolicyNet: pointer.w_query and
// pointer.w_key; QNet: q_values_layer.weight and .bias).
enum HeadTensor : int {
  kEmbeddingWeight,   // initial_embedding.weight
  kEmbeddingBias,     // initial_embedding.bias
  kProjectionWeight,  // current_embedding (policy) or action_embedding (critic) .weight
  kProjectionBias,
  kHeadTensors,
};
// One encoder or decoder layer's tensors, in order.
enum LayerTensor : int {
  kLayerWQuery,
  kLayerWKey,
  kLayerWValue,
  kLayerWOut,
  kLayerNorm1Weight,
  kLayerNorm1Bias,
  kLayerFeedForward0Weight,
  kLayerFeedForward0Bias,
  kLayerFeedForward2Weight,
  kLayerFeedForward2Bias,
  kLayerNorm2Weight,
  kLayerNorm2Bias,
  kTensorsPerLayer,
};
inline constexpr int kTailTensors = 2;
// The index of `tensor` of encoder layer `layer` (or decoder layer, with
// `decoder`), and of tail tensor `tail` in [0, kTailTensors).
int LayerTensorIndex(const NetworkConfig& config, bool decoder, int layer, LayerTensor tensor);
int TailTensorIndex(const NetworkConfig& config, int tail);

// FNV-1a (64 bit) over the raw bytes of every tensor of both networks, in file order.
uint64_t WeightsChecksum(std::span<const uint8_t> bytes, uint64_t seed = 0xcbf29ce484222325ull);
// One tensor's part of the model checksum, chained on `seed`: its data bytes,
// then an int8 tensor's channel scales (empty for the other types).
uint64_t TensorChecksum(std::span<const uint8_t> data, std::span<const float> channel_scales,
                        uint64_t seed);

class Model {
 public:
  Model() = default;

  // Verifies `bytes` and, when ok, keeps pointers into them: every TensorView
  // from tensor() and every AttentionNetwork bound to this Model read `bytes`
  // in place, so the caller must keep them alive, unchanged and 4-byte
  // aligned until this Model is destroyed or loaded again and no bound
  // network is used any more (tools read the verified bytes' provenance with
  // the schema's own accessor, schema::GetModel). Copying the Model copies
  // the pointers, not the bytes. A failed Load() leaves the Model unloaded,
  // holding no pointer into `bytes` (nor into a previously loaded buffer);
  // `bytes` is then only read during the call. Load() allocates nothing.
  Status Load(std::span<const uint8_t> bytes);

  bool loaded() const { return model_ != nullptr; }
  const NetworkConfig& network() const { return network_; }
  // The observation settings the model was trained with.
  const ObservationConfig& observation_config() const { return observation_; }
  // The lidar range in cells the belief was built with in training: a robot
  // with another sensor scales its map so that its range spans this many cells.
  int sensor_range() const { return sensor_range_; }
  bool has_critic() const { return has_critic_; }
  // The tensor called `name` (state_dict name) of `role`; data null if absent
  // or not loaded. A linear scan with string compares: for binding weights at
  // Init() time, not for hot paths.
  TensorView tensor(NetworkRole role, const char* name) const;
  // After a Load() that failed on a tensor (missing, unexpected, repeated,
  // wrong dtype, shape or size, not finite): its name; else "".
  const char* failed_tensor() const { return failed_tensor_; }

 private:
  const schema::Model* model_ = nullptr;
  NetworkConfig network_;
  ObservationConfig observation_;
  int sensor_range_ = 0;
  bool has_critic_ = false;
  char failed_tensor_[kMaxTensorName] = {};
};

}  // namespace ariadne

#endif  // ARIADNE_MODEL_H_
