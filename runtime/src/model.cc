#include "ariadne/model.h"

#include <bit>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>

#include "ariadne/cell_values.h"
#include "ariadne/observation_builder.h"
#include "ariadne/schema/model_generated.h"
#include "schema/config_fields.h"

// Load() refuses trailing bytes by the extent the verifier tracks.
#ifndef FLATBUFFERS_TRACK_VERIFIER_BUFFER_SIZE
#error "build with FLATBUFFERS_TRACK_VERIFIER_BUFFER_SIZE (ariadne::schema sets it)"
#endif

namespace ariadne {
namespace {

constexpr size_t kLargestAlignment = 16;  // schema/model.fbs: Tensor.data's force_align.

bool TrailingBytesArePadding(std::span<const uint8_t> bytes, size_t extent) {
  if (extent > bytes.size()) return false;
  if (extent == bytes.size()) return true;
  if (bytes.size() - extent >= kLargestAlignment || bytes.size() % kLargestAlignment != 0) {
    return false;
  }
  for (size_t i = extent; i < bytes.size(); ++i) {
    if (bytes[i] != 0) return false;
  }
  return true;
}

// Weights are read in place as float, so the file's little-endian values must be native.
static_assert(std::endian::native == std::endian::little,
              "model files hold little-endian floats that the runtime reads in place");

constexpr uint64_t kFnvPrime = 0x100000001b3ull;
// The root offset and the file identifier.
constexpr size_t kMinModelBytes =
    sizeof(flatbuffers::uoffset_t) + flatbuffers::kFileIdentifierLength;

void SetSpec(TensorSpec* out, const char* prefix, int layer, const char* suffix,
             std::initializer_list<int32_t> shape, ChannelLayout layout = ChannelLayout::kNone) {
  out->layout = layout;
  if (layer >= 0) {
    std::snprintf(out->name, sizeof(out->name), "%s%d.%s", prefix, layer, suffix);
  } else {
    std::snprintf(out->name, sizeof(out->name), "%s%s", prefix, suffix);
  }
  out->rank = static_cast<int>(shape.size());
  int i = 0;
  for (const int32_t dim : shape) out->shape[i++] = dim;
}

// Tensor `index` in [0, kTensorsPerLayer) of an encoder or decoder layer (the
// published EncoderLayer / DecoderLayer, which share one layout).
void SetLayerSpec(const NetworkConfig& c, const char* prefix, int layer, int index,
                  TensorSpec* out) {
  const int32_t d = c.embedding_dim;
  const int32_t h = c.heads;
  const int32_t head_dim = d / h;
  const int32_t ff = c.feed_forward_dim;
  switch (index) {
    case kLayerWQuery:
      return SetSpec(out, prefix, layer, "multiHeadAttention.w_query", {h, d, head_dim},
                     ChannelLayout::kHeadColumns);
    case kLayerWKey:
      return SetSpec(out, prefix, layer, "multiHeadAttention.w_key", {h, d, head_dim},
                     ChannelLayout::kHeadColumns);
    case kLayerWValue:
      return SetSpec(out, prefix, layer, "multiHeadAttention.w_value", {h, d, head_dim},
                     ChannelLayout::kHeadColumns);
    case kLayerWOut:
      return SetSpec(out, prefix, layer, "multiHeadAttention.w_out", {h, head_dim, d},
                     ChannelLayout::kColumns);
    case kLayerNorm1Weight:
      return SetSpec(out, prefix, layer, "normalization1.normalizer.weight", {d});
    case kLayerNorm1Bias:
      return SetSpec(out, prefix, layer, "normalization1.normalizer.bias", {d});
    case kLayerFeedForward0Weight:
      return SetSpec(out, prefix, layer, "feedForward.0.weight", {ff, d}, ChannelLayout::kRows);
    case kLayerFeedForward0Bias:
      return SetSpec(out, prefix, layer, "feedForward.0.bias", {ff});
    case kLayerFeedForward2Weight:
      return SetSpec(out, prefix, layer, "feedForward.2.weight", {d, ff}, ChannelLayout::kRows);
    case kLayerFeedForward2Bias:
      return SetSpec(out, prefix, layer, "feedForward.2.bias", {d});
    case kLayerNorm2Weight:
      return SetSpec(out, prefix, layer, "normalization2.normalizer.weight", {d});
    default:
      return SetSpec(out, prefix, layer, "normalization2.normalizer.bias", {d});
  }
}

bool IsFinite(const uint8_t* bytes) {
  uint32_t bits;
  std::memcpy(&bits, bytes, sizeof(bits));
  return (bits & 0x7f800000u) != 0x7f800000u;
}

using TensorVector = flatbuffers::Vector<flatbuffers::Offset<schema::Tensor>>;

// The tensor of `tensors` called `name`: `tensors[hint]` when it is (files
// written in state_dict order), else the first match; null when none.
const schema::Tensor* FindTensor(const TensorVector& tensors, const char* name, int hint) {
  if (hint < static_cast<int>(tensors.size()) &&
      std::strcmp(tensors.Get(hint)->name()->c_str(), name) == 0) {
    return tensors.Get(hint);
  }
  for (const schema::Tensor* t : tensors) {
    if (std::strcmp(t->name()->c_str(), name) == 0) return t;
  }
  return nullptr;
}

// Checks a tensor's stored elements against its spec: the data size its type
// and `values` imply, and for the quantised types that the tensor is a weight
// (biases and LayerNorm stay float32) with valid scales.
Status CheckElements(const schema::Tensor& t, const TensorSpec& spec, size_t values) {
  const flatbuffers::Vector<float>* scales = t.channel_scales();
  const bool has_scales = scales != nullptr && scales->size() > 0;
  size_t element_bytes = 0;
  switch (t.dtype()) {
    case schema::DType::Float32:
      element_bytes = sizeof(float);
      break;
    case schema::DType::Int8:
      element_bytes = 1;
      break;
    case schema::DType::BFloat16:
      element_bytes = 2;
      break;
    default:
      return Status(StatusCode::kInvalidArgument,
                    "model tensor dtype is not Float32, Int8 or BFloat16");
  }
  // The verifier checked that `data` lies inside the buffer and that its
  // length prefix is 4-byte aligned; the values follow the prefix, so with a
  // 4-byte aligned buffer float32 values are float-aligned too.
  ARIADNE_ENSURE(t.data() != nullptr && t.data()->size() == values * element_bytes, kDataLoss,
                 "model tensor data size does not match its shape and dtype");
  const bool quantised = t.dtype() != schema::DType::Float32;
  ARIADNE_ENSURE(!quantised || spec.layout != ChannelLayout::kNone, kInvalidArgument,
                 "model tensor is quantised but is a bias or LayerNorm parameter (float32 only)");
  if (t.dtype() != schema::DType::Int8) {
    ARIADNE_ENSURE(!has_scales && t.scale() == 0.0f && t.zero_point() == 0, kInvalidArgument,
                   "model tensor that is not int8 has quantisation scales or a zero point");
    return Status::Ok();
  }
  ARIADNE_ENSURE(t.zero_point() == 0, kInvalidArgument,
                 "model int8 tensor zero_point must be 0 (the weights are symmetric)");
  ARIADNE_ENSURE(t.scale() == 0.0f, kInvalidArgument,
                 "model int8 tensor has a per-tensor scale; its scales are channel_scales");
  ARIADNE_ENSURE(has_scales && static_cast<int64_t>(scales->size()) == OutputChannelCount(spec),
                 kDataLoss, "model int8 tensor has not one channel scale per output channel");
  for (const float scale : *scales) {
    // Written so that NaN fails too.
    ARIADNE_ENSURE(scale > 0.0f && scale <= std::numeric_limits<float>::max(), kDataLoss,
                   "model int8 tensor has a zero, negative, NaN or infinite channel scale");
  }
  return Status::Ok();
}

// Checks that `tensors` holds exactly the tensors of `role`, each with the
// expected shape, a data size that fits its type, finite values and valid
// scales, and chains their data (and an int8 tensor's scales) into
// `checksum` in file order. On failure `culprit` names the tensor.
Status CheckTensors(const NetworkConfig& config, NetworkRole role, const TensorVector& tensors,
                    uint64_t* checksum, char (&culprit)[kMaxTensorName]) {
  auto name = [&](const char* text) { std::snprintf(culprit, sizeof culprit, "%s", text); };
  const bool policy = role == NetworkRole::kPolicy;
  const int count = ExpectedTensorCount(config, role);
  for (int i = 0; i < count; ++i) {
    TensorSpec spec;
    ARIADNE_RETURN_IF_ERROR(ExpectedTensor(config, role, i, &spec));
    const schema::Tensor* t = FindTensor(tensors, spec.name, i);
    name(spec.name);
    if (t == nullptr) {
      return policy ? Status(StatusCode::kDataLoss, "model is missing a policy tensor")
                    : Status(StatusCode::kDataLoss,
                             "model is missing a critic tensor (a critic must be complete or "
                             "absent)");
    }
    const flatbuffers::Vector<int32_t>* shape = t->shape();
    ARIADNE_ENSURE(shape != nullptr && static_cast<int>(shape->size()) == spec.rank, kDataLoss,
                   "model tensor has the wrong shape");
    size_t values = 1;
    for (int dim = 0; dim < spec.rank; ++dim) {
      ARIADNE_ENSURE(shape->Get(dim) == spec.shape[dim], kDataLoss,
                     "model tensor has the wrong shape");
      values *= static_cast<size_t>(spec.shape[dim]);
    }
    ARIADNE_RETURN_IF_ERROR(CheckElements(*t, spec, values));
  }
  // Every expected name was found and the names are distinct, so an equal
  // count means the file holds nothing else.
  if (static_cast<int>(tensors.size()) != count) {
    // Name the first tensor that is not expected, or the first repeated one.
    culprit[0] = '\0';
    for (int i = 0; i < static_cast<int>(tensors.size()) && culprit[0] == '\0'; ++i) {
      const char* text = tensors.Get(i)->name()->c_str();
      bool known = false;
      for (int e = 0; e < count && !known; ++e) {
        TensorSpec spec;
        known = ExpectedTensor(config, role, e, &spec).ok() && std::strcmp(spec.name, text) == 0;
      }
      for (int j = 0; j < i && known; ++j) known = std::strcmp(tensors.Get(j)->name()->c_str(), text) != 0;
      if (!known) name(text);
    }
    return policy
               ? Status(StatusCode::kDataLoss, "model has an unexpected or duplicate policy tensor")
               : Status(StatusCode::kDataLoss,
                        "model has an unexpected or duplicate critic tensor");
  }
  culprit[0] = '\0';
  for (const schema::Tensor* t : tensors) {
    name(t->name()->c_str());
    const flatbuffers::Vector<uint8_t>& data = *t->data();
    if (t->dtype() == schema::DType::Float32) {
      for (size_t offset = 0; offset < data.size(); offset += sizeof(float)) {
        ARIADNE_ENSURE(IsFinite(data.data() + offset), kDataLoss,
                       "model tensor holds a NaN or infinite value");
      }
    } else if (t->dtype() == schema::DType::BFloat16) {
      for (size_t offset = 0; offset < data.size(); offset += 2) {
        const uint32_t bits = uint32_t{data[offset]} | uint32_t{data[offset + 1]} << 8;
        ARIADNE_ENSURE((bits & 0x7f80u) != 0x7f80u, kDataLoss,
                       "model bfloat16 tensor holds a NaN or infinite value");
      }
    }
    const flatbuffers::Vector<float>* scales = t->channel_scales();
    *checksum =
        TensorChecksum({data.data(), data.size()},
                       scales == nullptr ? std::span<const float>()
                                         : std::span<const float>(scales->data(), scales->size()),
                       *checksum);
  }
  culprit[0] = '\0';
  return Status::Ok();
}

}  // namespace

Status NetworkConfig::Validate() const {
  ARIADNE_ENSURE(input_dim >= 1 && input_dim <= 64, kInvalidArgument,
                 "network input_dim must be in [1, 64]");
  ARIADNE_ENSURE(embedding_dim >= 1 && embedding_dim <= 4096, kInvalidArgument,
                 "network embedding_dim must be in [1, 4096]");
  ARIADNE_ENSURE(heads >= 1 && heads <= embedding_dim, kInvalidArgument,
                 "network heads must be in [1, embedding_dim]");
  ARIADNE_ENSURE(embedding_dim % heads == 0, kInvalidArgument,
                 "network embedding_dim must be a multiple of heads");
  ARIADNE_ENSURE(encoder_layers >= 0 && encoder_layers <= 64, kInvalidArgument,
                 "network encoder_layers must be in [0, 64]");
  ARIADNE_ENSURE(decoder_layers >= 1 && decoder_layers <= 64, kInvalidArgument,
                 "network decoder_layers must be in [1, 64]");
  ARIADNE_ENSURE(feed_forward_dim >= 1 && feed_forward_dim <= 65536, kInvalidArgument,
                 "network feed_forward_dim must be in [1, 65536]");
  // Entry 0 of a neighbour list is the node itself, so k = 1 leaves no action;
  // neighbour counts are bytes.
  ARIADNE_ENSURE(k >= 2 && k <= 255, kInvalidArgument, "network k must be in [2, 255]");
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= 1 << 20, kInvalidArgument,
                 "network max_nodes must be in [1, 2^20]");
  // Written so that NaN fails too.
  ARIADNE_ENSURE(tanh_clip > 0.0f && tanh_clip <= 1e6f, kInvalidArgument,
                 "network tanh_clip must be in (0, 1e6]");
  return Status::Ok();
}

int LayerTensorIndex(const NetworkConfig& config, bool decoder, int layer, LayerTensor tensor) {
  return kHeadTensors + kTensorsPerLayer * ((decoder ? config.encoder_layers : 0) + layer) + tensor;
}

int TailTensorIndex(const NetworkConfig& config, int tail) {
  return kHeadTensors + kTensorsPerLayer * (config.encoder_layers + config.decoder_layers) + tail;
}

int ExpectedTensorCount(const NetworkConfig& config, NetworkRole role) {
  if (!config.Validate().ok() || (role != NetworkRole::kPolicy && role != NetworkRole::kCritic)) {
    return 0;
  }
  return kHeadTensors + kTensorsPerLayer * (config.encoder_layers + config.decoder_layers) +
         kTailTensors;
}

Status ExpectedTensor(const NetworkConfig& config, NetworkRole role, int index, TensorSpec* out) {
  ARIADNE_RETURN_IF_ERROR(config.Validate());
  ARIADNE_ENSURE(role == NetworkRole::kPolicy || role == NetworkRole::kCritic, kInvalidArgument,
                 "network role is not policy or critic");
  ARIADNE_ENSURE(index >= 0 && index < ExpectedTensorCount(config, role), kOutOfRange,
                 "tensor index is out of range");
  *out = TensorSpec();
  const bool policy = role == NetworkRole::kPolicy;
  const int32_t d = config.embedding_dim;
  const int encoder_end = kHeadTensors + kTensorsPerLayer * config.encoder_layers;
  const int decoder_end = encoder_end + kTensorsPerLayer * config.decoder_layers;
  if (index < kHeadTensors) {
    // PolicyNet: current_embedding of [decoder output, current node] (2d);
    // QNet: action_embedding of [decoder output, current node, neighbour] (3d).
    const char* projection = policy ? "current_embedding." : "action_embedding.";
    const int32_t projection_in = (policy ? 2 : 3) * d;
    switch (index) {
      case kEmbeddingWeight:
        SetSpec(out, "initial_embedding.", -1, "weight", {d, config.input_dim},
                ChannelLayout::kRows);
        break;
      case kEmbeddingBias:
        SetSpec(out, "initial_embedding.", -1, "bias", {d});
        break;
      case kProjectionWeight:
        SetSpec(out, projection, -1, "weight", {d, projection_in}, ChannelLayout::kRows);
        break;
      default:
        SetSpec(out, projection, -1, "bias", {d});
        break;
    }
  } else if (index < encoder_end) {
    const int i = index - kHeadTensors;
    SetLayerSpec(config, "encoder.layers.", i / kTensorsPerLayer, i % kTensorsPerLayer, out);
  } else if (index < decoder_end) {
    const int i = index - encoder_end;
    SetLayerSpec(config, "decoder.layers.", i / kTensorsPerLayer, i % kTensorsPerLayer, out);
  } else if (policy) {
    SetSpec(out, "pointer.", -1, index == decoder_end ? "w_query" : "w_key", {d, d},
            ChannelLayout::kColumns);
  } else if (index == decoder_end) {
    SetSpec(out, "q_values_layer.", -1, "weight", {1, d}, ChannelLayout::kRows);
  } else {
    SetSpec(out, "q_values_layer.", -1, "bias", {1});
  }
  return Status::Ok();
}

uint64_t WeightsChecksum(std::span<const uint8_t> bytes, uint64_t seed) {
  uint64_t hash = seed;
  for (const uint8_t byte : bytes) {
    hash ^= byte;
    hash *= kFnvPrime;
  }
  return hash;
}

int64_t OutputChannelCount(const TensorSpec& spec) {
  switch (spec.layout) {
    case ChannelLayout::kRows:
      return spec.shape[0];
    case ChannelLayout::kColumns:
      return spec.shape[spec.rank - 1];
    case ChannelLayout::kHeadColumns:
      return int64_t{spec.shape[0]} * spec.shape[2];
    case ChannelLayout::kNone:
      break;
  }
  return 0;
}

namespace {

// A kRows tensor's elements a row: every dimension but the first.
size_t RowElements(const TensorSpec& spec) {
  size_t row = 1;
  for (int i = 1; i < spec.rank; ++i) row *= static_cast<size_t>(spec.shape[i]);
  return row;
}

}  // namespace

int64_t OutputChannel(const TensorSpec& spec, size_t index) {
  const size_t last = static_cast<size_t>(spec.shape[spec.rank - 1]);
  switch (spec.layout) {
    case ChannelLayout::kRows:
      return static_cast<int64_t>(index / RowElements(spec));
    case ChannelLayout::kColumns:
      return static_cast<int64_t>(index % last);
    case ChannelLayout::kHeadColumns: {
      const size_t head = static_cast<size_t>(spec.shape[1]) * last;
      return static_cast<int64_t>(index / head * last + index % last);
    }
    case ChannelLayout::kNone:
      break;
  }
  return 0;
}

int64_t InputOfElement(const TensorSpec& spec, size_t index) {
  const size_t last = static_cast<size_t>(spec.shape[spec.rank - 1]);
  switch (spec.layout) {
    case ChannelLayout::kRows:
      return static_cast<int64_t>(index % RowElements(spec));
    case ChannelLayout::kColumns:
      return static_cast<int64_t>(index / last);
    case ChannelLayout::kHeadColumns:
      return static_cast<int64_t>(index / last % static_cast<size_t>(spec.shape[1]));
    case ChannelLayout::kNone:
      break;
  }
  return 0;
}

void DequantiseTensor(const TensorView& view, const TensorSpec& spec, float* out) {
  const size_t count = view.size();
  switch (view.type) {
    case TensorType::kFloat32:
      std::memcpy(out, view.raw, count * sizeof(float));
      return;
    case TensorType::kInt8: {
      const int8_t* q = static_cast<const int8_t*>(view.raw);
      for (size_t i = 0; i < count; ++i) {
        out[i] = view.channel_scales[OutputChannel(spec, i)] * static_cast<float>(q[i]);
      }
      return;
    }
    case TensorType::kBFloat16: {
      const uint8_t* b = static_cast<const uint8_t*>(view.raw);
      for (size_t i = 0; i < count; ++i) {
        const uint32_t bits = (uint32_t{b[2 * i]} | uint32_t{b[2 * i + 1]} << 8) << 16;
        std::memcpy(&out[i], &bits, sizeof(float));
      }
      return;
    }
  }
}

uint64_t TensorChecksum(std::span<const uint8_t> data, std::span<const float> channel_scales,
                        uint64_t seed) {
  const auto* scales = reinterpret_cast<const uint8_t*>(channel_scales.data());
  return WeightsChecksum({scales, channel_scales.size_bytes()}, WeightsChecksum(data, seed));
}

size_t TensorView::size() const {
  if (raw == nullptr) return 0;
  size_t values = 1;
  for (int i = 0; i < rank; ++i) values *= static_cast<size_t>(shape[i]);
  return values;
}

Status Model::Load(std::span<const uint8_t> bytes) {
  *this = Model();
  ARIADNE_ENSURE(!bytes.empty(), kDataLoss, "model buffer is empty");
  ARIADNE_ENSURE(reinterpret_cast<uintptr_t>(bytes.data()) % alignof(float) == 0, kInvalidArgument,
                 "model buffer is not 4-byte aligned");
  ARIADNE_ENSURE(bytes.size() >= kMinModelBytes, kDataLoss,
                 "model buffer is too short to be a model file");
  ARIADNE_ENSURE(bytes.size() < FLATBUFFERS_MAX_BUFFER_SIZE, kInvalidArgument,
                 "model buffer is larger than flatbuffers' 2 GiB limit");
  ARIADNE_ENSURE(flatbuffers::BufferHasIdentifier(bytes.data(), schema::ModelIdentifier()),
                 kDataLoss, "model file identifier is not \"ARDN\" (not an ariadne model)");
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  ARIADNE_ENSURE(schema::VerifyModelBuffer(verifier), kDataLoss,
                 "model file is not a valid ariadne model (flatbuffers verification failed)");
  // The verifier records the furthest byte a table, vector or string reaches
  // (rounded up to 4; schema/CMakeLists.txt turns the tracking on). Past it a
  // writer may leave only the zero padding that ends the buffer on its
  // largest alignment (16, the tensor data's): anything else is bytes no
  // field accounts for, a file appended to or two files joined, which must
  // not pass as one model.
  ARIADNE_ENSURE(TrailingBytesArePadding(bytes, verifier.GetComputedSize()), kDataLoss,
                 "model file has trailing bytes after the end of its flatbuffer");
  const schema::Model* model = schema::GetModel(bytes.data());
  ARIADNE_ENSURE(model->schema_version() <= kModelSchemaVersion, kInvalidArgument,
                 "model schema_version is newer than this runtime supports");

  // The verifier checked that the required tables are present.
  const schema::Architecture& a = *model->architecture();
  NetworkConfig network;
#define ARIADNE_READ_FIELD(field) network.field = a.field();
  ARIADNE_ARCHITECTURE_FIELDS(ARIADNE_READ_FIELD)
#undef ARIADNE_READ_FIELD
  ARIADNE_RETURN_IF_ERROR(network.Validate());
  ARIADNE_ENSURE(network.input_dim == kNodeFeatureDim, kInvalidArgument,
                 "model input_dim differs from the node features the observation builder makes");

  const schema::Observation& o = *model->observation();
  ObservationConfig observation;
#define ARIADNE_READ_FIELD(field) observation.field = o.field();
  ARIADNE_OBSERVATION_FIELDS(ARIADNE_READ_FIELD)
#undef ARIADNE_READ_FIELD
  observation.utility_rule = static_cast<UtilityRule>(o.utility_rule());
  ARIADNE_RETURN_IF_ERROR(observation.Validate());
  ARIADNE_ENSURE(observation.k == network.k, kInvalidArgument,
                 "model observation k differs from the architecture's k");
  ARIADNE_ENSURE(o.sensor_range() >= 1 && o.sensor_range() <= 32767, kInvalidArgument,
                 "model sensor_range must be in [1, 32767]");
  ARIADNE_ENSURE(o.cell_free() == kCellFree && o.cell_unknown() == kCellUnknown &&
                     o.cell_occupied() == kCellOccupied,
                 kInvalidArgument,
                 "model cell encoding differs from the runtime's (cell_values.h)");

  uint64_t checksum = WeightsChecksum({});
  ARIADNE_RETURN_IF_ERROR(
      CheckTensors(network, NetworkRole::kPolicy, *model->policy(), &checksum, failed_tensor_));
  const TensorVector* critic = model->critic();
  const bool has_critic = critic != nullptr && critic->size() > 0;
  if (has_critic) {
    ARIADNE_RETURN_IF_ERROR(
        CheckTensors(network, NetworkRole::kCritic, *critic, &checksum, failed_tensor_));
  }
  ARIADNE_ENSURE(checksum == model->checksum(), kDataLoss, "model weights checksum mismatch");

  model_ = model;
  network_ = network;
  observation_ = observation;
  sensor_range_ = o.sensor_range();
  has_critic_ = has_critic;
  return Status::Ok();
}

TensorView Model::tensor(NetworkRole role, const char* name) const {
  TensorView view;
  if (model_ == nullptr) return view;
  const TensorVector* tensors = role == NetworkRole::kPolicy ? model_->policy() : model_->critic();
  if (tensors == nullptr) return view;
  for (const schema::Tensor* t : *tensors) {
    if (std::strcmp(t->name()->c_str(), name) != 0) continue;
    // Load() checked the dtype, the rank (at most kMaxTensorRank), the data
    // size and an int8 tensor's scales.
    view.raw = t->data()->data();
    view.type = static_cast<TensorType>(t->dtype());
    if (view.type == TensorType::kFloat32) view.data = static_cast<const float*>(view.raw);
    if (t->channel_scales() != nullptr && t->channel_scales()->size() > 0) {
      view.channel_scales = t->channel_scales()->data();
    }
    view.rank = static_cast<int>(t->shape()->size());
    for (int i = 0; i < view.rank; ++i) view.shape[i] = t->shape()->Get(i);
    return view;
  }
  return view;
}

}  // namespace ariadne
