// ariadne-mapgen: writes generated dungeon maps (sim/map_generator.h) in the
// DungeonMaps PNG encoding (sim/map_png.h), so that any tool reading real maps
// reads these too.
//
// Exit status: 0 when every map was written, 1 when one could not be written,
// 2 for a bad command line.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>

#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/map_generator.h"
#include "ariadne/sim/map_png.h"

namespace {

constexpr int kExitWriteFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kMaxCount = 100000;

constexpr char kUsage[] =
    "usage: ariadne-mapgen --level easy|medium|complex --seed S [--count N] --out PATH\n"
    "\n"
    "Writes N maps (default 1) of 640 x 480 cells for seeds S .. S+N-1 as DungeonMaps PNGs.\n"
    "  --level  easy: one room; medium: 2-4 rooms, straight or L corridors;\n"
    "           complex: 5-8 rooms, loops, winding and dead-end corridors\n"
    "  --seed   an unsigned 64-bit integer\n"
    "  --count  1 .. 100000\n"
    "  --out    a file ending in .png (N = 1 only), or a directory (created if needed)\n"
    "           that receives <level>_<seed>.png\n";

struct Options {
  ariadne::sim::MapLevel level = ariadne::sim::MapLevel::kMedium;
  uint64_t seed = 0;
  int count = 1;
  std::string out;
};

enum class ParseOutcome { kRun, kHelp, kError };

template <typename Int>
bool ParseInt(std::string_view text, Int* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && !text.empty();
}

bool EndsWithPng(std::string_view path) {
  return path.size() > 4 && (path.ends_with(".png") || path.ends_with(".PNG"));
}

// Accepts "--flag value" and "--flag=value"; every flag at most once.
ParseOutcome ParseArgs(int argc, char** argv, Options* options, std::string* error) {
  bool have_level = false;
  bool have_seed = false;
  bool have_count = false;
  bool have_out = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") return ParseOutcome::kHelp;
    std::string_view value;
    bool inline_value = false;
    if (const size_t eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    bool* seen = arg == "--level"   ? &have_level
                 : arg == "--seed"  ? &have_seed
                 : arg == "--count" ? &have_count
                 : arg == "--out"   ? &have_out
                                    : nullptr;
    if (seen == nullptr) {
      *error = "unknown argument '" + std::string(argv[i]) + "'";
      return ParseOutcome::kError;
    }
    if (*seen) {
      *error = std::string(arg) + " given twice";
      return ParseOutcome::kError;
    }
    *seen = true;
    if (!inline_value) {
      if (i + 1 >= argc) {
        *error = std::string(arg) + " needs a value";
        return ParseOutcome::kError;
      }
      value = argv[++i];
    }
    if (arg == "--level") {
      if (!ariadne::sim::ParseMapLevel(std::string(value), &options->level)) {
        *error = "--level must be easy, medium or complex, not '" + std::string(value) + "'";
        return ParseOutcome::kError;
      }
    } else if (arg == "--seed") {
      if (!ParseInt(value, &options->seed)) {
        *error = "--seed must be an unsigned 64-bit integer, not '" + std::string(value) + "'";
        return ParseOutcome::kError;
      }
    } else if (arg == "--count") {
      if (!ParseInt(value, &options->count) || options->count < 1 || options->count > kMaxCount) {
        *error = "--count must be an integer in [1, " + std::to_string(kMaxCount) + "], not '" +
                 std::string(value) + "'";
        return ParseOutcome::kError;
      }
    } else {
      if (value.empty()) {
        *error = "--out must not be empty";
        return ParseOutcome::kError;
      }
      options->out = std::string(value);
    }
  }
  if (!have_level || !have_seed || !have_out) {
    *error = std::string("missing ") + (!have_level ? "--level" : !have_seed ? "--seed" : "--out");
    return ParseOutcome::kError;
  }
  if (uint64_t(options->count - 1) > std::numeric_limits<uint64_t>::max() - options->seed) {
    *error = "--seed + --count - 1 exceeds the largest 64-bit seed";
    return ParseOutcome::kError;
  }
  if (EndsWithPng(options->out) && options->count != 1) {
    *error = "--out names one file but --count is " + std::to_string(options->count) +
             "; give a directory";
    return ParseOutcome::kError;
  }
  return ParseOutcome::kRun;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  std::string error;
  switch (ParseArgs(argc, argv, &options, &error)) {
    case ParseOutcome::kHelp:
      std::fputs(kUsage, stdout);
      return 0;
    case ParseOutcome::kError:
      std::fprintf(stderr, "ariadne-mapgen: %s\n%s", error.c_str(), kUsage);
      return kExitUsage;
    case ParseOutcome::kRun:
      break;
  }

  const bool to_directory = !EndsWithPng(options.out);
  if (to_directory) {
    std::error_code ec;
    std::filesystem::create_directories(options.out, ec);
    if (ec) {
      std::fprintf(stderr, "ariadne-mapgen: cannot create directory %s: %s\n", options.out.c_str(),
                   ec.message().c_str());
      return kExitWriteFailed;
    }
  }
  const char* level_name = ariadne::sim::MapLevelName(options.level);
  for (int i = 0; i < options.count; ++i) {
    const uint64_t seed = options.seed + uint64_t(i);
    const ariadne::sim::GroundTruth truth =
        ariadne::sim::GenerateDungeonMap({640, 480, options.level, seed});
    const std::string file_name = std::string(level_name) + "_" + std::to_string(seed) + ".png";
    const std::string path =
        to_directory ? (std::filesystem::path(options.out) / file_name).string() : options.out;
    if (!ariadne::sim::SaveDungeonMap(truth, path, &error)) {
      std::fprintf(stderr, "ariadne-mapgen: %s\n", error.c_str());
      return kExitWriteFailed;
    }
    std::printf("%s: %s, %d free cells, start (%d, %d)\n", path.c_str(), truth.name.c_str(),
                truth.free_cells, truth.start.x, truth.start.y);
  }
  return 0;
}
