// libFuzzer target: a weights manifest and its .bin from anywhere through the
// importer (`ariadne-model import --policy-weights`), which must fail with a
// message rather than crash. The input is the manifest's JSON, a NUL byte,
// then the .bin file's bytes (no NUL: all of it is JSON and the .bin is empty).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "model_io/model_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> input(data, size);
  const void* nul = size == 0 ? nullptr : std::memchr(data, 0, size);
  const size_t json_size = nul == nullptr ? size : size_t(static_cast<const uint8_t*>(nul) - data);
  const std::span<const uint8_t> json = input.first(json_size);
  const std::span<const uint8_t> bin = input.subspan(nul == nullptr ? size : json_size + 1);
  std::vector<ariadne::model_io::NamedTensor> tensors;
  std::string error;
  (void)ariadne::model_io::ReadWeightsManifest(json, bin, "fuzz.json", "fuzz.bin", &tensors,
                                               &error);
  return 0;
}
