#ifndef ARIADNE_MODEL_IO_NAMED_TENSOR_H_
#define ARIADNE_MODEL_IO_NAMED_TENSOR_H_

// A float32 tensor held by the tools while reading and writing weights (PyTorch
// checkpoints, weight manifests, model files). Tools-only: the runtime reads weights
// zero-copy from the model file through ariadne::TensorView instead.

#include <cstdint>
#include <string>
#include <vector>

namespace ariadne::model_io {

struct NamedTensor {
  // PyTorch state_dict name, e.g. "encoder.layers.0.multiHeadAttention.w_query".
  std::string name;
  // Dimensions, outermost first (row-major, as PyTorch stores a contiguous tensor).
  std::vector<int64_t> shape;
  // Row-major values; size() is the product of shape (1 for a scalar).
  std::vector<float> data;
};

}  // namespace ariadne::model_io

#endif  // ARIADNE_MODEL_IO_NAMED_TENSOR_H_
