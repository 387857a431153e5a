#include "trainer/training_run.h"

#include <omp.h>
#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/sim/episode_runner.h"
#include "model_io/model_writer.h"
#include "trainer/checkpoint.h"
#include "trainer/critic_probe.h"
#include "trainer/episode_collector.h"
#include "trainer/heap_settings.h"
#include "trainer/learning_curve.h"
#include "trainer/map_source.h"
#include "trainer/parameters.h"
#include "trainer/replay_buffer.h"
#include "trainer/rollout_labeler.h"

#ifndef ARIADNE_VERSION
#define ARIADNE_VERSION "unknown"
#endif
#ifndef ARIADNE_GIT_COMMIT
#define ARIADNE_GIT_COMMIT "unknown"
#endif

namespace ariadne::trainer {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kSensorRange = 80;  // ../shared/docs/reference-setting.md, "Belief".
constexpr char kCsvHeader[] =
    "kind,episodes,decisions,iterations,hours,return,length,done,alpha,entropy,policy_loss,"
    "critic_loss,mean_q,decisions_per_s,iterations_per_s,clone_loss,rank,staleness";
constexpr int kCsvColumns = 18;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string WithExtension(const std::string& path, const char* extension) {
  return std::filesystem::path(path).replace_extension(extension).string();
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = long(seconds);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return text;
}

// Each taken action's return-to-go in the episode as its critic target, and
// with `imitate` as its policy target too (the warm start's: the soft argmax
// of one target is that action alone), except where labels gave a step its
// critic targets already.
void LabelReturnsToGo(EpisodeRecord* episode, int k, bool imitate) {
  double to_go = 0.0;
  for (int t = int(episode->steps.size()) - 1; t >= 0; --t) {
    StepRecord& step = episode->steps[t];
    to_go += step.reward;
    if (step.action <= 0 || !step.critic_target.empty()) continue;
    step.critic_target.assign(k, std::numeric_limits<float>::quiet_NaN());
    step.critic_target[step.action] = float(to_go);
    if (!imitate) continue;
    step.policy_target.assign(k, std::numeric_limits<float>::quiet_NaN());
    step.policy_target[step.action] = float(to_go);
  }
}

// Running means for the progress line and the log.
struct Window {
  double episodes = 0, returns = 0, lengths = 0, done = 0, decisions = 0;
  double collect_seconds = 0, iterations = 0, learn_seconds = 0;
  double staleness = 0, max_staleness = 0;
  std::vector<double> rank_decisions;  // Per rank that collected, when distributed.
  SacStats stats;                      // The last iteration's.
  void Reset() { *this = Window{}; }
};

// The ground-truth critic's graphs in the replay: the largest kept (a 4x map's
// lattice has about 3,000 free viewpoints) and the room per graph (the paper's
// maps have 200 to 500).
constexpr int kTruthGraphNodes = 8192;
constexpr int kTruthGraphArenaNodes = 512;

// The largest graph the replay keeps: the network's padding in the published
// setting, as the published trainer pads to it; in the scale-free one the
// policy's bounded view (1024 nodes), which the arena of the network's
// padding holds fewer of (ReplayBuffer packs graphs by their size).
int ReplayGraphNodes(const TrainConfig& config) {
  return config.observation == ObservationSetting::kScaleFree
             ? std::max(config.network.max_nodes, config.Observation().PolicyNodeCapacity())
             : config.network.max_nodes;
}

// A replay of `capacity` transitions in `config`'s layout: the graphs the
// policy and the critics take, in the memory of the network's padding.
ReplayBuffer ReplayFor(const TrainConfig& config, int capacity) {
  return ReplayBuffer(capacity, ReplayGraphNodes(config), config.network.k,
                      config.sac.privileged_critic(),
                      int64_t(capacity) * 2 * config.network.max_nodes,
                      config.sac.ground_truth_critic() ? kTruthGraphNodes : 0,
                      int64_t(capacity) * 2 * kTruthGraphArenaNodes);
}

class WorkerPool;

class Trainer {
 public:
  Trainer(const TrainOptions& options, LearnerLink* remote)
      : options_(options),
        remote_(remote),
        config_(options.config),
        sac_(config_.network, config_.sac, options.seed),
        replay_(ReplayFor(config_, config_.replay_capacity)),
        rng_(options.seed) {}

  TrainOutcome Run(std::string* error);
  TrainOutcome Collect(CollectorLink& link, std::string* error);

 private:
  bool LoadMaps(std::string* error);
  TrainOutcome Setup(std::string* error);
  bool WarmStart(std::string* error);
  bool TrainLoop(std::string* error);
  bool CollectOne(const PolicySnapshot& snapshot, std::mt19937_64& rng, EpisodeRecord* out,
                  std::string* error) const;
  // The snapshot the workers collect with.
  bool InstallSnapshot(std::span<const float> policy, uint64_t version, std::string* error);
  // The learner's weights as the next snapshot, here and to the collector ranks.
  bool PublishSnapshot(std::string* error);
  bool CheckMapSizes(std::string* error) const;
  bool SetUpCriticProbe(std::string* error);
  const std::string& ExpertFor(const sim::GroundTruth& truth) const;
  std::shared_ptr<const PolicySnapshot> snapshot() const;
  void Learn(const EpisodeRecord& episode);
  // The next episode to learn from: the local workers' or the collector
  // ranks', whichever comes first; without either, one collected here.
  bool NextEpisode(WorkerPool* pool, RemoteEpisode* next, std::string* error);
  // `workers` collection threads on the latest snapshot, seeded from
  // collection_seed_ as the run's workers first_index onwards.
  std::unique_ptr<WorkerPool> StartWorkers(int workers, int first_index);
  bool Evaluate(std::string* error);
  bool SaveCheckpoint(std::string* error);
  bool WriteModel(const std::string& path, std::string* error);
  void LogRow(const char* kind, double ret, double length, double done, double clone_loss,
              int rank = 0, uint64_t staleness = 0);
  void PrintProgress();
  void PrintRemoteSummary() const;
  bool TimeLeft() const;

  TrainOptions options_;
  LearnerLink* remote_;  // Null: no collector ranks.
  std::deque<RemoteEpisode> remote_queue_;
  bool remote_collecting_ = false;  // Snapshots go out from the first SAC episode, not before.
  uint64_t collection_seed_ = 0;    // The workers' seeds' base (WorkerPool).
  TrainConfig config_;
  DiscreteSac sac_;
  ReplayBuffer replay_;
  std::mt19937_64 rng_;
  MapSource maps_;
  std::vector<std::shared_ptr<const sim::GroundTruth>> eval_maps_;
  sim::EpisodeConfig train_episode_, eval_episode_;
  TrainingProgress progress_;
  Clock::time_point start_;
  double seconds_before_ = 0.0;  // Training time of earlier runs (from the checkpoint).
  Clock::time_point last_checkpoint_, last_progress_;
  std::ofstream csv_;
  std::vector<CurveRow> curve_;
  Window window_;
  std::string last_eval_;
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const PolicySnapshot> snapshot_;
  uint64_t snapshot_version_ = 0;
  TransitionBatch batch_;
  // Decisions the replay buffer could not take: an action the networks mask
  // (an expert's move to node 0) or a graph above ReplayGraphNodes().
  int64_t dropped_ = 0;
  // The critic probe's labelled decisions (critic_probe.h) and its log; null when off.
  std::unique_ptr<ReplayBuffer> probe_;
  std::ofstream probe_csv_;
};

bool Trainer::LoadMaps(std::string* error) {
  if (!maps_.Load(options_.train_maps, 0, config_.levels,
                  options_.train_maps.empty() ? 1.0 : config_.generated_fraction, error)) {
    return false;
  }
  if (!options_.eval_maps.empty() &&
      !LoadMapFolder(options_.eval_maps, config_.eval_maps, &eval_maps_, error)) {
    return false;
  }
  train_episode_.observation = eval_episode_.observation = config_.Observation();
  train_episode_.done_rule = sim::DoneRule::kTraining;
  eval_episode_.done_rule = sim::DoneRule::kTesting;
  return CheckMapSizes(error);
}

TrainOutcome Trainer::Setup(std::string* error) {
  if (!LoadMaps(error)) return TrainOutcome::kBadInput;
  if (config_.critic_probe_maps > 0 && !SetUpCriticProbe(error)) return TrainOutcome::kBadInput;
  if (!options_.resume.empty()) {
    Checkpoint checkpoint;
    if (!ReadCheckpoint(options_.resume, config_, &checkpoint, &sac_, error)) {
      return TrainOutcome::kBadInput;
    }
    std::istringstream(checkpoint.rng) >> rng_;
    progress_ = checkpoint.progress;
    seconds_before_ = progress_.seconds;
  } else if (!options_.init_model.empty()) {
    // Fine-tuning: both networks from a model file; the optimisers and
    // counters start afresh, and the warm start runs as configured.
    DiscreteSac::State& st = sac_.state();
    // A critic of the truth has inputs no model file's critic has: it starts afresh.
    if (!ReadModelParameters(options_.init_model, config_.network, NetworkRole::kPolicy, &st.policy,
                             error) ||
        (!config_.sac.critic_needs_truth() &&
         !ReadModelParameters(options_.init_model, config_.network, NetworkRole::kCritic,
                              &st.critic1, error))) {
      *error = "--init: " + *error;
      return TrainOutcome::kBadInput;
    }
    if (!config_.sac.critic_needs_truth()) st.critic2 = st.target1 = st.target2 = st.critic1;
  }
  // The log goes on where the checkpoint left it; rows after the checkpoint
  // (work that was lost) are dropped so that the curve does not double back.
  std::vector<std::string> kept;
  if (!options_.resume.empty()) {
    std::ifstream in(options_.log_csv);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      CurveRow row;
      std::istringstream fields(line);
      std::string cell;
      std::vector<std::string> cells;
      while (std::getline(fields, cell, ',')) cells.push_back(cell);
      // A torn last line (the run was killed mid-write) is skipped.
      auto number = [&](int i, double* v) {
        char* end = nullptr;
        *v = std::strtod(cells[i].c_str(), &end);
        return end != cells[i].c_str() && *end == '\0';
      };
      row.kind = cells.empty() ? "" : cells[0];
      if (cells.size() != kCsvColumns || !number(1, &row.episodes) || !number(6, &row.length) ||
          !number(8, &row.alpha) || !number(9, &row.entropy) ||
          row.episodes > double(progress_.episodes)) {
        continue;
      }
      curve_.push_back(row);
      kept.push_back(line);
    }
  }
  csv_.open(options_.log_csv, std::ios::trunc);
  if (!csv_) {
    *error = "cannot write the log " + options_.log_csv;
    return TrainOutcome::kBadInput;
  }
  csv_ << kCsvHeader << "\n";
  for (const std::string& line : kept) csv_ << line << "\n";
  csv_.flush();
  return TrainOutcome::kOk;
}

bool Trainer::TimeLeft() const {
  const int max_episodes =
      options_.max_episodes >= 0 ? options_.max_episodes : config_.max_episodes;
  const double hours = options_.hours > 0 ? options_.hours : config_.default_hours;
  if (max_episodes > 0 && progress_.episodes >= max_episodes) return false;
  return SecondsSince(start_) < hours * 3600.0;
}

std::shared_ptr<const PolicySnapshot> Trainer::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

bool Trainer::InstallSnapshot(std::span<const float> policy, uint64_t version, std::string* error) {
  auto next = std::make_shared<PolicySnapshot>();
  if (!next->Build(config_.network, train_episode_.observation, kSensorRange, policy, version,
                   error)) {
    return false;
  }
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_ = std::move(next);
  return true;
}

bool Trainer::PublishSnapshot(std::string* error) {
  if (!InstallSnapshot(sac_.state().policy, ++snapshot_version_, error)) return false;
  if (remote_ != nullptr && remote_collecting_) {
    remote_->Publish(snapshot_version_, collection_seed_, sac_.state().policy);
  }
  return true;
}

// Every map's size must be one the observation takes: the published one takes
// its 640 x 480 window only, the scale-free one any size. Episodes then take
// their map's setting from sim::EpisodeConfigForMap(), which would give a
// published-setting run a spaced lattice its model does not have.
bool Trainer::CheckMapSizes(std::string* error) const {
  std::vector<std::shared_ptr<const sim::GroundTruth>> all = maps_.loaded();
  all.insert(all.end(), eval_maps_.begin(), eval_maps_.end());
  for (const auto& truth : all) {
    ObservationConfig sized;
    if (const Status s =
            train_episode_.observation.ForMapOfSize(truth->width, truth->height, &sized);
        !s.ok()) {
      *error = "map " + truth->name + ": " + s.message() +
               " (the scale-free observation takes any size: --set observation=scale_free)";
      return false;
    }
  }
  return true;
}

const std::string& Trainer::ExpertFor(const sim::GroundTruth& truth) const {
  const bool published_size =
      truth.width == sim::kPublishedMapWidth && truth.height == sim::kPublishedMapHeight;
  return published_size || config_.large_map_expert.empty() ? config_.expert
                                                            : config_.large_map_expert;
}

bool Trainer::CollectOne(const PolicySnapshot& snapshot, std::mt19937_64& rng, EpisodeRecord* out,
                         std::string* error) const {
  const auto truth = maps_.Draw(rng);
  CollectOptions collect;
  collect.episode = sim::EpisodeConfigForMap(*truth, train_episode_);
  const ObservationConfig& obs = collect.episode.observation;
  auto actor = snapshot.MakeActor(config_.collect_greedy, rng(), error, obs.max_nodes);
  if (actor == nullptr) return false;
  std::unique_ptr<GraphPlanner> base;
  std::unique_ptr<RolloutLabeler> labeler;
  if (config_.label_source == LabelSource::kRollouts) {
    base = config_.base_planner == "policy"
               ? snapshot.MakeEvaluatedPlanner(error, obs.max_nodes)
               : baselines::MakePlanner(config_.base_planner, nullptr, obs.max_nodes, obs.k, rng(),
                                        error);
    if (base == nullptr) return false;
    labeler = std::make_unique<RolloutLabeler>(base.get(), config_.network.k);
  }
  std::unique_ptr<GraphPlanner> expert;
  if (config_.label_source == LabelSource::kExpert) {
    expert = baselines::MakePlanner(ExpertFor(*truth), nullptr, obs.max_nodes, obs.k, rng(), error);
    if (expert == nullptr) return false;
  }
  collect.label_fraction = config_.label_fraction;
  collect.rollouts_teach_policy = config_.sac.policy_objective != PolicyObjective::kSac;
  collect.label_margin = config_.label_margin;
  collect.expert = expert.get();
  collect.privileged = config_.sac.privileged_critic();
  collect.ground_truth_critic = config_.sac.ground_truth_critic();
  if (!CollectEpisode(*truth, *actor, collect, labeler.get(), rng(), out, error)) return false;
  out->weights_version = snapshot.version();
  return true;
}

void Trainer::Learn(const EpisodeRecord& episode) {
  int added = 0;
  if (config_.monte_carlo_critic) {
    EpisodeRecord labelled = episode;
    LabelReturnsToGo(&labelled, config_.network.k, /*imitate=*/false);
    added = replay_.Add(labelled);
  } else {
    added = replay_.Add(episode);
  }
  dropped_ += int64_t(episode.steps.size()) - added;
  ++progress_.episodes;
  progress_.decisions += int64_t(episode.steps.size());
  window_.episodes += 1;
  window_.returns += episode.episode_return;
  window_.lengths += episode.length;
  window_.done += episode.done ? 1 : 0;
  window_.decisions += double(episode.steps.size());
  if (replay_.size() == 0 || replay_.size() < config_.warmup_steps) return;
  const Clock::time_point start = Clock::now();
  for (int i = 0; i < config_.updates_per_episode; ++i) {
    replay_.Sample(config_.sac.batch_size, rng_, &batch_);
    window_.stats = sac_.Learn(batch_);
    ++progress_.iterations;
  }
  window_.iterations += config_.updates_per_episode;
  window_.learn_seconds += SecondsSince(start);
}

void Trainer::LogRow(const char* kind, double ret, double length, double done, double clone_loss,
                     int rank, uint64_t staleness) {
  const SacStats& s = window_.stats;
  const double hours = (seconds_before_ + SecondsSince(start_)) / 3600.0;
  char line[512];
  std::snprintf(
      line, sizeof line,
      "%s,%lld,%lld,%lld,%.4f,%.4f,%.2f,%.3f,%.5f,%.4f,%.5f,%.5f,%.4f,%.2f,%.3f,%.5f,%d,%llu", kind,
      (long long)progress_.episodes, (long long)progress_.decisions,
      (long long)progress_.iterations, hours, ret, length, done, sac_.alpha(), s.entropy,
      s.policy_loss, s.critic_loss, s.mean_q,
      window_.collect_seconds > 0 ? window_.decisions / window_.collect_seconds : 0.0,
      window_.learn_seconds > 0 ? window_.iterations / window_.learn_seconds : 0.0, clone_loss,
      rank, (unsigned long long)staleness);
  csv_ << line << "\n";
  csv_.flush();
  curve_.push_back({kind, double(progress_.episodes), length, sac_.alpha(), s.entropy});
}

void Trainer::PrintProgress() {
  if (options_.quiet || window_.episodes == 0) return;
  const double elapsed = SecondsSince(start_);
  const double hours = options_.hours > 0 ? options_.hours : config_.default_hours;
  const int max_episodes =
      options_.max_episodes >= 0 ? options_.max_episodes : config_.max_episodes;
  double eta = hours * 3600.0 - elapsed;
  if (max_episodes > 0 && progress_.episodes > 0) {
    const double per_episode = elapsed / double(std::max<int64_t>(1, progress_.episodes));
    eta = std::min(eta, per_episode * double(max_episodes - progress_.episodes));
  }
  std::printf(
      "[%s] ep %lld | %.0f dec/s | %.2f it/s | return %.2f | length %.0f | done %.0f%% | "
      "alpha %.4f | entropy %.3f | %s| ETA %s\n",
      FormatDuration(elapsed).c_str(), (long long)progress_.episodes,
      window_.collect_seconds > 0 ? window_.decisions / window_.collect_seconds : 0.0,
      window_.learn_seconds > 0 ? window_.iterations / window_.learn_seconds : 0.0,
      window_.returns / window_.episodes, window_.lengths / window_.episodes,
      100.0 * window_.done / window_.episodes, sac_.alpha(), window_.stats.entropy,
      last_eval_.c_str(), FormatDuration(eta).c_str());
  if (remote_ != nullptr) {
    const double seconds = std::max(1e-9, SecondsSince(last_progress_));
    std::string ranks;
    for (size_t r = 0; r < window_.rank_decisions.size(); ++r) {
      char rate[48];
      std::snprintf(rate, sizeof rate, "%s%zu: %.0f", r ? ", " : "", r,
                    window_.rank_decisions[r] / seconds);
      ranks += rate;
    }
    std::printf(
        "  collected dec/s by rank %s | staleness mean %.1f, max %.0f | %lld messages "
        "dropped\n",
        ranks.c_str(), window_.staleness / window_.episodes, window_.max_staleness,
        (long long)remote_->stats().dropped);
  }
  std::fflush(stdout);
}

void Trainer::PrintRemoteSummary() const {
  const RemoteStats& r = remote_->stats();
  int64_t episodes = 0;
  std::string by_rank;
  for (size_t rank = 1; rank < r.episodes.size(); ++rank) {
    episodes += r.episodes[rank];
    by_rank += (rank > 1 ? ", " : "") + std::to_string(r.episodes[rank]);
  }
  std::printf(
      "collector ranks: %lld episodes (%s by rank), %.0f bytes an episode, snapshots of %lld "
      "bytes (%lld sent), %lld messages dropped\n",
      (long long)episodes, by_rank.c_str(),
      episodes > 0 ? double(r.episode_bytes) / double(episodes) : 0.0, (long long)r.snapshot_bytes,
      (long long)r.snapshots_sent, (long long)r.dropped);
}

bool Trainer::SetUpCriticProbe(std::string* error) {
  if (eval_maps_.empty()) {
    *error = "critic_probe_maps needs dev maps (--eval-maps)";
    return false;
  }
  constexpr int kProbeTransitions = 8192;
  constexpr double kProbeLabelFraction = 0.25;
  probe_ = std::make_unique<ReplayBuffer>(ReplayFor(config_, kProbeTransitions));
  const int count = std::min(config_.critic_probe_maps, int(eval_maps_.size()));
  const std::vector<std::shared_ptr<const sim::GroundTruth>> maps(eval_maps_.begin(),
                                                                  eval_maps_.begin() + count);
  if (!CollectCriticProbe(maps, config_.expert, config_.base_planner, kProbeLabelFraction,
                          eval_episode_, config_.sac.privileged_critic(),
                          config_.sac.ground_truth_critic(), options_.seed, probe_.get(), error)) {
    return false;
  }
  const std::string path = WithExtension(options_.out_model, ".probe.csv");
  probe_csv_.open(path, options_.resume.empty() ? std::ios::trunc : std::ios::app);
  if (!probe_csv_) {
    *error = "cannot write " + path;
    return false;
  }
  if (options_.resume.empty()) {
    probe_csv_ << "episodes,iterations,hours,states,centered_rmse,best_agreement,value_bias,"
                  "label_spread,chance_agreement\n";
  }
  return true;
}

bool Trainer::Evaluate(std::string* error) {
  if (probe_ != nullptr) {
    const CriticProbeStats p = MeasureCritic(*probe_, sac_);
    char row[200];
    std::snprintf(row, sizeof row, "%lld,%lld,%.4f,%d,%.4f,%.3f,%.4f,%.4f,%.3f\n",
                  (long long)progress_.episodes, (long long)progress_.iterations,
                  (seconds_before_ + SecondsSince(start_)) / 3600.0, p.states, p.centered_rmse,
                  p.best_agreement, p.value_bias, p.label_spread, p.chance_agreement);
    probe_csv_ << row;
    probe_csv_.flush();
    if (!options_.quiet) {
      std::printf(
          "critic probe: %d states, action differences off by %.3f (rms; %.3f for a "
          "critic blind to actions), best action agreed %.0f%% (%.0f%% by chance), value "
          "bias %.3f\n",
          p.states, p.centered_rmse, p.label_spread, 100.0 * p.best_agreement,
          100.0 * p.chance_agreement, p.value_bias);
    }
  }
  if (eval_maps_.empty()) return true;
  const auto snap = snapshot();
  double length = 0.0, done = 0.0;
  for (const auto& truth : eval_maps_) {
    const sim::EpisodeConfig config = sim::EpisodeConfigForMap(*truth, eval_episode_);
    auto planner = snap->MakeEvaluatedPlanner(error, config.observation.max_nodes);
    if (planner == nullptr) return false;
    sim::Episode episode;
    Status s = episode.Reset(*truth, config);
    if (s.ok()) s = sim::RunEpisode(episode, *planner);
    if (!s.ok()) {
      *error = "evaluation on " + truth->name + ": " + s.message();
      return false;
    }
    length += episode.travel_distance();
    done += episode.done() ? 1.0 : 0.0;
  }
  length /= double(eval_maps_.size());
  done /= double(eval_maps_.size());
  char text[96];
  std::snprintf(text, sizeof text, "dev %.1f (%.0f%% done) ", length, 100.0 * done);
  last_eval_ = text;
  LogRow("eval", 0.0, length, done, 0.0);
  // Model selection on the dev maps: the lowest mean length so far (an
  // unfinished episode counts with its whole length) is kept beside OUT.
  if (length < progress_.best_eval_length) {
    progress_.best_eval_length = length;
    if (!WriteModel(BestModelPath(options_.out_model), error)) return false;
  }
  return true;
}

bool Trainer::SaveCheckpoint(std::string* error) {
  Checkpoint checkpoint;
  checkpoint.config_name = config_.name;
  checkpoint.config_json = config_.ToJson();
  checkpoint.seed = options_.seed;
  checkpoint.progress = progress_;
  checkpoint.progress.seconds = seconds_before_ + SecondsSince(start_);
  std::ostringstream rng;
  rng << rng_;
  checkpoint.rng = rng.str();
  last_checkpoint_ = Clock::now();
  return WriteCheckpoint(options_.checkpoint, checkpoint, sac_, error);
}

bool Trainer::WarmStart(std::string* error) {
  if (config_.clone_episodes <= 0 || progress_.clone_done) return true;
  CollectOptions collect;
  collect.privileged = config_.sac.privileged_critic();
  collect.ground_truth_critic = config_.sac.ground_truth_critic();
  double lengths = 0.0;
  const Clock::time_point start = Clock::now();
  for (int e = 0; e < config_.clone_episodes; ++e) {
    const uint64_t expert_seed = rng_();  // Drawn before the map, as always.
    const auto truth = maps_.Draw(rng_);
    collect.episode = sim::EpisodeConfigForMap(*truth, train_episode_);
    const ObservationConfig& obs = collect.episode.observation;
    auto expert = baselines::MakePlanner(ExpertFor(*truth), nullptr, obs.max_nodes, obs.k,
                                         expert_seed, error);
    if (expert == nullptr) return false;
    EpisodeRecord episode;
    if (!CollectEpisode(*truth, *expert, collect, nullptr, rng_(), &episode, error)) {
      return false;
    }
    LabelReturnsToGo(&episode, config_.network.k, /*imitate=*/true);
    dropped_ += int64_t(episode.steps.size()) - replay_.Add(episode);
    lengths += episode.length;
  }
  if (replay_.size() == 0) {
    *error = "the " + config_.expert + " episodes gave no transition the networks can take";
    return false;
  }
  if (!options_.quiet) {
    std::printf(
        "warm start: %d %s episodes (mean length %.1f) in %.1f s, %d transitions "
        "kept, %lld dropped\n",
        config_.clone_episodes, config_.expert.c_str(), lengths / config_.clone_episodes,
        SecondsSince(start), replay_.size(), (long long)dropped_);
    std::fflush(stdout);
  }
  double clone_loss = 0.0;
  const bool trains_critics = config_.sac.policy_objective != PolicyObjective::kImitationOnly;
  for (int i = 1; i <= config_.clone_iterations; ++i) {
    replay_.Sample(config_.sac.batch_size, rng_, &batch_);
    clone_loss = sac_.CloneStep(batch_.state, batch_.action);
    if (trains_critics) window_.stats = sac_.Update(batch_, /*update_policy=*/false);
    if (i % 100 == 0 || i == config_.clone_iterations) {
      LogRow("clone", 0.0, lengths / config_.clone_episodes, 0.0, clone_loss);
      if (!options_.quiet) {
        std::printf("[%s] clone %d/%d | -log pi(expert) %.4f",
                    FormatDuration(SecondsSince(start_)).c_str(), i, config_.clone_iterations,
                    clone_loss);
        if (trains_critics) std::printf(" | critic loss %.4f", window_.stats.critic_loss);
        std::printf("\n");
        std::fflush(stdout);
      }
    }
  }
  progress_.clone_done = true;
  window_.Reset();
  if (!PublishSnapshot(error) || !Evaluate(error)) return false;
  return SaveCheckpoint(error);
}

// Collection in worker threads: each draws maps and seeds from its own
// generator and runs the latest snapshot; finished episodes queue up for the learner.
// The collection workers of a run are numbered over its ranks: rank 0's
// threads - 1 first, then each collector rank's threads. A run's worker of
// index i draws the same maps and seeds on any layout, so that one collector
// rank of one thread collects as the local worker of --threads 2 does.
int WorkerIndexOnRank(int rank, int threads) {
  return rank == 0 ? 0 : (threads - 1) + (rank - 1) * threads;
}

class WorkerPool {
 public:
  using Collect = std::function<bool(std::mt19937_64&, EpisodeRecord*, std::string*)>;
  // Worker w's generator is seeded from `seed` and its index in the whole
  // run, first_index + w (WorkerIndexOnRank()).
  WorkerPool(int workers, uint64_t seed, Collect collect, int first_index = 0)
      : collect_(std::move(collect)), max_queue_(2 * size_t(workers)) {
    for (int w = 0; w < workers; ++w) {
      const uint64_t index = uint64_t(first_index + w);
      threads_.emplace_back([this, index, seed] { Work(seed + 7919 * (index + 1)); });
    }
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  // The next finished episode; false (with the message) if a worker failed.
  // With `wait` false, *got says whether there was one.
  bool Next(EpisodeRecord* out, double* seconds, std::string* error, bool wait = true,
            bool* got = nullptr) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wait) changed_.wait(lock, [this] { return !queue_.empty() || !error_.empty(); });
    if (got != nullptr) *got = !queue_.empty();
    if (error_.empty() && queue_.empty()) return true;
    if (!error_.empty()) {
      *error = error_;
      return false;
    }
    *out = std::move(queue_.front().first);
    *seconds = queue_.front().second;
    queue_.pop_front();
    changed_.notify_all();
    return true;
  }

 private:
  void Work(uint64_t seed) {
    std::mt19937_64 rng(seed);
    for (;;) {
      EpisodeRecord episode;
      std::string error;
      const Clock::time_point start = Clock::now();
      const bool ok = collect_(rng, &episode, &error);
      const double seconds = SecondsSince(start);
      std::unique_lock<std::mutex> lock(mutex_);
      if (!ok) {
        error_ = error;
        changed_.notify_all();
        return;
      }
      changed_.wait(lock, [this] { return stop_ || queue_.size() < max_queue_; });
      if (stop_) return;
      queue_.emplace_back(std::move(episode), seconds);
      changed_.notify_all();
    }
  }

  Collect collect_;
  const size_t max_queue_;  // Finished episodes waiting for the learner, at most.
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<EpisodeRecord, double>> queue_;
  std::string error_;
  bool stop_ = false;
};

std::unique_ptr<WorkerPool> Trainer::StartWorkers(int workers, int first_index) {
  return std::make_unique<WorkerPool>(
      workers, collection_seed_,
      [this](std::mt19937_64& rng, EpisodeRecord* out, std::string* e) {
        return CollectOne(*snapshot(), rng, out, e);
      },
      first_index);
}

bool Trainer::NextEpisode(WorkerPool* pool, RemoteEpisode* next, std::string* error) {
  next->rank = 0;
  if (remote_ == nullptr) {
    if (pool != nullptr) return pool->Next(&next->episode, &next->collect_seconds, error);
    const Clock::time_point start = Clock::now();
    if (!CollectOne(*snapshot(), rng_, &next->episode, error)) return false;
    next->collect_seconds = SecondsSince(start);
    return true;
  }
  // Room for two episodes per collector: enough to keep the learner busy,
  // few enough that what waits is not stale.
  const size_t capacity = 2 * size_t(remote_->collectors());
  for (;;) {
    remote_->Poll(capacity, &remote_queue_);
    if (!remote_queue_.empty()) {
      *next = std::move(remote_queue_.front());
      remote_queue_.pop_front();
      return true;
    }
    bool got = false;
    if (pool != nullptr &&
        (!pool->Next(&next->episode, &next->collect_seconds, error, false, &got) || got)) {
      return got;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

bool Trainer::TrainLoop(std::string* error) {
  std::unique_ptr<WorkerPool> pool;
  if (options_.threads > 1 || remote_ != nullptr) collection_seed_ = rng_();
  if (options_.threads > 1) {
    omp_set_num_threads(1);
    Eigen::setNbThreads(1);
    pool = StartWorkers(options_.threads - 1, WorkerIndexOnRank(0, options_.threads));
  }
  if (remote_ != nullptr) {
    remote_collecting_ = true;
    remote_->Publish(snapshot_version_, collection_seed_, sac_.state().policy);
  }
  while (TimeLeft()) {
    RemoteEpisode next;
    if (!NextEpisode(pool.get(), &next, error)) return false;
    const EpisodeRecord& episode = next.episode;
    const uint64_t staleness =
        snapshot_version_ - std::min(snapshot_version_, episode.weights_version);
    window_.collect_seconds += next.collect_seconds;
    window_.staleness += double(staleness);
    window_.max_staleness = std::max(window_.max_staleness, double(staleness));
    if (window_.rank_decisions.size() <= size_t(next.rank)) {
      window_.rank_decisions.resize(size_t(next.rank) + 1, 0.0);
    }
    window_.rank_decisions[size_t(next.rank)] += double(episode.steps.size());
    Learn(episode);
    LogRow("train", episode.episode_return, episode.length, episode.done ? 1.0 : 0.0, 0.0,
           next.rank, staleness);
    if (!PublishSnapshot(error)) return false;
    if (config_.eval_interval_episodes > 0 &&
        progress_.episodes % config_.eval_interval_episodes == 0 && !Evaluate(error)) {
      return false;
    }
    if (SecondsSince(last_progress_) >= 10.0) {
      PrintProgress();
      window_.Reset();
      last_progress_ = Clock::now();
    }
    const int interval = options_.checkpoint_seconds > 0 ? options_.checkpoint_seconds
                                                         : config_.checkpoint_interval_seconds;
    if (SecondsSince(last_checkpoint_) >= interval && !SaveCheckpoint(error)) {
      return false;
    }
  }
  PrintProgress();
  // The collectors stop before the last evaluation, which needs no episodes of theirs.
  if (remote_ != nullptr) remote_->Shutdown();
  return true;
}

// A collector rank: the trainer's collection, on the snapshots the learner
// sends. Its workers draw maps and seeds as the run's workers of their index.
TrainOutcome Trainer::Collect(CollectorLink& link, std::string* error) {
  if (!LoadMaps(error)) return TrainOutcome::kBadInput;
  omp_set_num_threads(1);
  Eigen::setNbThreads(1);
  WeightsSnapshot weights;
  if (!link.Weights(/*wait=*/true, &weights)) {
    link.Finish();
    return TrainOutcome::kOk;
  }
  if (!InstallSnapshot(weights.policy, weights.version, error)) return TrainOutcome::kFailed;
  if (!options_.quiet) {
    std::printf("ariadne-train: rank %d (pid %d) collects with %d thread(s)\n", link.rank(),
                int(getpid()), options_.threads);
    std::fflush(stdout);
  }
  collection_seed_ = weights.collection_seed;
  const std::unique_ptr<WorkerPool> pool =
      StartWorkers(options_.threads, WorkerIndexOnRank(link.rank(), options_.threads));
  // The learner's stop is heard between episodes too, so that it never
  // waits for an episode in progress here.
  int sent_on_snapshot = 0;
  while (!link.stopped()) {
    if (link.Weights(sent_on_snapshot >= options_.max_staleness, &weights)) {
      if (!InstallSnapshot(weights.policy, weights.version, error)) return TrainOutcome::kFailed;
      sent_on_snapshot = 0;
    }
    RemoteEpisode next;
    bool got = false;
    if (!pool->Next(&next.episode, &next.collect_seconds, error, /*wait=*/false, &got)) {
      return TrainOutcome::kFailed;
    }
    if (got && !link.stopped()) {
      link.Send(next.episode, next.collect_seconds);
      ++sent_on_snapshot;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  link.Finish();
  return TrainOutcome::kOk;
}

bool Trainer::WriteModel(const std::string& path, std::string* error) {
  model_io::Provenance provenance;
  provenance.trainer_version =
      std::string("ariadne-train ") + ARIADNE_VERSION + " (" + ARIADNE_GIT_COMMIT + ")";
  provenance.config = config_.ToJson();
  provenance.seed = options_.seed;
  provenance.steps = uint64_t(progress_.iterations);
  provenance.created = model_io::IsoTimestampNow();
  char data[256];
  std::snprintf(data, sizeof data, "%s; generated %s maps (fraction %.2f); %lld episodes; %.3f h",
                options_.train_maps.empty() ? "no map folder" : options_.train_maps.c_str(),
                "easy/medium/complex", config_.generated_fraction, (long long)progress_.episodes,
                (seconds_before_ + SecondsSince(start_)) / 3600.0);
  provenance.data = data;
  provenance.evaluation = last_eval_;
  provenance.source = "ariadne-train --config " + config_.name;
  const NetworkConfig& n = config_.network;
  std::vector<uint8_t> bytes;
  if (!model_io::BuildModelFile(
          n, train_episode_.observation, kSensorRange,
          ToNamedTensors(ParameterLayout(n, NetworkRole::kPolicy), sac_.state().policy),
          // A critic of the truth needs inputs the runtime does not make: not in the file.
          config_.sac.critic_needs_truth()
              ? std::vector<model_io::NamedTensor>{}
              : ToNamedTensors(ParameterLayout(n, NetworkRole::kCritic), sac_.state().critic1),
          provenance, &bytes, error)) {
    return false;
  }
  return model_io::WriteFileBytes(path, bytes, error);
}

TrainOutcome Trainer::Run(std::string* error) {
  start_ = last_checkpoint_ = last_progress_ = Clock::now();
  if (const TrainOutcome o = Setup(error); o != TrainOutcome::kOk) return o;
  // The warm start learns on every thread; SAC with workers beside it on one.
  omp_set_num_threads(options_.threads);
  Eigen::setNbThreads(options_.threads);
  if (!options_.quiet) {
    std::printf(
        "ariadne-train: config %s, seed %llu, %d thread(s), %d training maps%s, "
        "%d dev maps; %zu policy + 2 x %zu critic parameters%s\n",
        config_.name.c_str(), (unsigned long long)options_.seed, options_.threads,
        maps_.loaded_count(), config_.generated_fraction > 0 ? " + generated" : "",
        int(eval_maps_.size()), sac_.state().policy.size(), sac_.state().critic1.size(),
        options_.resume.empty() ? "" : ", resumed");
  }
  if (!PublishSnapshot(error) || !WarmStart(error) || !TrainLoop(error) || !Evaluate(error) ||
      !SaveCheckpoint(error) || !WriteModel(options_.out_model, error)) {
    return TrainOutcome::kFailed;
  }
  std::vector<std::pair<std::string, double>> reference;
  if (!WriteLearningCurves(options_.curve_png, "ariadne-train --config " + config_.name, curve_,
                           reference, error)) {
    return TrainOutcome::kFailed;
  }
  if (!options_.quiet) {
    std::printf(
        "wrote %s (%lld episodes, %lld iterations, %.3f h in all; %lld decisions not "
        "replayable), %s, %s, %s\n",
        options_.out_model.c_str(), (long long)progress_.episodes, (long long)progress_.iterations,
        (seconds_before_ + SecondsSince(start_)) / 3600.0, (long long)dropped_,
        options_.checkpoint.c_str(), options_.log_csv.c_str(), options_.curve_png.c_str());
  }
  if (remote_ != nullptr && !options_.quiet) PrintRemoteSummary();
  return TrainOutcome::kOk;
}

}  // namespace

TrainOptions WithDefaultPaths(const TrainOptions& options) {
  TrainOptions resolved = options;
  if (resolved.checkpoint.empty()) resolved.checkpoint = resolved.out_model + ".ckpt";
  if (resolved.log_csv.empty()) resolved.log_csv = WithExtension(resolved.out_model, ".csv");
  if (resolved.curve_png.empty()) resolved.curve_png = WithExtension(resolved.out_model, ".png");
  return resolved;
}

std::string BestModelPath(const std::string& out_model) {
  return WithExtension(out_model, ".best.ariadne");
}

TrainOutcome RunTraining(const TrainOptions& options, std::string* error, LearnerLink* remote) {
  KeepFreedMemory();
  const TrainOptions resolved = WithDefaultPaths(options);
  if (resolved.threads < 1) {
    *error = "threads must be at least 1";
    return TrainOutcome::kBadInput;
  }
  if (!resolved.config.Validate(error)) return TrainOutcome::kBadInput;
  Trainer trainer(resolved, remote);
  return trainer.Run(error);
}

TrainOutcome RunCollection(const TrainOptions& options, CollectorLink& link, std::string* error) {
  KeepFreedMemory();
  if (options.threads < 1 || options.max_staleness < 1) {
    *error = "threads and max_staleness must be at least 1";
    return TrainOutcome::kBadInput;
  }
  if (!options.config.Validate(error)) return TrainOutcome::kBadInput;
  Trainer collector(WithDefaultPaths(options), nullptr);
  return collector.Collect(link, error);
}

}  // namespace ariadne::trainer
