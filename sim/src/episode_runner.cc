#include "ariadne/sim/episode_runner.h"

#include <chrono>

namespace ariadne::sim {

Status RunEpisode(Episode& episode, GraphPlanner& planner, const RunOptions& options,
                  EpisodeObserver* observer, RunReport* report) {
  RunReport local;
  RunReport& r = report != nullptr ? *report : local;
  r = RunReport{};
  ARIADNE_ENSURE(episode.started(), kFailedPrecondition, "RunEpisode called before Episode::Reset");
  ARIADNE_ENSURE(options.max_steps >= 0, kInvalidArgument, "RunOptions::max_steps must be >= 0");
  if (options.reset_planner) planner.Reset();
  const MoveRule rule =
      planner.MovesAlongGraph() ? MoveRule::kAlongEdge : MoveRule::kAlongClearLine;

  while (!episode.finished()) {
    if (options.max_steps > 0 && r.steps == options.max_steps) {
      r.stop = RunStop::kStepBudget;
      return Status::Ok();
    }
    Decision& d = r.last;
    d = Decision{};
    d.step = episode.steps() + 1;
    d.from = episode.observation().current_node();
    int target = -1;
    const auto start = std::chrono::steady_clock::now();
    const Status planned = planner.Plan(episode.belief(), episode.observation(), &target);
    d.plan_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!planned.ok()) {
      r.status = planned;
      if (planned.code() == StatusCode::kFailedPrecondition) {
        r.stop = RunStop::kNoTarget;
        return Status::Ok();
      }
      r.stop = RunStop::kPlannerError;
      return planned;
    }
    d.target = target;
    if (observer != nullptr && !observer->OnDecision(episode, d)) {
      r.stop = RunStop::kObserver;
      return Status::Ok();
    }

    StepResult result;
    if (const Status stepped = episode.Step(target, &result, rule); !stepped.ok()) {
      r.stop = RunStop::kStepError;
      r.status = stepped;
      return stepped;
    }
    ++r.steps;
    if (observer != nullptr && !observer->OnStep(episode, d, result)) {
      r.stop = RunStop::kObserver;
      return Status::Ok();
    }
  }
  r.stop = RunStop::kFinished;
  return Status::Ok();
}

}  // namespace ariadne::sim
