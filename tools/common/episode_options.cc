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
  const Status sized =
      model->observation_config().ForMapOfSize(truth.width, truth.height, &out->observation);
  if (!sized.ok()) {
    const ObservationConfig& own = model->observation_config();
    *error = "the model does not take a map of " + std::to_string(truth.width) + " x " +
             std::to_string(truth.height) + " cells (its own are " + std::to_string(own.map_width) +
             " x " + std::to_string(own.map_height) + "): " + sized.message();
    return false;
  }
  return true;
}

}  // namespace ariadne::tools
