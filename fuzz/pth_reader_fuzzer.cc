// libFuzzer target: a PyTorch checkpoint (.pth) from anywhere through the
// importer, which must fail with a message rather than crash.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "model_io/pth_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<ariadne::model_io::NamedTensor> tensors;
  std::string error;
  (void)ariadne::model_io::ReadPthStateDictFromBytes({data, size}, &tensors, &error);
  return 0;
}
