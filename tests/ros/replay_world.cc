#include "tests/ros/replay_world.h"

#include <cmath>

#include "ariadne/cell_values.h"
#include "ariadne/line_of_sight.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/map_png.h"
#include "ariadne/sim/map_server.h"
#include "model_io/model_writer.h"
#include "tools/common/episode_options.h"

namespace ariadne::ros::testing {

// A DungeonMaps map is the episode of ariadne-explore, its graph the node's
// (the same window); a robot's floor is planned on another graph than the
// world's, so there the robot drives to any known free cell along a clear
// line and senses, off any graph.
struct ReplayWorld::Impl {
  sim::GroundTruth truth;
  sim::Episode episode;
  bool off_graph = false;
  sim::LidarConfig lidar;
  std::vector<uint8_t> belief;
  Point robot;
  int steps = 0;
  double length = 0.0;
  int known_free = 0;

  GridView view() const {
    return {belief.data(), truth.width, truth.height, truth.width, CellEncoding::kPublished};
  }
};

ReplayWorld::ReplayWorld() : impl_(std::make_unique<Impl>()) {}
ReplayWorld::~ReplayWorld() = default;

std::string ReplayWorld::Load(const std::string& map_path, double resolution,
                              const std::string& model_path) {
  std::string error;
  const bool map_server = map_path.size() > 5 && map_path.substr(map_path.size() - 5) == ".yaml";
  if (map_server) {
    sim::MapServerFrame frame;
    if (!sim::ReadMapServerFrame(map_path, &frame, &error)) return error;
    resolution_ = frame.resolution;
    origin_x_ = frame.origin_x;
    origin_y_ = frame.origin_y;
    if (!sim::LoadMapServerMap(map_path, resolution_, &impl_->truth, &error)) return error;
    Impl& w = *impl_;
    w.off_graph = true;
    w.belief.assign(w.truth.cells.size(), kCellUnknown);
    w.robot = w.truth.start;
    w.known_free = sim::ApplyLidarScan(w.truth, w.robot, w.lidar, w.belief.data()).newly_free;
    return "";
  } else {
    if (!sim::LoadDungeonMap(map_path, &impl_->truth, &error)) return error;
    resolution_ = resolution;
  }
  std::vector<uint8_t> bytes;
  Model model;
  if (!model_path.empty() && !model_io::LoadModelFile(model_path, &bytes, &model, &error)) {
    return error;
  }
  sim::EpisodeConfig config;
  if (!tools::EpisodeConfigFor(impl_->truth, model_path.empty() ? nullptr : &model, &config,
                               &error)) {
    return error;
  }
  config.done_rule = sim::DoneRule::kTraining;
  config.max_steps = 100000;
  const Status s = impl_->episode.Reset(impl_->truth, config);
  return s.ok() ? "" : s.message();
}

int ReplayWorld::width() const { return impl_->truth.width; }
int ReplayWorld::height() const { return impl_->truth.height; }

void ReplayWorld::Belief(std::vector<int8_t>* data) const {
  const GridView belief = impl_->off_graph ? impl_->view() : impl_->episode.belief();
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
  const Point robot = impl_->off_graph ? impl_->robot : impl_->episode.robot();
  *x = origin_x_ + (robot.x + 0.5) * resolution_;
  *y = origin_y_ + (robot.y + 0.5) * resolution_;
}

std::string ReplayWorld::MoveTo(double x, double y) {
  const Point cell{int(std::floor((x - origin_x_) / resolution_)),
                   int(std::floor((y - origin_y_) / resolution_))};
  if (impl_->off_graph) return DriveTo(cell.x, cell.y);
  const ObservationBuilder& obs = impl_->episode.observation();
  for (int i = 0; i < obs.node_count(); ++i) {
    if (!(obs.node_coords()[i] == cell)) continue;
    sim::StepResult result;
    const Status s = impl_->episode.Step(i, &result, sim::MoveRule::kAlongClearLine);
    return s.ok() ? "" : s.message();
  }
  return "no graph node at the waypoint's cell";
}

std::string ReplayWorld::DriveTo(int x, int y) {
  Impl& w = *impl_;
  const Point cell{x, y};
  const GridView view = w.view();
  if (cell.x < 0 || cell.y < 0 || cell.x >= view.width || cell.y >= view.height) {
    return "waypoint outside the map";
  }
  if (w.truth.at(cell.x, cell.y) != kCellFree) return "waypoint in a wall";
  if (!LineOfSightClear(view, w.robot, cell)) return "no clear line to the waypoint";
  w.length += std::hypot(double(cell.x - w.robot.x), double(cell.y - w.robot.y));
  w.robot = cell;
  ++w.steps;
  w.known_free += sim::ApplyLidarScan(w.truth, w.robot, w.lidar, w.belief.data()).newly_free;
  return "";
}

int ReplayWorld::steps() const { return impl_->off_graph ? impl_->steps : impl_->episode.steps(); }
double ReplayWorld::trajectory_length() const {
  return impl_->off_graph ? impl_->length : impl_->episode.travel_distance();
}
bool ReplayWorld::done() const { return !impl_->off_graph && impl_->episode.done(); }
bool ReplayWorld::on_floor() const { return impl_->off_graph; }
double ReplayWorld::explored() const {
  return impl_->off_graph ? double(impl_->known_free) / impl_->truth.free_cells
                          : impl_->episode.explored_ratio();
}

}  // namespace ariadne::ros::testing
