#include "model_io/model_writer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "ariadne/cell_values.h"
#include "ariadne/checked_size.h"
#include "ariadne/schema/model_generated.h"
#include "schema/config_fields.h"

namespace ariadne::model_io {
namespace {

// Uniform in [lo, hi] from the top 24 bits of one draw: a float conversion
// that is the same everywhere, unlike std::uniform_real_distribution's.
float UniformFloat(std::mt19937_64& rng, float lo, float hi) {
  const float unit = static_cast<float>(rng() >> 40) * 0x1p-24f;
  return lo + (hi - lo) * unit;
}

const char* RoleName(NetworkRole role) {
  return role == NetworkRole::kPolicy ? "policy" : "critic";
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  std::string text = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  return text + "]";
}

std::vector<int64_t> SpecShape(const TensorSpec& spec) {
  return std::vector<int64_t>(spec.shape, spec.shape + spec.rank);
}

// Checks `tensors` against the `role` network of `config` and appends them,
// in ExpectedTensor() order, to `out`, chaining their bytes into `checksum`.
bool CollectTensors(const NetworkConfig& config, NetworkRole role,
                    const std::vector<NamedTensor>& tensors,
                    std::vector<std::unique_ptr<schema::TensorT>>* out, uint64_t* checksum,
                    std::string* error) {
  const std::string role_name = RoleName(role);
  std::unordered_map<std::string, const NamedTensor*> by_name;
  for (const NamedTensor& t : tensors) {
    if (!by_name.emplace(t.name, &t).second) {
      *error = role_name + " tensor '" + t.name + "' appears twice";
      return false;
    }
  }
  std::set<std::string> expected;
  const int count = ExpectedTensorCount(config, role);
  for (int i = 0; i < count; ++i) {
    TensorSpec spec;
    if (const Status s = ExpectedTensor(config, role, i, &spec); !s.ok()) {
      *error = s.message();
      return false;
    }
    expected.insert(spec.name);
    const auto found = by_name.find(spec.name);
    if (found == by_name.end()) {
      *error = role_name + " tensor '" + spec.name + "' is missing";
      return false;
    }
    const NamedTensor& t = *found->second;
    const std::vector<int64_t> shape = SpecShape(spec);
    if (t.shape != shape) {
      *error = role_name + " tensor '" + t.name + "' has shape " + ShapeText(t.shape) +
               ", the network needs " + ShapeText(shape);
      return false;
    }
    // The spec's dimensions are validated sizes, but they are products of a
    // config read from outside: checked, as every size product is.
    size_t values = 0;
    if (!CheckedRangeProduct(shape, &values) || t.data.size() != values) {
      *error = role_name + " tensor '" + t.name + "' has " + std::to_string(t.data.size()) +
               " values, its shape needs " + std::to_string(values);
      return false;
    }
    for (const float v : t.data) {
      if (!std::isfinite(v)) {
        *error = role_name + " tensor '" + t.name + "' holds a NaN or infinite value";
        return false;
      }
    }
    auto tensor = std::make_unique<schema::TensorT>();
    tensor->name = t.name;
    tensor->shape.assign(spec.shape, spec.shape + spec.rank);
    tensor->dtype = schema::DType::Float32;
    tensor->data.resize(values * sizeof(float));
    std::memcpy(tensor->data.data(), t.data.data(), tensor->data.size());
    *checksum = TensorChecksum(tensor->data, {}, *checksum);
    out->push_back(std::move(tensor));
  }
  for (const NamedTensor& t : tensors) {
    if (!expected.contains(t.name)) {
      *error = role_name + " tensor '" + t.name + "' is not part of the network (it has " +
               std::to_string(count) + " tensors)";
      return false;
    }
  }
  return true;
}

const NamedTensor* FindByName(const std::vector<NamedTensor>& tensors, const std::string& name) {
  for (const NamedTensor& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// 1 + the largest L of the names "<prefix>L.*"; 0 when there is none.
int CountLayers(const std::vector<NamedTensor>& tensors, const std::string& prefix) {
  int layers = 0;
  for (const NamedTensor& t : tensors) {
    if (!t.name.starts_with(prefix)) continue;
    const size_t dot = t.name.find('.', prefix.size());
    const std::string index = t.name.substr(prefix.size(), dot - prefix.size());
    if (dot == std::string::npos || index.empty() || index.size() > 4 ||
        index.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    layers = std::max(layers, std::stoi(index) + 1);
  }
  return layers;
}

// A count in a weights manifest: a non-negative JSON integer. nlohmann's own
// get<uint64_t>() would convert a float such as 1e30 with undefined behaviour.
uint64_t CountOf(const nlohmann::json& value, const std::string& what) {
  if (!value.is_number_unsigned()) {
    throw nlohmann::json::type_error::create(
        302, what + " must be a non-negative integer, not " + value.dump(), &value);
  }
  return value.get<uint64_t>();
}

// One entry of a weights manifest's "tensors": its shape, whose product must
// fit, and its values, which must lie inside the `total` floats of `bin`.
// Throws nlohmann::json::exception for a missing key or a wrong type.
bool ReadManifestTensor(const nlohmann::json& entry, std::span<const uint8_t> bin, uint64_t total,
                        const std::string& json_name, const std::string& bin_name, NamedTensor* out,
                        std::string* error) {
  out->name = entry.at("name").get<std::string>();
  for (const nlohmann::json& dim : entry.at("shape")) {
    const uint64_t d = CountOf(dim, "a dimension of '" + out->name + "'");
    if (d > (uint64_t{1} << 31)) {
      *error = json_name + ": tensor '" + out->name + "' has a bad dimension";
      return false;
    }
    out->shape.push_back(int64_t(d));
  }
  uint64_t values = 0;
  if (!CheckedRangeProduct(out->shape, &values)) {
    *error = json_name + ": tensor '" + out->name + "' has a shape whose size overflows";
    return false;
  }
  const uint64_t offset = CountOf(entry.at("offset_floats"), "offset_floats");
  if (offset > total || values > total - offset) {
    *error = json_name + ": tensor '" + out->name + "' reaches past the end of " + bin_name;
    return false;
  }
  // offset + values <= total, whose byte size fits: so do these.
  out->data.resize(values);
  // An empty tensor has no data pointer to copy into (memcpy wants non-null).
  if (values > 0) {
    std::memcpy(out->data.data(), bin.data() + offset * sizeof(float), values * sizeof(float));
  }
  return true;
}

}  // namespace

bool BuildModelFile(const NetworkConfig& network, const ObservationConfig& observation,
                    int sensor_range, const std::vector<NamedTensor>& policy,
                    const std::vector<NamedTensor>& critic, const Provenance& provenance,
                    std::vector<uint8_t>* out, std::string* error) {
  if (const Status s = network.Validate(); !s.ok()) {
    *error = s.message();
    return false;
  }
  if (const Status s = observation.Validate(); !s.ok()) {
    *error = s.message();
    return false;
  }
  schema::ModelT model;
  // The lowest version that describes the file (model.h).
  model.schema_version = observation.UsesScaleFreeFields() ? kScaleFreeSchemaVersion : 1;
  uint64_t checksum = WeightsChecksum({});
  if (!CollectTensors(network, NetworkRole::kPolicy, policy, &model.policy, &checksum, error)) {
    return false;
  }
  if (!critic.empty() &&
      !CollectTensors(network, NetworkRole::kCritic, critic, &model.critic, &checksum, error)) {
    return false;
  }
  model.checksum = checksum;

  auto a = std::make_unique<schema::ArchitectureT>();
#define ARIADNE_WRITE_FIELD(field) a->field = network.field;
  ARIADNE_ARCHITECTURE_FIELDS(ARIADNE_WRITE_FIELD)
#undef ARIADNE_WRITE_FIELD
  model.architecture = std::move(a);

  auto o = std::make_unique<schema::ObservationT>();
#define ARIADNE_WRITE_FIELD(field) o->field = observation.field;
  ARIADNE_OBSERVATION_FIELDS(ARIADNE_WRITE_FIELD)
#undef ARIADNE_WRITE_FIELD
  o->utility_rule = static_cast<schema::UtilityRule>(observation.utility_rule);
  o->sensor_range = sensor_range;
  o->cell_free = kCellFree;
  o->cell_unknown = kCellUnknown;
  o->cell_occupied = kCellOccupied;
  model.observation = std::move(o);

  auto p = std::make_unique<schema::ProvenanceT>();
  p->trainer_version = provenance.trainer_version;
  p->config = provenance.config;
  p->seed = provenance.seed;
  p->steps = provenance.steps;
  p->created = provenance.created;
  p->data = provenance.data;
  p->evaluation = provenance.evaluation;
  p->source = provenance.source;
  model.provenance = std::move(p);

  flatbuffers::FlatBufferBuilder builder;
  // Every field is stored, so none reads back as a schema default (model.fbs).
  builder.ForceDefaults(true);
  schema::FinishModelBuffer(builder, schema::Model::Pack(builder, &model));
  out->assign(builder.GetBufferPointer(), builder.GetBufferPointer() + builder.GetSize());

  Model check;
  if (const Status s = check.Load(*out); !s.ok()) {
    *error = std::string("the written model does not load: ") + s.message();
    return false;
  }
  return true;
}

namespace {

// bfloat16 of a finite float: its top 16 bits, rounded to nearest even.
uint16_t ToBFloat16(float value) {
  const uint32_t bits = std::bit_cast<uint32_t>(value);
  return static_cast<uint16_t>((bits + 0x7fffu + ((bits >> 16) & 1u)) >> 16);
}

// Rewrites `t` (float32, of `spec`) as `type`; false, with the reason, when a
// value leaves bfloat16's range.
bool QuantiseTensor(const TensorSpec& spec, TensorType type, schema::TensorT* t,
                    std::string* error) {
  std::vector<float> values(t->data.size() / sizeof(float));
  std::memcpy(values.data(), t->data.data(), t->data.size());
  if (type == TensorType::kBFloat16) {
    t->data.resize(values.size() * 2);
    for (size_t i = 0; i < values.size(); ++i) {
      const uint16_t b = ToBFloat16(values[i]);
      if ((b & 0x7f80u) == 0x7f80u) {
        *error = "tensor '" + t->name + "' has a value beyond bfloat16's range";
        return false;
      }
      t->data[2 * i] = static_cast<uint8_t>(b & 0xff);
      t->data[2 * i + 1] = static_cast<uint8_t>(b >> 8);
    }
    t->dtype = schema::DType::BFloat16;
    return true;
  }
  std::vector<float> largest(size_t(OutputChannelCount(spec)), 0.0f);
  for (size_t i = 0; i < values.size(); ++i) {
    float& m = largest[size_t(OutputChannel(spec, i))];
    m = std::max(m, std::abs(values[i]));
  }
  // A channel of zeros keeps scale 1 (its values quantise to 0 under any scale).
  t->channel_scales.resize(largest.size());
  for (size_t c = 0; c < largest.size(); ++c) {
    t->channel_scales[c] = largest[c] > 0.0f ? largest[c] / 127.0f : 1.0f;
  }
  t->data.resize(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const float q = std::nearbyint(values[i] / t->channel_scales[size_t(OutputChannel(spec, i))]);
    t->data[i] = static_cast<uint8_t>(static_cast<int8_t>(std::clamp(q, -127.0f, 127.0f)));
  }
  t->dtype = schema::DType::Int8;
  t->scale = 0.0f;
  t->zero_point = 0;
  return true;
}

bool QuantiseTensors(const NetworkConfig& config, NetworkRole role, TensorType type,
                     const std::vector<std::string>& keep_float32,
                     std::vector<std::unique_ptr<schema::TensorT>>* tensors, uint64_t* checksum,
                     std::string* error) {
  for (const auto& t : *tensors) {
    // The loaded model holds exactly the expected tensors, so the name is found.
    TensorSpec spec;
    const int count = ExpectedTensorCount(config, role);
    bool found = false;
    for (int i = 0; i < count && !found; ++i) {
      found = ExpectedTensor(config, role, i, &spec).ok() && t->name == spec.name;
    }
    if (!found) {
      *error = "tensor '" + t->name + "' is not part of the network";
      return false;
    }
    if (t->dtype != schema::DType::Float32) {
      *error = "tensor '" + t->name + "' is quantised already";
      return false;
    }
    const bool kept =
        std::any_of(keep_float32.begin(), keep_float32.end(),
                    [&](const std::string& prefix) { return t->name.starts_with(prefix); });
    if (spec.layout != ChannelLayout::kNone && !kept &&
        !QuantiseTensor(spec, type, t.get(), error)) {
      return false;
    }
    *checksum = TensorChecksum(t->data, t->channel_scales, *checksum);
  }
  return true;
}

}  // namespace

bool QuantiseModelFile(std::span<const uint8_t> in, TensorType type,
                       const std::vector<std::string>& keep_float32, std::vector<uint8_t>* out,
                       std::string* error) {
  Model model;
  if (const Status s = model.Load(in); !s.ok()) {
    *error = std::string("the model does not load: ") + s.message();
    return false;
  }
  if (type != TensorType::kInt8 && type != TensorType::kBFloat16) {
    *error = "quantisation is to int8 or bfloat16";
    return false;
  }
  std::unique_ptr<schema::ModelT> m = schema::UnPackModel(in.data());
  uint64_t checksum = WeightsChecksum({});
  if (!QuantiseTensors(model.network(), NetworkRole::kPolicy, type, keep_float32, &m->policy,
                       &checksum, error) ||
      !QuantiseTensors(model.network(), NetworkRole::kCritic, type, keep_float32, &m->critic,
                       &checksum, error)) {
    return false;
  }
  m->checksum = checksum;
  m->schema_version = std::max(m->schema_version, kQuantisedSchemaVersion);
  if (m->provenance == nullptr) m->provenance = std::make_unique<schema::ProvenanceT>();
  m->provenance->source +=
      type == TensorType::kInt8
          ? "; weights quantised to int8 (symmetric, per output channel) by ariadne-model quantize"
          : "; weights rounded to bfloat16 by ariadne-model quantize";
  for (const std::string& prefix : keep_float32)
    m->provenance->source += ", " + prefix + "* float32";
  flatbuffers::FlatBufferBuilder builder;
  builder.ForceDefaults(true);  // As BuildModelFile(): no field reads back as a default.
  schema::FinishModelBuffer(builder, schema::Model::Pack(builder, m.get()));
  out->assign(builder.GetBufferPointer(), builder.GetBufferPointer() + builder.GetSize());
  Model check;
  if (const Status s = check.Load(*out); !s.ok()) {
    *error = std::string("the quantised model does not load: ") + s.message();
    return false;
  }
  return true;
}

bool ReadWeightsManifest(std::span<const uint8_t> json, std::span<const uint8_t> bin,
                         const std::string& json_name, const std::string& bin_name,
                         std::vector<NamedTensor>* out, std::string* error) {
  out->clear();
  const nlohmann::json manifest = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (manifest.is_discarded()) {
    *error = json_name + " is not valid JSON";
    return false;
  }
  try {
    const std::string dtype = manifest.at("dtype").get<std::string>();
    if (dtype != "float32 little-endian" && dtype != "float32") {
      *error = json_name + ": dtype '" + dtype + "' is not float32 little-endian";
      return false;
    }
    // A count whose byte size wraps around to the file's size must not pass:
    // the copies below trust `total` as the file's float count.
    const uint64_t total = CountOf(manifest.at("total_floats"), "total_floats");
    uint64_t total_bytes = 0;
    if (!CheckedMul(total, sizeof(float), &total_bytes) || bin.size() != total_bytes) {
      *error = bin_name + " has " + std::to_string(bin.size()) + " bytes, the manifest says " +
               std::to_string(total) + " floats";
      return false;
    }
    for (const nlohmann::json& entry : manifest.at("tensors")) {
      NamedTensor t;
      if (!ReadManifestTensor(entry, bin, total, json_name, bin_name, &t, error)) {
        out->clear();
        return false;
      }
      out->push_back(std::move(t));
    }
  } catch (const nlohmann::json::exception& e) {
    out->clear();
    *error = json_name + ": not a weights manifest (" + e.what() + ")";
    return false;
  }
  return true;
}

std::string WeightsBinPath(const std::string& json_path) {
  return std::filesystem::path(json_path).replace_extension(".bin").string();
}

bool ReadWeightsManifest(const std::string& json_path, std::vector<NamedTensor>* out,
                         std::string* error) {
  out->clear();
  std::vector<uint8_t> text;
  if (!ReadFileBytes(json_path, &text, error)) return false;
  const std::string bin_path = WeightsBinPath(json_path);
  std::vector<uint8_t> bytes;
  if (!ReadFileBytes(bin_path, &bytes, error)) return false;
  return ReadWeightsManifest(text, bytes, json_path, bin_path, out, error);
}

bool InferNetworkConfig(const std::vector<NamedTensor>& tensors, NetworkConfig* out,
                        std::string* error) {
  const auto shape_of = [&](const std::string& name, size_t rank) -> const NamedTensor* {
    const NamedTensor* t = FindByName(tensors, name);
    if (t == nullptr) {
      *error = "the state_dict has no '" + name + "' (not an ARiADNE PolicyNet or QNet)";
    } else if (t->shape.size() != rank) {
      *error = "'" + name + "' has shape " + ShapeText(t->shape) + ", expected rank " +
               std::to_string(rank);
      t = nullptr;
    }
    return t;
  };
  const NamedTensor* embedding = shape_of("initial_embedding.weight", 2);
  if (embedding == nullptr) return false;
  const NamedTensor* query = shape_of("decoder.layers.0.multiHeadAttention.w_query", 3);
  if (query == nullptr) return false;
  const NamedTensor* feed_forward = shape_of("decoder.layers.0.feedForward.0.weight", 2);
  if (feed_forward == nullptr) return false;
  NetworkConfig config;
  config.embedding_dim = static_cast<int>(embedding->shape[0]);
  config.input_dim = static_cast<int>(embedding->shape[1]);
  config.heads = static_cast<int>(query->shape[0]);
  config.feed_forward_dim = static_cast<int>(feed_forward->shape[0]);
  config.encoder_layers = CountLayers(tensors, "encoder.layers.");
  config.decoder_layers = CountLayers(tensors, "decoder.layers.");
  if (const Status s = config.Validate(); !s.ok()) {
    *error = std::string("the state_dict's sizes are not a valid network: ") + s.message();
    return false;
  }
  *out = config;
  return true;
}

std::vector<NamedTensor> InitTensors(const NetworkConfig& config, NetworkRole role, uint64_t seed) {
  std::vector<NamedTensor> tensors;
  // A fixed odd constant (2^64 / golden ratio) separates the critic's stream.
  std::mt19937_64 rng(role == NetworkRole::kPolicy ? seed : seed ^ 0x9e3779b97f4a7c15ull);
  const int count = ExpectedTensorCount(config, role);
  int64_t linear_fan_in = 1;  // in of the last nn.Linear weight: its bias comes next.
  for (int i = 0; i < count; ++i) {
    TensorSpec spec;
    if (!ExpectedTensor(config, role, i, &spec).ok()) return {};
    NamedTensor t;
    t.name = spec.name;
    t.shape = SpecShape(spec);
    size_t values = 1;
    for (const int64_t dim : t.shape) values *= static_cast<size_t>(dim);
    t.data.resize(values);
    const bool attention =
        t.name.find("multiHeadAttention.") != std::string::npos || t.name.starts_with("pointer.");
    const bool weight = t.name.ends_with(".weight");
    if (t.name.find("normalizer.") != std::string::npos) {
      std::fill(t.data.begin(), t.data.end(), weight ? 1.0f : 0.0f);
      tensors.push_back(std::move(t));
      continue;
    }
    int64_t fan_in = t.shape.back();
    if (!attention) {
      if (weight) linear_fan_in = t.shape[1];
      fan_in = linear_fan_in;
    }
    const float bound = 1.0f / std::sqrt(static_cast<float>(fan_in));
    for (float& v : t.data) v = UniformFloat(rng, -bound, bound);
    tensors.push_back(std::move(t));
  }
  return tensors;
}

std::string IsoTimestampNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc;
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

bool ReadFileBytes(const std::string& path, std::vector<uint8_t>* out, std::string* error) {
  out->clear();
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    *error = "cannot open " + path + ": no such file";
    return false;
  }
  if (!std::filesystem::is_regular_file(status)) {
    *error = "cannot read " + path + ": not a regular file";
    return false;
  }
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) {
    *error = "cannot open " + path;
    return false;
  }
  const std::streamoff size = file.tellg();
  if (size < 0) {
    *error = "cannot read " + path;
    return false;
  }
  if (static_cast<uint64_t>(size) > kMaxInputFileBytes) {
    *error = "cannot read " + path + ": " + std::to_string(size) + " bytes, more than the " +
             std::to_string(kMaxInputFileBytes) + " accepted";
    return false;
  }
  out->resize(static_cast<size_t>(size));
  file.seekg(0);
  if (!file.read(reinterpret_cast<char*>(out->data()), size)) {
    out->clear();
    *error = "cannot read " + path;
    return false;
  }
  return true;
}

bool LoadModelFile(const std::string& path, std::vector<uint8_t>* bytes, Model* model,
                   std::string* error) {
  if (!ReadFileBytes(path, bytes, error)) return false;
  if (const Status s = model->Load(*bytes); !s.ok()) {
    *error = path + ": " + s.message();
    if (model->failed_tensor()[0] != '\0') *error += std::string(" (") + model->failed_tensor() + ")";
    return false;
  }
  return true;
}

bool WriteFileBytes(const std::string& path, std::span<const uint8_t> bytes, std::string* error) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) {
    *error = "cannot create " + path;
    return false;
  }
  file.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace ariadne::model_io
