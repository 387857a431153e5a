// The options ariadne-explore and ariadne-eval share, on the command-line
// support of cli/cli.h.
#ifndef ARIADNE_TOOLS_COMMON_EPISODE_OPTIONS_H_
#define ARIADNE_TOOLS_COMMON_EPISODE_OPTIONS_H_

#include <optional>
#include <string>

#include "ariadne/model.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/ground_truth.h"
#include "cli/cli.h"

namespace ariadne::tools {

// The options ariadne-explore and ariadne-eval share: the model file of the
// learned planner, the step limit of an episode and the cell size of a
// map_server map.
struct EpisodeOptions {
  std::string model_path;
  std::optional<int> max_steps;  // [1, kMaxEpisodeSteps]; unset: the EpisodeConfig default.
  double cell_size_m = 0.05;     // --cell-size: a 4 m lidar spans the model's 80 cells.
};
inline constexpr int kMaxEpisodeSteps = 100000;
void AddEpisodeOptions(CLI::App& app, EpisodeOptions* options);
// The shipped model (models/default.ariadne of this source tree).
std::string ShippedModelPath();
// The rule both tools apply after parsing: --model needs --planner ariadne,
// and --planner ariadne without --model means the shipped model (a
// UsageError otherwise, or when it is missing).
void ResolveModelForPlanner(bool uses_policy, EpisodeOptions* options);

// A map file as a world: a map_server .yaml at `cell_size_m` metres a cell
// (sim/map_server.h), else a DungeonMaps PNG, of expected_width x
// expected_height when those are > 0 (sim/map_png.h).
bool LoadMapFile(const std::string& path, double cell_size_m, int expected_width,
                 int expected_height, sim::GroundTruth* out, std::string* error);

// The test setting for `truth` (sim::EpisodeConfigForMap), with `model`'s
// observation when one is given; false with a message naming both sizes when
// the model's window is not the map's size.
bool EpisodeConfigFor(const sim::GroundTruth& truth, const Model* model, sim::EpisodeConfig* out,
                      std::string* error);

}  // namespace ariadne::tools

#endif  // ARIADNE_TOOLS_COMMON_EPISODE_OPTIONS_H_
