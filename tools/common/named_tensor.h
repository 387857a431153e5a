#ifndef ARIADNE_TOOLS_COMMON_NAMED_TENSOR_H_
#define ARIADNE_TOOLS_COMMON_NAMED_TENSOR_H_

// A float32 tensor held by the tools while reading and writing weights (PyTorch
// checkpoints, weight manifests, model files). Tools-only: the runtime reads weights
// zero-copy from the model file through ariadne::TensorView instead.

#include <cstdint>
#include <string>
#include <vector>

namespace ariadne::tools {

struct NamedTensor {
  // PyTorch state_dict name, e.g. "encoder.layers.0.multiHeadAttention.w_query".
  std::string name;
  // Dimensions, outermost first (row-major, as PyTorch stores a contiguous tensor).
  std::vector<int64_t> shape;
  // Row-major values; size() is the product of shape (1 for a scalar).
  std::vector<float> data;
};

}  // namespace ariadne::tools

#endif  // ARIADNE_TOOLS_COMMON_NAMED_TENSOR_H_
