// libFuzzer target: a map_server map (sim/map_server.h) from anywhere, as a
// robot's own map would come: the .yaml's text, a NUL byte, then the image's
// bytes (PGM or PNG), brought to 0.05 m cells. It must fail with a message
// rather than crash.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "ariadne/sim/map_server.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const void* nul = size == 0 ? nullptr : std::memchr(data, 0, size);
  const size_t yaml_size = nul == nullptr ? size : size_t(static_cast<const uint8_t*>(nul) - data);
  const std::string yaml(reinterpret_cast<const char*>(data), yaml_size);
  const std::vector<uint8_t> image(data + (nul == nullptr ? size : yaml_size + 1), data + size);
  ariadne::sim::GroundTruth truth;
  std::string error;
  (void)ariadne::sim::DecodeMapServerMap(yaml, image, "fuzz.yaml", 0.05, &truth, &error);
  return 0;
}
