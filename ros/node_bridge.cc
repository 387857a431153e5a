#include "ros/node_bridge.h"

#include <fstream>
#include <iterator>

#include "ariadne/model.h"
#include "ros/exploration_core.h"

namespace ariadne::ros {

struct NodeBridge::Impl {
  std::vector<uint8_t> model_bytes;
  Model model;
  ExplorationCore core;
};

NodeBridge::NodeBridge() : impl_(std::make_unique<Impl>()) {}
NodeBridge::~NodeBridge() = default;

std::string NodeBridge::Init(const BridgeConfig& config) {
  std::ifstream in(config.model_path, std::ios::binary);
  if (!in) return "cannot read model file " + config.model_path;
  impl_->model_bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (const Status s = impl_->model.Load(impl_->model_bytes); !s.ok()) {
    return "model file " + config.model_path + ": " + s.message();
  }
  ExplorationCoreConfig core;
  core.planner = config.planner;
  core.sensor_range_m = config.sensor_range_m;
  core.seed = config.seed;
  core.occupied_threshold = config.occupied_threshold;
  core.large_map_planner = config.large_map_planner;
  core.large_map_cells = config.large_map_cells;
  std::string error;
  if (!impl_->core.Init(impl_->model, core, &error).ok()) return error;
  return "";
}

std::string NodeBridge::OnMap(const BridgeGrid& grid, std::string* warning) {
  const Status s =
      impl_->core.OnMap({grid.data, grid.size, grid.width, grid.height, grid.resolution,
                         grid.origin_x, grid.origin_y, grid.origin_yaw});
  const bool outgrown = s.code() == StatusCode::kOutOfRange;
  *warning = outgrown ? s.message() : "";
  return s.ok() || outgrown ? "" : s.message();
}

std::string NodeBridge::Plan(double x, double y, bool reached, BridgePlan* plan) {
  CorePlan core;
  if (const Status s = impl_->core.Plan(x, y, reached, &core); !s.ok()) return s.message();
  plan->done = core.kind == CorePlanKind::kDone;
  plan->x = core.x;
  plan->y = core.y;
  plan->reason = core.reason;
  plan->fallback = core.fallback;
  return "";
}

bool NodeBridge::started() const { return impl_->core.started(); }
double NodeBridge::cell_size() const { return impl_->core.map().cell_size(); }
std::string NodeBridge::planner_name() const { return impl_->core.planner_name(); }

void NodeBridge::Graph(BridgeGraph* graph) const {
  const ObservationBuilder& obs = impl_->core.observation();
  const MapAdapter& map = impl_->core.map();
  *graph = BridgeGraph{};
  if (!impl_->core.started()) return;
  double x, y;
  for (int i = 0; i < obs.node_count(); ++i) {
    map.ToMetres(obs.node_coords()[i], &x, &y);
    graph->node_x.push_back(x);
    graph->node_y.push_back(y);
    graph->utility.push_back(obs.utilities()[i]);
    for (const int j : obs.neighbors(i)) {
      if (j > i) graph->edges.insert(graph->edges.end(), {i, j});
    }
  }
  for (const Point f : obs.frontiers()) {
    map.ToMetres(f, &x, &y);
    graph->frontier_x.push_back(x);
    graph->frontier_y.push_back(y);
  }
}

}  // namespace ariadne::ros
