#include "tools/common/episode_options.h"

#include <filesystem>

#include "cli/tool_main.h"

namespace ariadne::tools {

using cli::AddIntOption;
using cli::UsageError;

void AddEpisodeOptions(CLI::App& app, EpisodeOptions* options) {
  app.add_option("--model", options->model_path);
  AddIntOption(app, "--max-steps", &options->max_steps, 1, kMaxEpisodeSteps);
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

}  // namespace ariadne::tools
