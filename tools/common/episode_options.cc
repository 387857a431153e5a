#include "tools/common/episode_options.h"

#include <filesystem>

#include "ariadne/sim/map_png.h"
#include "ariadne/sim/map_server.h"
#include "cli/tool_main.h"

namespace ariadne::tools {

using cli::AddIntOption;
using cli::UsageError;

void AddEpisodeOptions(CLI::App& app, EpisodeOptions* options) {
  app.add_option("--model", options->model_path);
  AddIntOption(app, "--max-steps", &options->max_steps, 1, kMaxEpisodeSteps);
  cli::AddDoubleOption(app, "--cell-size", &options->cell_size_m, 1e-3, 100.0);
}

std::string ShippedModelPath() { return ARIADNE_SHIPPED_MODEL; }

void ResolveModelForPlanner(bool uses_policy, EpisodeOptions* options) {
  if (!uses_policy) {
    if (!options->model_path.empty()) throw UsageError("--model needs --planner ariadne");
    return;
  }
  if (!options->model_path.empty()) return;
  options->model_path = ShippedModelPath();
  std::error_code error;
  if (!std::filesystem::is_regular_file(options->model_path, error)) {
    throw UsageError("--planner ariadne without --model runs the shipped model " +
                     options->model_path + ", which is missing");
  }
}

bool LoadMapFile(const std::string& path, double cell_size_m, int expected_width,
                 int expected_height, sim::GroundTruth* out, std::string* error) {
  if (path.ends_with(".yaml")) return sim::LoadMapServerMap(path, cell_size_m, out, error);
  return sim::LoadDungeonMap(path, out, error, expected_width, expected_height);
}

bool EpisodeConfigFor(const sim::GroundTruth& truth, const Model* model, sim::EpisodeConfig* out,
                      std::string* error) {
  *out = sim::EpisodeConfigForMap(truth);
  if (model == nullptr) return true;
  const ObservationConfig& window = model->observation_config();
  if (window.map_width != truth.width || window.map_height != truth.height) {
    *error = "the model sees maps of " + std::to_string(window.map_width) + " x " +
             std::to_string(window.map_height) + " cells, the map has " +
             std::to_string(truth.width) + " x " + std::to_string(truth.height);
    return false;
  }
  out->observation = window;
  return true;
}

}  // namespace ariadne::tools
