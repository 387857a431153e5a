// Every exploration planner by the name the tools accept, so that
// ariadne-explore, ariadne-eval, the trainer and the ROS node build them the
// same way. Set-up side: allocates freely (each planner's Init() then takes
// all its memory); failures are nullptr plus a one-line message.
#ifndef ARIADNE_BASELINES_PLANNER_REGISTRY_H_
#define ARIADNE_BASELINES_PLANNER_REGISTRY_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ariadne/graph_planner.h"
#include "ariadne/model.h"

namespace ariadne::baselines {

// The names MakePlanner() takes, in the column order of the paper's Table 1:
// nearest, utility1, utility10, utility25, nbvp, tare_local, ariadne.
std::vector<std::string> AllPlannerNames();

// A planner ready for graphs of up to `max_nodes` nodes with `k` neighbours
// (the episode's ObservationConfig). `seed` seeds the randomised planners
// (nbvp, tare_local) and is ignored by the others. "ariadne" needs `model`
// (loaded, outliving the planner) and is MakeLearnedPlanner()'s, greedy; the
// others ignore it.
// nullptr with a message for an unknown name, a missing model or a failed Init().
std::unique_ptr<GraphPlanner> MakePlanner(const std::string& name, const Model* model,
                                          int max_nodes, int k, uint64_t seed, std::string* error);

// "ariadne" as the simulator evaluates it: the learned policy (greedy, or
// sampled with `seed`) behind the oscillation guard of
// planning/guarded_graph_planner.h, without the robot's done reports and
// fallback (Planner's), as the published setting runs until its own done rule.
std::unique_ptr<GraphPlanner> MakeLearnedPlanner(const Model& model, int max_nodes, int k,
                                                 bool greedy, uint64_t seed, std::string* error);

}  // namespace ariadne::baselines

#endif  // ARIADNE_BASELINES_PLANNER_REGISTRY_H_
