// ariadne-mapgen: writes generated dungeon maps (sim/map_generator.h) in the
// DungeonMaps PNG encoding (sim/map_png.h), so that any tool reading real maps
// reads these too.
//
// Exit status: 0 when every map was written, 1 when one could not be written,
// 2 for a bad command line.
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
#include "cli/cli.h"
#include "cli/output_paths.h"
#include "cli/tool_main.h"

namespace ariadne::tools {
namespace {

constexpr int kExitWriteFailed = 1;
constexpr int kMaxCount = 100000;

constexpr char kUsage[] =
    "usage: ariadne-mapgen --level easy|medium|complex --seed S [--count N]\n"
    "                      [--width W --height H] --out PATH\n"
    "\n"
    "Writes N maps (default 1) of W x H cells (default 640 x 480) for seeds S .. S+N-1 as\n"
    "DungeonMaps PNGs.\n"
    "  --level  per 640 x 480 of area: easy: one room; medium: 2-4 rooms, straight or L\n"
    "           corridors; complex: 5-8 rooms, loops, winding and dead-end corridors\n"
    "  --seed   an unsigned 64-bit integer\n"
    "  --count  1 .. 100000\n"
    "  --width, --height  64 .. 32767 cells, at most 2^26 cells in all\n"
    "  --out    a file ending in .png (N = 1 only), or a directory (created if needed)\n"
    "           that receives <level>_<seed>.png (<level>_<W>x<H>_<seed>.png at another\n"
    "           size than 640 x 480)\n";

struct Options {
  sim::MapLevel level = sim::MapLevel::kMedium;
  uint64_t seed = 0;
  int count = 1;
  int width = 640;
  int height = 480;
  std::string out;
  bool help = false;
};

bool EndsWithPng(std::string_view path) {
  return path.size() > 4 && (path.ends_with(".png") || path.ends_with(".PNG"));
}

// "--flag value" and "--flag=value"; every flag at most once.
Options ParseArgs(int argc, char** argv) {
  Options options;
  CLI::App app;
  cli::SetUpApp(app, cli::RepeatedOption::kError);
  std::string level;
  app.add_option("--level", level)->required()->check(cli::MapLevelName());
  cli::AddSeedOption(app, "--seed", &options.seed)->required();
  cli::AddIntOption(app, "--count", &options.count, 1, kMaxCount);
  cli::AddIntOption(app, "--width", &options.width, 64, 32767);
  cli::AddIntOption(app, "--height", &options.height, 64, 32767);
  app.add_option("--out", options.out)->required()->check(cli::NonEmpty());
  if (!cli::ParseCommandLine(app, argc, argv)) {
    options.help = true;
    return options;
  }
  sim::ParseMapLevel(level, &options.level);  // Checked by cli::MapLevelName().
  // The PNG loader's limit (sim/map_png.h), so that every map written reads back.
  if (int64_t{options.width} * options.height > int64_t{1} << 26) {
    throw cli::UsageError("--width x --height exceeds 2^26 cells");
  }
  if (uint64_t(options.count - 1) > std::numeric_limits<uint64_t>::max() - options.seed) {
    throw cli::UsageError("--seed + --count - 1 exceeds the largest 64-bit seed");
  }
  if (EndsWithPng(options.out) && options.count != 1) {
    throw cli::UsageError("--out names one file but --count is " + std::to_string(options.count) +
                          "; give a directory");
  }
  cli::CheckOutputPaths(
      {}, {{"--out", options.out,
            EndsWithPng(options.out) ? cli::OutputKind::kFile : cli::OutputKind::kFolder}});
  return options;
}

int Run(const Options& options) {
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
  const char* level_name = sim::MapLevelName(options.level);
  std::string error;
  for (int i = 0; i < options.count; ++i) {
    const uint64_t seed = options.seed + uint64_t(i);
    const sim::GroundTruth truth =
        sim::GenerateDungeonMap({options.width, options.height, options.level, seed});
    const bool published = options.width == 640 && options.height == 480;
    const std::string size =
        published ? "" : std::to_string(options.width) + "x" + std::to_string(options.height) + "_";
    const std::string file_name =
        std::string(level_name) + "_" + size + std::to_string(seed) + ".png";
    const std::string path =
        to_directory ? (std::filesystem::path(options.out) / file_name).string() : options.out;
    if (!sim::SaveDungeonMap(truth, path, &error)) {
      std::fprintf(stderr, "ariadne-mapgen: %s\n", error.c_str());
      return kExitWriteFailed;
    }
    std::printf("%s: %s, %d free cells, start (%d, %d)\n", path.c_str(), truth.name.c_str(),
                truth.free_cells, truth.start.x, truth.start.y);
  }
  return 0;
}

}  // namespace
}  // namespace ariadne::tools

int main(int argc, char** argv) {
  using namespace ariadne::tools;
  return ariadne::cli::ToolMain("ariadne-mapgen", kUsage, [&] {
    const Options options = ParseArgs(argc, argv);
    if (options.help) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    return Run(options);
  });
}
