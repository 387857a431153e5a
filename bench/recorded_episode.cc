#include "bench/recorded_episode.h"

#include <filesystem>
#include <string>

#include "ariadne/nearest_frontier_planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_generator.h"
#include "ariadne/sim/map_png.h"

namespace ariadne {

const RecordedEpisode& Recorded(int map) {
  static RecordedEpisode episodes[2];
  RecordedEpisode& r = episodes[map];
  if (!r.positions.empty()) return r;
  const char* names[2] = {"img_10000.png", "img_10030.png"};
  const std::filesystem::path path =
      std::filesystem::path(ARIADNE_SHARED_DIR) / "maps" / "dungeon-dev" / names[map];
  std::string error;
  if (!std::filesystem::exists(path) || !sim::LoadDungeonMap(path.string(), &r.truth, &error)) {
    r.truth = sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 11u + map});
  }
  sim::Episode episode;
  NearestFrontierPlanner planner;
  const sim::EpisodeConfig config;
  if (!episode.Reset(r.truth, config).ok() ||
      !planner.Init(config.observation.max_nodes, config.observation.k).ok()) {
    return r;
  }
  while (!episode.finished()) {
    int next = -1;
    sim::StepResult result;
    if (!planner.Plan(episode.belief(), episode.observation(), &next).ok()) break;
    if (!episode.Step(next, &result).ok()) break;
    r.positions.push_back(episode.robot());
  }
  return r;
}

}  // namespace ariadne
