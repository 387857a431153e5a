#include "ariadne/sim/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ariadne/checked_size.h"
#include "ariadne/line_of_sight.h"

namespace ariadne::sim {

int StepLimitForMap(const GroundTruth& truth) {
  if (truth.width == kPublishedMapWidth && truth.height == kPublishedMapHeight) return 128;
  return std::max(128, (truth.free_cells + 499) / 500);
}

ObservationConfig ScaleFreeObservation() {
  ObservationConfig o = ObservationConfig{}.WithSpacedLattice(
      kPublishedMapWidth, kPublishedMapHeight, kLargeMapLatticeSpacing);
  o.robot_relative_coords = true;
  o.policy_window = 240;
  o.key_cluster_cells = 80;
  o.max_policy_nodes = 1024;
  return o;
}

EpisodeConfig EpisodeConfigForMap(const GroundTruth& truth, const EpisodeConfig& base) {
  if (truth.width == kPublishedMapWidth && truth.height == kPublishedMapHeight) return base;
  EpisodeConfig config = base;
  // A spaced setting keeps its spacing; the published one takes the default.
  const int spacing = base.observation.lattice_spacing > 0 ? base.observation.lattice_spacing
                                                           : kLargeMapLatticeSpacing;
  config.observation = base.observation.WithSpacedLattice(truth.width, truth.height, spacing);
  config.max_steps = StepLimitForMap(truth);
  return config;
}
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

Status Episode::Reset(const GroundTruth& truth, const EpisodeConfig& config) {
  ARIADNE_ENSURE(truth.width == config.observation.map_width &&
                     truth.height == config.observation.map_height,
                 kInvalidArgument, "map size differs from the configured map size");
  size_t cells = 0;
  ARIADNE_ENSURE(CheckedMul(truth.width, truth.height, &cells) && truth.cells.size() == cells,
                 kInvalidArgument, "ground truth cell count differs from width x height");
  ARIADNE_ENSURE(truth.start.x >= 0 && truth.start.x < truth.width && truth.start.y >= 0 &&
                     truth.start.y < truth.height,
                 kOutOfRange, "start position is outside the map");
  ARIADNE_ENSURE(truth.at(truth.start.x, truth.start.y) == kCellFree, kInvalidArgument,
                 "start position is not free in the ground truth");
  ARIADNE_ENSURE(config.max_steps >= 0, kInvalidArgument, "max_steps must be >= 0");
  if (!builder_ || !(builder_->config() == config.observation)) {
    builder_ = std::make_unique<ObservationBuilder>();
    ARIADNE_RETURN_IF_ERROR(builder_->Init(config.observation));
  }
  SizeFlood(config.observation.max_nodes);
  config_ = config;
  truth_ = &truth;
  belief_.assign(truth.cells.size(), kCellUnknown);
  progress_.robot = truth.start;
  // Room for a whole episode, so that CopyFrom() into it need not allocate.
  trajectory_.reserve(size_t(config.max_steps) + 1);
  trajectory_.assign(1, progress_.robot);
  progress_.travel_distance = 0.0;
  progress_.steps = 0;
  progress_.done = false;
  progress_.failed = false;

  auto start = std::chrono::steady_clock::now();
  const ScanResult scan = ApplyLidarScan(truth, progress_.robot, config_.lidar, belief_.data());
  progress_.last_sensor_ms = MillisecondsSince(start);
  progress_.known_free = scan.newly_free;
  progress_.known_occupied = scan.newly_occupied;
  start = std::chrono::steady_clock::now();
  ARIADNE_RETURN_IF_ERROR(builder_->Reset(belief(), progress_.robot));
  progress_.last_observation_ms = MillisecondsSince(start);
  return Status::Ok();
}

Status Episode::CopyFrom(const Episode& other) {
  ARIADNE_ENSURE(other.started(), kInvalidArgument,
                 "Episode::CopyFrom: the source episode was not Reset");
  if (&other == this) return Status::Ok();
  if (!builder_ || !(builder_->config() == other.builder_->config())) {
    auto builder = std::make_unique<ObservationBuilder>();
    ARIADNE_RETURN_IF_ERROR(builder->Init(other.builder_->config()));
    builder_ = std::move(builder);
  }
  SizeFlood(other.builder_->config().max_nodes);
  ARIADNE_RETURN_IF_ERROR(builder_->CopyFrom(*other.builder_));
  config_ = other.config_;
  truth_ = other.truth_;
  belief_.assign(other.belief_.begin(), other.belief_.end());
  trajectory_.reserve(size_t(config_.max_steps) + 1);
  trajectory_.assign(other.trajectory_.begin(), other.trajectory_.end());
  progress_ = other.progress_;
  return Status::Ok();
}

Status Episode::Step(int target, StepResult* result, MoveRule rule) {
  ARIADNE_ENSURE(truth_ != nullptr, kFailedPrecondition, "Episode::Step called before Reset");
  ARIADNE_ENSURE(result != nullptr, kInvalidArgument, "result must not be null");
  ARIADNE_ENSURE(!finished(), kFailedPrecondition, "episode is already finished");
  const ObservationBuilder& obs = *builder_;
  ARIADNE_ENSURE(target >= 0 && target < obs.node_count(), kOutOfRange,
                 "target node does not exist in the graph");
  ARIADNE_ENSURE(target != obs.current_node(), kInvalidArgument,
                 "target is the robot's own node");
  const auto neighbors = obs.neighbors(obs.current_node());
  const bool linked = std::find(neighbors.begin(), neighbors.end(), target) != neighbors.end();
  const Point next = obs.node_coords()[target];
  bool off_graph = false;
  if (!linked) {
    ARIADNE_ENSURE(rule == MoveRule::kAlongClearLine, kInvalidArgument,
                   "target is not a neighbour of the robot's node");
    ARIADNE_ENSURE(LineOfSightClear(belief(), progress_.robot, next), kInvalidArgument,
                   "target is not a neighbour and the straight line to it is not clear");
    off_graph = true;
  }

  *result = StepResult{};
  result->off_graph = off_graph;
  result->distance =
      std::hypot(double(next.x - progress_.robot.x), double(next.y - progress_.robot.y));
  progress_.travel_distance += result->distance;
  progress_.robot = next;
  trajectory_.push_back(progress_.robot);
  ++progress_.steps;

  auto start = std::chrono::steady_clock::now();
  const ScanResult scan = ApplyLidarScan(*truth_, progress_.robot, config_.lidar, belief_.data());
  progress_.last_sensor_ms = result->sensor_ms = MillisecondsSince(start);
  progress_.known_free += scan.newly_free;
  progress_.known_occupied += scan.newly_occupied;
  start = std::chrono::steady_clock::now();
  const Status updated =
      builder_->Step(belief(), progress_.robot, scan.changed, config_.update_mode);
  if (!updated.ok()) {
    // The robot has moved and sensed but the observation could not follow
    // (a graph over capacity): the episode cannot go on.
    progress_.failed = true;
    return updated;
  }
  progress_.last_observation_ms = result->observation_ms = MillisecondsSince(start);

  result->frontiers_removed = builder_->frontiers_removed();
  result->reward = -result->distance / config_.distance_scale +
                   result->frontiers_removed / config_.frontier_scale;
  progress_.done = CheckDone();
  if (progress_.done) result->reward += config_.done_bonus;
  result->done = progress_.done;
  result->truncated = !progress_.done && progress_.steps >= config_.max_steps;
  return Status::Ok();
}

bool Episode::CheckDone() {
  if (builder_->total_utility() == 0) return true;
  if (config_.done_rule != DoneRule::kTesting) return false;
  return truth_->free_cells - progress_.known_free <= config_.free_cells_margin ||
         !ReachableNodeHasUtility();
}

void Episode::SizeFlood(int max_nodes) {
  flood_queue_.resize(size_t(max_nodes));
  flood_seen_.reserve(size_t(max_nodes));
}

// A flood along the neighbour lists from the robot's node, stopping at the
// first node with utility: near the robot in all but the last steps of an
// episode. The lists, not the edges both ways: Step() moves only to a node of
// the robot's list, and a node's k nearest need not list it back. (Counted
// both ways, most planners end both Willow floors with utility left that only
// one-way edges lead to.)
bool Episode::ReachableNodeHasUtility() {
  const ObservationBuilder& graph = *builder_;
  const auto utility = graph.utilities();
  flood_seen_.assign(size_t(graph.node_count()), 0);
  int head = 0, tail = 0;
  flood_queue_[tail++] = graph.current_node();
  flood_seen_[size_t(graph.current_node())] = 1;
  while (head < tail) {
    const int node = flood_queue_[head++];
    if (utility[node] > 0) return true;
    for (const int32_t next : graph.neighbors(node)) {
      if (!flood_seen_[size_t(next)]) {
        flood_seen_[size_t(next)] = 1;
        flood_queue_[tail++] = next;
      }
    }
  }
  return false;
}

double Episode::explored_ratio() const {
  return truth_ && truth_->free_cells > 0 ? double(progress_.known_free) / truth_->free_cells : 0.0;
}

}  // namespace ariadne::sim
