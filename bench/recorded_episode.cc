#include "bench/recorded_episode.h"

#include <filesystem>
#include <string>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"
#include "ariadne/sim/map_png.h"

namespace ariadne {
namespace {

// Keeps the robot's position after every step.
class PositionRecorder : public sim::EpisodeObserver {
 public:
  explicit PositionRecorder(std::vector<Point>* positions) : positions_(positions) {}
  bool OnStep(const sim::Episode& episode, const sim::Decision&, const sim::StepResult&) override {
    positions_->push_back(episode.robot());
    return true;
  }

 private:
  std::vector<Point>* positions_;
};

}  // namespace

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
  baselines::NearestFrontierPlanner planner;
  const sim::EpisodeConfig config;
  if (!episode.Reset(r.truth, config).ok() ||
      !planner.Init(config.observation.max_nodes, config.observation.k).ok()) {
    return r;
  }
  // A planner or step error ends the recording there, as the episode's end does.
  PositionRecorder recorder(&r.positions);
  (void)sim::RunEpisode(episode, planner, {}, &recorder);
  return r;
}

const RecordedEpisode& RecordedFloor(int area, int max_decisions) {
  static RecordedEpisode floors[65];
  RecordedEpisode& r = floors[area];
  if (!r.positions.empty()) return r;
  int side = 1;
  while (side * side < area) ++side;
  r.truth = sim::GenerateDungeonMap({sim::kPublishedMapWidth * side,
                                     sim::kPublishedMapHeight * side, sim::MapLevel::kComplex, 1});
  sim::EpisodeConfig config = sim::EpisodeConfigForMap(r.truth);
  config.observation = ObservationConfig{}.WithSpacedLattice(r.truth.width, r.truth.height,
                                                             sim::kLargeMapLatticeSpacing);
  config.max_steps = max_decisions;
  sim::Episode episode;
  baselines::NearestFrontierPlanner planner;
  if (!episode.Reset(r.truth, config).ok() ||
      !planner.Init(config.observation.max_nodes, config.observation.k).ok()) {
    return r;
  }
  PositionRecorder recorder(&r.positions);
  (void)sim::RunEpisode(episode, planner, {}, &recorder);
  return r;
}

}  // namespace ariadne
