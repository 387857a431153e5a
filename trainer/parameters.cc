#include "trainer/parameters.h"

#include <cstring>

#include "model_io/model_writer.h"

namespace ariadne::trainer {

std::vector<model_io::NamedTensor> ToNamedTensors(const ParameterLayout& layout,
                                                  std::span<const float> params) {
  std::vector<model_io::NamedTensor> out(layout.tensor_count());
  for (int i = 0; i < layout.tensor_count(); ++i) {
    const TensorSpec& spec = layout.spec(i);
    out[i].name = spec.name;
    out[i].shape.assign(spec.shape, spec.shape + spec.rank);
    const float* first = params.data() + layout.offset(i);
    out[i].data.assign(first, first + layout.size(i));
  }
  return out;
}

bool FromNamedTensors(const ParameterLayout& layout,
                      const std::vector<model_io::NamedTensor>& tensors,
                      std::vector<float>* params, std::string* error) {
  params->assign(layout.total(), 0.0f);
  for (int i = 0; i < layout.tensor_count(); ++i) {
    const model_io::NamedTensor* found = nullptr;
    for (const auto& t : tensors) {
      if (t.name == layout.spec(i).name) found = &t;
    }
    if (found == nullptr || found->data.size() != layout.size(i)) {
      *error = std::string(found == nullptr ? "missing tensor " : "wrong size of tensor ") +
               layout.spec(i).name;
      return false;
    }
    std::memcpy(params->data() + layout.offset(i), found->data.data(),
                sizeof(float) * layout.size(i));
  }
  return true;
}

bool ReadModelParameters(const std::string& path, const NetworkConfig& config, NetworkRole role,
                         std::vector<float>* params, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!model_io::ReadFileBytes(path, &bytes, error)) return false;
  Model model;
  if (const Status s = model.Load(bytes); !s.ok()) {
    *error = path + ": " + s.message();
    return false;
  }
  if (!(model.network() == config)) {
    *error = path + " holds another network than the config's";
    return false;
  }
  if (role == NetworkRole::kCritic && !model.has_critic()) {
    *error = path + " holds no critic";
    return false;
  }
  const ParameterLayout layout(config, role);
  params->assign(layout.total(), 0.0f);
  for (int i = 0; i < layout.tensor_count(); ++i) {
    // Load() checked that every tensor is present with its shape; a
    // quantised one is widened to its float32 values.
    const TensorView view = model.tensor(role, layout.spec(i).name);
    DequantiseTensor(view, layout.spec(i), params->data() + layout.offset(i));
  }
  return true;
}

std::vector<float> InitParameters(const NetworkConfig& config, NetworkRole role, uint64_t seed) {
  std::vector<float> params;
  std::string error;
  FromNamedTensors(ParameterLayout(config, role), model_io::InitTensors(config, role, seed),
                   &params, &error);
  return params;
}

}  // namespace ariadne::trainer
