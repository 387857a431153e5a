// Writes the published initialisation (untrained) as a model file, as
// `ariadne-model init --seed S --out M` does, for the tests that read a file
// (the C API program, the consumer project): without the tools, so that a
// runtime-only or cross build has it too.
//   usage: ariadne_write_init_model SEED OUT.ariadne
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ariadne/sim/lidar.h"
#include "model_io/model_writer.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SEED OUT.ariadne\n", argv[0]);
    return 2;
  }
  char* end = nullptr;
  const unsigned long long seed = std::strtoull(argv[1], &end, 10);
  if (end == argv[1] || *end != '\0') {
    std::fprintf(stderr, "%s: seed '%s' is not a number\n", argv[0], argv[1]);
    return 2;
  }
  using namespace ariadne;
  const NetworkConfig network;
  model_io::Provenance provenance;
  provenance.trainer_version = "ariadne_write_init_model";
  provenance.seed = seed;
  provenance.source = "init seed " + std::to_string(seed);
  std::vector<uint8_t> bytes;
  std::string error;
  if (!model_io::BuildModelFile(network, ObservationConfig{}, sim::LidarConfig{}.range,
                                model_io::InitTensors(network, NetworkRole::kPolicy, seed),
                                model_io::InitTensors(network, NetworkRole::kCritic, seed),
                                provenance, &bytes, &error) ||
      !model_io::WriteFileBytes(argv[2], bytes, &error)) {
    std::fprintf(stderr, "%s: %s\n", argv[0], error.c_str());
    return 1;
  }
  return 0;
}
