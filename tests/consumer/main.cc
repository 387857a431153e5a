// Plans one viewpoint with the installed runtime: loads MODEL, explores from
// the middle of a free room and prints the model's schema version (read
// through the installed schema header) and the planned target; then the same
// with the installed nearest-frontier planner through a Planner.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/planner.h"
#include "ariadne/schema/model_generated.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ariadne_consumer MODEL.ariadne\n");
    return 2;
  }
  std::ifstream file(argv[1], std::ios::binary);
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(file), {}};
  ariadne::Model model;
  ariadne::Planner planner;
  ariadne::Status status = model.Load(bytes);
  if (status.ok()) status = planner.Init(model, {});
  const int width = model.observation_config().map_width;
  const int height = model.observation_config().map_height;
  std::vector<uint8_t> cells(size_t(width) * height, ariadne::kCellUnknown);
  for (int y = height / 3; y < 2 * height / 3; ++y) {
    for (int x = width / 3; x < 2 * width / 3; ++x)
      cells[size_t(y) * width + x] = ariadne::kCellFree;
  }
  const ariadne::GridView grid{cells.data(), width, height, width};
  if (status.ok()) status = planner.Reset(grid, {width / 2, height / 2});
  ariadne::PlanResult plan;
  if (status.ok()) status = planner.Plan(&plan);
  if (!status.ok()) {
    std::fprintf(stderr, "ariadne_consumer: %s\n", status.message());
    return 1;
  }
  std::printf("ariadne_consumer: schema_version %u model, next viewpoint (%d, %d), node %d\n",
              ariadne::schema::GetModel(bytes.data())->schema_version(), plan.target.x,
              plan.target.y, plan.node);

  const ariadne::ObservationConfig& observation = model.observation_config();
  ariadne::baselines::NearestFrontierPlanner nearest;
  ariadne::Planner classical;
  status = nearest.Init(observation.max_nodes, observation.k);
  if (status.ok()) status = classical.Init(nearest, observation, {});
  if (status.ok()) status = classical.Reset(grid, {width / 2, height / 2});
  if (status.ok()) status = classical.Plan(&plan);
  if (!status.ok()) {
    std::fprintf(stderr, "ariadne_consumer: %s: %s\n", classical.planner_name(), status.message());
    return 1;
  }
  std::printf("ariadne_consumer: %s, next viewpoint (%d, %d), node %d\n", classical.planner_name(),
              plan.target.x, plan.target.y, plan.node);
  return 0;
}
