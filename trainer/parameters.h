// Between the trainer's flat parameter vectors and the named tensors that
// model files, initialisation and checkpoints are made of.
#ifndef ARIADNE_TRAINER_PARAMETERS_H_
#define ARIADNE_TRAINER_PARAMETERS_H_

#include <span>
#include <string>
#include <vector>

#include "model_io/named_tensor.h"
#include "trainer/trainable_network.h"

namespace ariadne::trainer {

// The tensors of `params`, named and shaped by `layout`.
std::vector<model_io::NamedTensor> ToNamedTensors(const ParameterLayout& layout,
                                                  std::span<const float> params);

// The flat vector of `tensors`, which must be exactly the layout's tensors
// (any order); false with a message naming the first tensor that is missing
// or has the wrong size.
bool FromNamedTensors(const ParameterLayout& layout,
                      const std::vector<model_io::NamedTensor>& tensors,
                      std::vector<float>* params, std::string* error);

// The weights of `role` in the model file at `path`, whose network must be
// `config`; false with a message (unreadable or invalid file, another
// network, no critic in it).
bool ReadModelParameters(const std::string& path, const NetworkConfig& config, NetworkRole role,
                         std::vector<float>* params, std::string* error);

// The published initialisation (model_io::InitTensors) as a flat vector.
std::vector<float> InitParameters(const NetworkConfig& config, NetworkRole role, uint64_t seed);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_PARAMETERS_H_
