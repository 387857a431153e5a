// Writes the fuzzers' seed corpora into OUT/<target>/: small valid inputs of
// each format, made here so that no data file is kept in git.
//   usage: ariadne_fuzz_seeds OUT
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/model.h"
#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/map_png.h"
#include "model_io/model_writer.h"
#include "tests/model_io/torch_save_writer.h"
#include "tests/runtime/corridor_setting.h"

namespace {

namespace fs = std::filesystem;

bool Write(const fs::path& path, const void* data, size_t size) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), std::streamsize(size));
  return bool(out);
}
bool Write(const fs::path& path, const std::string& bytes) {
  return Write(path, bytes.data(), bytes.size());
}
bool Write(const fs::path& path, const std::vector<uint8_t>& bytes) {
  return Write(path, bytes.data(), bytes.size());
}

bool ModelSeeds(const fs::path& dir, std::string* error) {
  const ariadne::NetworkConfig n = ariadne::testing::CorridorNetwork();
  using ariadne::NetworkRole;
  std::vector<uint8_t> policy_only, with_critic, int8, bf16;
  return ariadne::model_io::BuildModelFile(
             n, ariadne::testing::CorridorConfig(), 20,
             ariadne::model_io::InitTensors(n, NetworkRole::kPolicy, 1), {}, {}, &policy_only,
             error) &&
         ariadne::model_io::BuildModelFile(
             n, ariadne::testing::CorridorConfig(), 20,
             ariadne::model_io::InitTensors(n, NetworkRole::kPolicy, 2),
             ariadne::model_io::InitTensors(n, NetworkRole::kCritic, 3), {}, &with_critic, error) &&
         // Quantised files: their scales and narrower data are input to mutate too.
         ariadne::model_io::QuantiseModelFile(with_critic, ariadne::TensorType::kInt8, {}, &int8,
                                              error) &&
         ariadne::model_io::QuantiseModelFile(with_critic, ariadne::TensorType::kBFloat16, {},
                                              &bf16, error) &&
         Write(dir / "policy_only.ariadne", policy_only) &&
         Write(dir / "with_critic.ariadne", with_critic) && Write(dir / "int8.ariadne", int8) &&
         Write(dir / "bf16.ariadne", bf16);
}

bool PthSeeds(const fs::path& dir) {
  using namespace ariadne::model_io::torch_save;
  return Write(dir / "tiny.pth", TinyPth()) &&
         Write(dir / "tiny_deflate.pth", TinyPth({.deflate = true})) &&
         Write(dir / "tiny_zip64.pth", TinyPth({.zip64 = true})) &&
         Write(dir / "tiny_protocol4.pth", Zip(TinyEntries(TinyStateDictPickle(4))));
}

// A 64 x 48 map: a walled room with a pillar and the start in a corner.
bool MapSeeds(const fs::path& dir, std::string* error) {
  constexpr int kWidth = 64, kHeight = 48;
  std::vector<uint8_t> cells(kWidth * kHeight, ariadne::kCellOccupied);
  for (int y = 2; y < kHeight - 2; ++y) {
    for (int x = 2; x < kWidth - 2; ++x) {
      const bool pillar = x >= 30 && x < 36 && y >= 20 && y < 28;
      if (!pillar) cells[y * kWidth + x] = ariadne::kCellFree;
    }
  }
  ariadne::sim::GroundTruth truth;
  fs::create_directories(dir);
  return ariadne::sim::MakeGroundTruth(kWidth, kHeight, cells, {20, 12}, "room", &truth, error) &&
         ariadne::sim::SaveDungeonMap(truth, (dir / "room.png").string(), error);
}

// Inputs in observation_fuzzer.cc's format: shape byte 3 (64 x 16), an
// occupancy threshold, then (value, run length - 1) pairs, a start, and for
// each update a grid, a robot choice and a window.
bool ObservationSeeds(const fs::path& dir) {
  std::vector<uint8_t> corridor = {3, 65};
  // 16 rows: 8 unknown, 48 free, 8 unknown.
  for (int row = 0; row < 16; ++row) {
    corridor.insert(corridor.end(), {ariadne::kCellUnknown, 7, ariadne::kCellFree, 47,
                                     ariadne::kCellUnknown, 7});
  }
  std::vector<uint8_t> start_and_steps = corridor;
  start_and_steps.insert(start_and_steps.end(), {40, 16});  // The start: (32, 8).
  for (int step = 0; step < 3; ++step) {
    start_and_steps.insert(start_and_steps.end(), corridor.begin(), corridor.end());
    start_and_steps.insert(start_and_steps.end(), {1, 8, 8, 79, 31});  // The target; all.
  }
  std::vector<uint8_t> ros = start_and_steps;
  ros[0] = 3 | 8;  // The ROS encoding: the same bytes read as occupancy.
  return Write(dir / "corridor.bin", start_and_steps) && Write(dir / "corridor_ros.bin", ros);
}

// Inputs in weights_manifest_fuzzer.cc's format: the manifest, a NUL byte,
// then the .bin. Two tensors over five floats; the same with a total whose
// byte size wraps around to the .bin's (refused); and one with a shape.
bool ManifestSeeds(const fs::path& dir) {
  const auto seed = [](const std::string& manifest, int floats) {
    std::string bytes = manifest + '\0';
    const float value = 0.25f;
    for (int i = 0; i < floats; ++i) bytes.append(reinterpret_cast<const char*>(&value), 4);
    return bytes;
  };
  const std::string two = R"({"dtype": "float32 little-endian", "total_floats": 5, "tensors": [)"
                          R"({"name": "w", "shape": [2, 2], "offset_floats": 0},)"
                          R"( {"name": "b", "shape": [1], "offset_floats": 4}]})";
  const std::string wraps =
      R"({"dtype": "float32", "total_floats": 4611686018427387906, "tensors": [)"
      R"({"name": "w", "shape": [2], "offset_floats": 4611686018427387904}]})";
  const std::string scalar = R"({"dtype": "float32", "total_floats": 1, "tensors": [)"
                             R"({"name": "s", "shape": [], "offset_floats": 0}]})";
  return Write(dir / "two_tensors.bin", seed(two, 5)) && Write(dir / "wraps.bin", seed(wraps, 2)) &&
         Write(dir / "scalar.bin", seed(scalar, 1));
}

// Inputs in map_server_fuzzer.cc's format: a .yaml's text, a NUL byte, then a
// 32 x 24 room at 0.1 m as P5 and as P2 PGM.
bool MapServerSeeds(const fs::path& dir) {
  constexpr int kWidth = 32, kHeight = 24;
  std::string binary = "P5\n# a room\n32 24\n255\n";
  std::string text = "P2\n32 24\n255\n";
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const bool wall = x == 0 || y == 0 || x == kWidth - 1 || y == kHeight - 1;
      const int value = wall ? 0 : x > 24 ? 205 : 254;
      binary += char(value);
      text += std::to_string(value) + (x + 1 == kWidth ? "\n" : " ");
    }
  }
  const std::string yaml =
      "image: room.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";
  return Write(dir / "binary.bin", yaml + '\0' + binary) &&
         Write(dir / "text.bin", yaml + '\0' + text) &&
         Write(dir / "negated.bin", yaml + "negate: 1\n" + '\0' + binary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ariadne_fuzz_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  std::string error;
  if (!ModelSeeds(out / "model_loader", &error) || !PthSeeds(out / "pth_reader") ||
      !MapSeeds(out / "map_png", &error) || !ObservationSeeds(out / "observation") ||
      !ManifestSeeds(out / "weights_manifest") || !MapServerSeeds(out / "map_server")) {
    std::fprintf(stderr, "ariadne_fuzz_seeds: %s\n", error.empty() ? "cannot write" : error.c_str());
    return 1;
  }
  return 0;
}
