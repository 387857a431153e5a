#include "ariadne/baselines/planner_registry.h"

#include "ariadne/baselines/nbvp_planner.h"
#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/baselines/tare_local_planner.h"
#include "ariadne/baselines/tare_planner.h"
#include "ariadne/baselines/utility_planner.h"
#include "ariadne/planning/guarded_graph_planner.h"
#include "ariadne/planning/policy_graph_planner.h"

namespace ariadne::baselines {

std::vector<std::string> AllPlannerNames() {
  return {"nearest", "utility1", "utility10", "utility25", "nbvp", "tare_local", "tare", "ariadne"};
}

std::unique_ptr<GraphPlanner> MakePlanner(const std::string& name, const Model* model,
                                          int max_nodes, int k, uint64_t seed, std::string* error) {
  std::unique_ptr<GraphPlanner> planner;
  Status status;
  if (name == "nearest") {
    auto p = std::make_unique<NearestFrontierPlanner>();
    status = p->Init(max_nodes, k);
    planner = std::move(p);
  } else if (name == "utility1" || name == "utility10" || name == "utility25") {
    // The string literals give the planner names of static lifetime.
    auto p = name == "utility1"    ? std::make_unique<UtilityPlanner>(1.0, "utility1")
             : name == "utility10" ? std::make_unique<UtilityPlanner>(10.0, "utility10")
                                   : std::make_unique<UtilityPlanner>(25.0, "utility25");
    status = p->Init(max_nodes, k);
    planner = std::move(p);
  } else if (name == "nbvp") {
    auto p = std::make_unique<NbvpPlanner>();
    status = p->Init(max_nodes, seed);
    planner = std::move(p);
  } else if (name == "tare_local") {
    auto p = std::make_unique<TareLocalPlanner>();
    status = p->Init(max_nodes, k, seed);
    planner = std::move(p);
  } else if (name == "tare") {
    auto p = std::make_unique<TarePlanner>();
    status = p->Init(max_nodes, k, seed);
    planner = std::move(p);
  } else if (name == "ariadne") {
    if (model == nullptr || !model->loaded()) {
      *error = "planner ariadne needs a model file (--model)";
      return nullptr;
    }
    return MakeLearnedPlanner(*model, max_nodes, k, /*greedy=*/true, seed, error);
  } else {
    std::string names;
    for (const std::string& known : AllPlannerNames()) names += (names.empty() ? "" : ", ") + known;
    *error = "unknown planner '" + name + "' (one of " + names + ")";
    return nullptr;
  }
  if (!status.ok()) {
    *error = "cannot set up planner " + name + ": " + status.message();
    return nullptr;
  }
  return planner;
}

std::unique_ptr<GraphPlanner> MakeLearnedPlanner(const Model& model, int max_nodes, int k,
                                                 bool greedy, uint64_t seed, std::string* error) {
  auto policy = std::make_unique<planning::PolicyGraphPlanner>();
  auto guarded = std::make_unique<planning::GuardedGraphPlanner>();
  Status status = policy->Init(model, max_nodes, greedy, seed);
  if (status.ok()) {
    status = guarded->Init(std::move(policy), max_nodes, k,
                           {.deployment_rules = false, .oscillation_guard = true});
  }
  if (!status.ok()) {
    *error = std::string("cannot set up planner ariadne: ") + status.message();
    return nullptr;
  }
  return guarded;
}

}  // namespace ariadne::baselines
