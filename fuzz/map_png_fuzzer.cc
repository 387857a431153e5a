// libFuzzer target: a map image through the DungeonMaps PNG loader, at the
// 64 x 48 size of the seed corpus (the header check rejects other sizes
// before decoding, which keeps each run small).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/sim/map_png.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  ariadne::sim::GroundTruth truth;
  std::string error;
  (void)ariadne::sim::DecodeDungeonMap(bytes, "fuzz.png", &truth, &error, 64, 48);
  return 0;
}
