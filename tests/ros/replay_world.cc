#include "tests/ros/replay_world.h"

#include <cmath>

#include "ariadne/cell_values.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_png.h"

namespace ariadne::ros::testing {

struct ReplayWorld::Impl {
  sim::GroundTruth truth;
  sim::Episode episode;
};

ReplayWorld::ReplayWorld() : impl_(std::make_unique<Impl>()) {}
ReplayWorld::~ReplayWorld() = default;

std::string ReplayWorld::Load(const std::string& map_path, double resolution) {
  std::string error;
  if (!sim::LoadDungeonMap(map_path, &impl_->truth, &error)) return error;
  resolution_ = resolution;
  sim::EpisodeConfig config;
  config.done_rule = sim::DoneRule::kTraining;
  config.max_steps = 100000;
  const Status s = impl_->episode.Reset(impl_->truth, config);
  return s.ok() ? "" : s.message();
}

int ReplayWorld::width() const { return impl_->truth.width; }
int ReplayWorld::height() const { return impl_->truth.height; }

void ReplayWorld::Belief(std::vector<int8_t>* data) const {
  const GridView belief = impl_->episode.belief();
  data->resize(size_t(belief.width) * belief.height);
  for (int y = 0; y < belief.height; ++y) {
    for (int x = 0; x < belief.width; ++x) {
      const uint8_t v = belief.cells[size_t(y) * belief.stride + x];
      (*data)[size_t(y) * belief.width + x] = v == kCellFree       ? 0
                                              : v == kCellOccupied ? 100
                                                                   : int8_t(-1);
    }
  }
}

void ReplayWorld::Robot(double* x, double* y) const {
  const Point robot = impl_->episode.robot();
  *x = (robot.x + 0.5) * resolution_;
  *y = (robot.y + 0.5) * resolution_;
}

std::string ReplayWorld::MoveTo(double x, double y) {
  const Point cell{int(std::floor(x / resolution_)), int(std::floor(y / resolution_))};
  const ObservationBuilder& obs = impl_->episode.observation();
  for (int i = 0; i < obs.node_count(); ++i) {
    if (!(obs.node_coords()[i] == cell)) continue;
    sim::StepResult result;
    const Status s = impl_->episode.Step(i, &result, sim::MoveRule::kAlongClearLine);
    return s.ok() ? "" : s.message();
  }
  return "no graph node at the waypoint's cell";
}

int ReplayWorld::steps() const { return impl_->episode.steps(); }
double ReplayWorld::trajectory_length() const { return impl_->episode.travel_distance(); }
bool ReplayWorld::done() const { return impl_->episode.done(); }

}  // namespace ariadne::ros::testing
