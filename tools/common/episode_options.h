// The options ariadne-explore and ariadne-eval share, on the command-line
// support of cli/cli.h.
#ifndef ARIADNE_TOOLS_COMMON_EPISODE_OPTIONS_H_
#define ARIADNE_TOOLS_COMMON_EPISODE_OPTIONS_H_

#include <optional>
#include <string>

#include "cli/cli.h"

namespace ariadne::tools {

// The options ariadne-explore and ariadne-eval share: the model file of the
// learned planner and the step limit of an episode.
struct EpisodeOptions {
  std::string model_path;
  std::optional<int> max_steps;  // [1, kMaxEpisodeSteps]; unset: the EpisodeConfig default.
};
inline constexpr int kMaxEpisodeSteps = 100000;
void AddEpisodeOptions(CLI::App& app, EpisodeOptions* options);
// The shipped model (models/default.ariadne of this source tree).
std::string ShippedModelPath();
// The rule both tools apply after parsing: --model needs --planner ariadne,
// and --planner ariadne without --model means the shipped model (a
// UsageError otherwise, or when it is missing).
void ResolveModelForPlanner(bool uses_policy, EpisodeOptions* options);

}  // namespace ariadne::tools

#endif  // ARIADNE_TOOLS_COMMON_EPISODE_OPTIONS_H_
