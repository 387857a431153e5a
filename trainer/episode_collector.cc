#include "trainer/episode_collector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/planning/policy_graph_planner.h"
#include "ariadne/sim/episode_runner.h"

#include "model_io/model_writer.h"
#include "trainer/ground_truth_graph.h"
#include "trainer/parameters.h"
#include "trainer/privileged_features.h"
#include "trainer/rollout_labeler.h"

namespace ariadne::trainer {

bool PolicySnapshot::Build(const NetworkConfig& network, const ObservationConfig& observation,
                           int sensor_range, std::span<const float> policy, uint64_t version,
                           std::string* error) {
  model_io::Provenance provenance;
  provenance.source = "ariadne-train snapshot";
  if (!model_io::BuildModelFile(
          network, observation, sensor_range,
          ToNamedTensors(ParameterLayout(network, NetworkRole::kPolicy), policy), {}, provenance,
          &bytes_, error)) {
    return false;
  }
  model_ = Model();
  if (const Status s = model_.Load(bytes_); !s.ok()) {
    *error = std::string("snapshot does not load: ") + s.message();
    return false;
  }
  version_ = version;
  return true;
}

std::unique_ptr<GraphPlanner> PolicySnapshot::MakeActor(bool greedy, uint64_t seed,
                                                        std::string* error, int max_nodes) const {
  auto planner = std::make_unique<planning::PolicyGraphPlanner>();
  if (max_nodes == 0) max_nodes = model_.observation_config().max_nodes;
  if (const Status s = planner->Init(model_, max_nodes, greedy, seed); !s.ok()) {
    *error = std::string("cannot set up the policy: ") + s.message();
    return nullptr;
  }
  return planner;
}

std::unique_ptr<GraphPlanner> PolicySnapshot::MakeEvaluatedPlanner(std::string* error,
                                                                   int max_nodes) const {
  const ObservationConfig& observation = model_.observation_config();
  return baselines::MakeLearnedPlanner(model_, max_nodes > 0 ? max_nodes : observation.max_nodes,
                                       observation.k, /*greedy=*/true, 0, error);
}

int ActionIndex(const ObservationBuilder& observation, int node) {
  if (node == 0) return -1;
  const auto list = observation.neighbors(observation.current_node());
  const int k = observation.config().k;
  for (int a = 1; a < int(list.size()) && a < k; ++a) {
    if (list[a] == node) return a;
  }
  return -1;
}

namespace {

// The graph the policy sees: the observation's, or with a policy window
// (`view` not null) its key-node view, whose nodes take their source
// nodes' privileged features.
GraphRecord RecordState(const sim::Episode& episode, const CollectOptions& options,
                        planning::KeyNodeGraph* view) {
  const ObservationBuilder& observation = episode.observation();
  if (view == nullptr) {
    GraphRecord record = GraphRecord::FromObservation(observation);
    if (options.privileged) AppendPrivilegedFeatures(episode, &record.privileged);
    return record;
  }
  // Build() fails only for settings CollectEpisode checked, or a graph off
  // the lattice, which the simulator does not make.
  (void)view->Build(observation);
  GraphRecord record = GraphRecord::FromView(*view, observation.config().k);
  if (options.privileged) {
    std::vector<float> all;
    AppendPrivilegedFeatures(episode, &all);
    for (const int32_t source : view->source_nodes()) {
      const float* f = all.data() + size_t(source) * kPrivilegedFeatureDim;
      record.privileged.insert(record.privileged.end(), f, f + kPrivilegedFeatureDim);
    }
  }
  return record;
}

// Records each decision's action (and labels) and each step's reward and new state.
class RecordingObserver final : public sim::EpisodeObserver {
 public:
  RecordingObserver(const CollectOptions& options, RolloutLabeler* labeler,
                    planning::KeyNodeGraph* view, const GroundTruthGraph* truth_graph,
                    uint64_t seed, EpisodeRecord* out)
      : options_(options),
        labeler_(labeler),
        view_(view),
        truth_graph_(truth_graph),
        rng_(seed),
        out_(out) {}

  // The state after the last step (or the first), and the critics' graph of
  // it when they see the truth's.
  bool Record(const sim::Episode& episode) {
    out_->states.push_back(RecordState(episode, options_, view_));
    if (truth_graph_ == nullptr) return true;
    out_->critic_states.emplace_back();
    return truth_graph_->CriticGraph(episode, view_, &out_->critic_states.back(), &error);
  }

  bool OnDecision(const sim::Episode& episode, const sim::Decision& decision) override {
    StepRecord step;
    step.action = ActionIndex(episode.observation(), decision.target);
    if (labeler_ != nullptr && step.action > 0 && uniform_(rng_) < options_.label_fraction) {
      if (!labeler_->Label(episode, &step.critic_target, &error)) return false;
      KeepActionUnlessBeaten(step.action, &step.critic_target);
      if (options_.rollouts_teach_policy) step.policy_target = step.critic_target;
    }
    if (options_.expert != nullptr && !LabelWithExpert(episode, &step)) return false;
    out_->steps.push_back(std::move(step));
    return true;
  }
  bool OnStep(const sim::Episode& episode, const sim::Decision&,
              const sim::StepResult& result) override {
    out_->steps.back().reward = float(result.reward);
    out_->steps.back().done = result.done;
    out_->episode_return += result.reward;
    return Record(episode);
  }
  std::string error;

 private:
  void KeepActionUnlessBeaten(int action, std::vector<float>* q) const {
    if (options_.label_margin <= 0.0 || std::isnan((*q)[action])) return;
    float best = (*q)[action];
    for (const float v : *q) {
      if (!std::isnan(v)) best = std::max(best, v);
    }
    if (best - (*q)[action] >= float(options_.label_margin)) return;
    for (size_t a = 0; a < q->size(); ++a) {
      if (int(a) != action) (*q)[a] = std::numeric_limits<float>::quiet_NaN();
    }
  }

  bool LabelWithExpert(const sim::Episode& episode, StepRecord* step) {
    int node = -1;
    const Status s = options_.expert->Plan(episode.belief(), episode.observation(), &node);
    // An expert with nothing to explore, or a move the networks cannot take, labels nothing.
    if (s.code() == StatusCode::kFailedPrecondition) return true;
    if (!s.ok()) {
      error = std::string("expert ") + options_.expert->name() + ": " + s.message();
      return false;
    }
    const int action = ActionIndex(episode.observation(), node);
    if (action <= 0) return true;
    const int k = episode.observation().config().k;
    step->policy_target.assign(k, std::numeric_limits<float>::quiet_NaN());
    step->policy_target[action] = 0.0f;
    return true;
  }

  const CollectOptions& options_;
  RolloutLabeler* labeler_;
  planning::KeyNodeGraph* view_;
  const GroundTruthGraph* truth_graph_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  EpisodeRecord* out_;
};

}  // namespace

bool CollectEpisode(const sim::GroundTruth& truth, GraphPlanner& actor,
                    const CollectOptions& options, RolloutLabeler* labeler, uint64_t seed,
                    EpisodeRecord* out, std::string* error) {
  sim::Episode episode;
  if (const Status s = episode.Reset(truth, options.episode); !s.ok()) {
    *error = std::string("episode on ") + truth.name + ": " + s.message();
    return false;
  }
  std::unique_ptr<planning::KeyNodeGraph> view;
  const ObservationConfig& setting = episode.observation().config();
  if (setting.policy_window > 0) {
    view = std::make_unique<planning::KeyNodeGraph>();
    if (const Status s = view->Init(setting, setting.max_nodes); !s.ok()) {
      *error = std::string("policy window: ") + s.message();
      return false;
    }
  }
  std::unique_ptr<GroundTruthGraph> truth_graph;
  if (options.ground_truth_critic) {
    truth_graph = std::make_unique<GroundTruthGraph>();
    if (!truth_graph->Build(truth, setting, error)) return false;
  }
  *out = EpisodeRecord{};
  out->map = truth.name;
  RecordingObserver observer(options, labeler, view.get(), truth_graph.get(), seed, out);
  sim::RunReport report;
  const Status s = observer.Record(episode)
                       ? sim::RunEpisode(episode, actor, {}, &observer, &report)
                       : Status::Ok();
  if (!observer.error.empty()) {
    *error = observer.error;
    return false;
  }
  if (!s.ok()) {
    *error = std::string(actor.name()) + " on " + truth.name + ": " + s.message();
    return false;
  }
  // A decision whose step was not made (the planner found nothing) has no transition.
  out->steps.resize(out->states.size() - 1);
  if (truth_graph != nullptr) out->critic_states.resize(out->states.size());
  out->length = episode.travel_distance();
  out->done = episode.done();
  return true;
}

}  // namespace ariadne::trainer
