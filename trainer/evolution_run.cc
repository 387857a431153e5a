#include "trainer/evolution_run.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <thread>

#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "model_io/model_writer.h"
#include "trainer/episode_collector.h"
#include "trainer/learning_curve.h"
#include "trainer/map_source.h"
#include "trainer/parameters.h"
#include "trainer/training_run.h"

namespace ariadne::trainer {
namespace {

using Clock = std::chrono::steady_clock;
using MapList = std::vector<std::shared_ptr<const sim::GroundTruth>>;
constexpr char kCheckpointMagic[] = "ariadne-evolve checkpoint 1";

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string WithExtension(const std::string& path, const std::string& extension) {
  return std::filesystem::path(path).replace_extension(extension).string();
}

// What a run's checkpoint must agree on with the command line that resumes it.
nlohmann::json SettingsJson(const EvolutionOptions& o) {
  nlohmann::json settings = {
      {"init_model", std::filesystem::path(o.init_model).filename().string()},
      {"tuned_prefixes", o.settings.tuned_prefixes},
      {"pairs", o.settings.pairs},
      {"sigma", o.settings.sigma},
      {"learning_rate", o.settings.learning_rate},
      {"maps_per_iteration", o.maps_per_iteration},
      {"seed", o.seed}};
  // Only where it is not 1, so that a run of one folder resumes a checkpoint
  // written before folders could repeat.
  if (o.train_maps.size() != 1) settings["train_folders"] = o.train_maps.size();
  return settings;
}

struct EpisodeOutcome {
  double length = 0.0;
  bool done = false;
  double cost() const { return done ? length : 2.0 * length; }
};

class Evolution {
 public:
  explicit Evolution(const EvolutionOptions& options) : options_(options) {}
  EvolutionOutcome Run(std::string* error);

 private:
  bool Load(std::string* error);
  // The outcome of every (snapshot, map) pair, over options_.threads threads.
  bool RunEpisodes(const std::vector<std::unique_ptr<PolicySnapshot>>& snapshots,
                   const MapList& maps, std::vector<std::vector<EpisodeOutcome>>* out,
                   std::string* error) const;
  bool Snapshot(const std::vector<float>& weights, std::unique_ptr<PolicySnapshot>* out,
                std::string* error) const;
  // Training maps of iteration `t`: maps_per_iteration distinct ones of each
  // folder, drawn from (seed, t).
  MapList IterationMaps(int64_t t) const;
  bool Iterate(std::string* error);
  bool Evaluate(std::string* error);
  bool WriteModel(const std::string& path, const std::vector<float>& policy,
                  std::string* error) const;
  bool SaveCheckpoint(std::string* error);
  bool ReadCheckpoint(std::string* error);
  void Log(const std::string& row);
  // "DIR (N maps), ...": the training folders, for the model's provenance and the progress line.
  std::string TrainingMapsText() const;

  EvolutionOptions options_;
  std::vector<uint8_t> init_bytes_;
  Model init_;
  std::vector<float> critic_;
  std::vector<MapList> train_maps_;  // One list per training folder.
  std::vector<MapList> eval_maps_;
  AntitheticEs es_;
  // The start's mean length per evaluation folder, and the best relative score.
  std::vector<double> start_eval_;
  double best_eval_ = 1e300;
  double seconds_before_ = 0.0;
  Clock::time_point start_ = Clock::now();
  std::ofstream log_;
};

bool Evolution::Load(std::string* error) {
  Status s = Status::Ok();
  if (!model_io::ReadFileBytes(options_.init_model, &init_bytes_, error)) return false;
  s = init_.Load(init_bytes_);
  if (!s.ok()) {
    *error = options_.init_model + ": " + s.message();
    return false;
  }
  std::vector<float> policy;
  if (!ReadModelParameters(options_.init_model, init_.network(), NetworkRole::kPolicy, &policy,
                           error)) {
    return false;
  }
  if (init_.has_critic() && !ReadModelParameters(options_.init_model, init_.network(),
                                                 NetworkRole::kCritic, &critic_, error)) {
    return false;
  }
  const ParameterLayout layout(init_.network(), NetworkRole::kPolicy);
  if (!es_.Init(layout, std::move(policy), options_.settings, options_.seed, error)) return false;
  for (const std::string& folder : options_.train_maps) {
    train_maps_.emplace_back();
    if (!LoadMapFolder(folder, 0, &train_maps_.back(), error)) return false;
    if (int(train_maps_.back().size()) < options_.maps_per_iteration) {
      *error = folder + " has " + std::to_string(train_maps_.back().size()) +
               " maps, fewer than the " + std::to_string(options_.maps_per_iteration) +
               " an iteration takes from each folder";
      return false;
    }
  }
  for (const std::string& folder : options_.eval_maps) {
    eval_maps_.emplace_back();
    if (!LoadMapFolder(folder, 0, &eval_maps_.back(), error)) return false;
  }
  return true;
}

bool Evolution::Snapshot(const std::vector<float>& weights, std::unique_ptr<PolicySnapshot>* out,
                         std::string* error) const {
  *out = std::make_unique<PolicySnapshot>();
  return (*out)->Build(init_.network(), init_.observation_config(), init_.sensor_range(), weights,
                       uint64_t(es_.iteration()), error);
}

bool Evolution::RunEpisodes(const std::vector<std::unique_ptr<PolicySnapshot>>& snapshots,
                            const MapList& maps, std::vector<std::vector<EpisodeOutcome>>* out,
                            std::string* error) const {
  const int jobs = int(snapshots.size() * maps.size());
  out->assign(snapshots.size(), std::vector<EpisodeOutcome>(maps.size()));
  std::vector<std::string> errors(jobs);
  std::atomic<int> next{0};
  sim::EpisodeConfig base;
  base.observation = init_.observation_config();
  base.done_rule = sim::DoneRule::kTesting;
  auto work = [&] {
    for (int j = next++; j < jobs; j = next++) {
      const int member = j / int(maps.size()), m = j % int(maps.size());
      const sim::EpisodeConfig config = sim::EpisodeConfigForMap(*maps[m], base);
      auto planner =
          snapshots[member]->MakeEvaluatedPlanner(&errors[j], config.observation.max_nodes);
      if (planner == nullptr) continue;
      sim::Episode episode;
      Status s = episode.Reset(*maps[m], config);
      if (s.ok()) s = sim::RunEpisode(episode, *planner);
      if (!s.ok()) {
        errors[j] = maps[m]->name + ": " + s.message();
        continue;
      }
      (*out)[member][m] = {episode.travel_distance(), episode.done()};
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < options_.threads; ++t) workers.emplace_back(work);
  work();
  for (std::thread& w : workers) w.join();
  for (const std::string& e : errors) {
    if (!e.empty()) {
      *error = e;
      return false;
    }
  }
  return true;
}

MapList Evolution::IterationMaps(int64_t t) const {
  std::mt19937_64 rng(options_.seed * 0x2545f4914f6cdd1dull + uint64_t(t));
  MapList maps;
  for (const MapList& folder : train_maps_) {
    std::vector<int> order(folder.size());
    std::iota(order.begin(), order.end(), 0);
    for (int i = 0; i < options_.maps_per_iteration; ++i) {
      std::uniform_int_distribution<int> pick(i, int(order.size()) - 1);
      std::swap(order[i], order[pick(rng)]);
      maps.push_back(folder[order[i]]);
    }
  }
  return maps;
}

bool Evolution::Iterate(std::string* error) {
  const int pairs = options_.settings.pairs;
  // Member 0 is the centre; 2p + 1 and 2p + 2 are pair p's + and -.
  std::vector<std::unique_ptr<PolicySnapshot>> snapshots(2 * pairs + 1);
  if (!Snapshot(es_.center(), &snapshots[0], error)) return false;
  for (int p = 0; p < pairs; ++p) {
    if (!Snapshot(es_.Member(p, +1), &snapshots[2 * p + 1], error) ||
        !Snapshot(es_.Member(p, -1), &snapshots[2 * p + 2], error)) {
      return false;
    }
  }
  const MapList maps = IterationMaps(es_.iteration());
  std::vector<std::vector<EpisodeOutcome>> outcomes;
  if (!RunEpisodes(snapshots, maps, &outcomes, error)) return false;
  std::vector<double> scores(pairs, 0.0);
  double changed = 0.0;
  for (int p = 0; p < pairs; ++p) {
    for (size_t m = 0; m < maps.size(); ++m) {
      const double plus = outcomes[2 * p + 1][m].cost(), minus = outcomes[2 * p + 2][m].cost();
      scores[p] += (minus - plus) / outcomes[0][m].cost() / double(maps.size());
      changed += plus != minus ? 1.0 : 0.0;
    }
  }
  double length = 0.0, done = 0.0, spread = 0.0;
  for (size_t m = 0; m < maps.size(); ++m) {
    length += outcomes[0][m].length / double(maps.size());
    done += outcomes[0][m].done ? 1.0 / double(maps.size()) : 0.0;
  }
  for (double s : scores) spread += s * s / pairs;
  const int64_t t = es_.iteration();
  es_.Update(scores);
  char row[256];
  std::snprintf(row, sizeof row, "iteration,%lld,%.4f,,%.2f,%.3f,%.5f,%.3f,%.4f", (long long)t,
                (seconds_before_ + SecondsSince(start_)) / 3600.0, length, done, std::sqrt(spread),
                changed / (pairs * double(maps.size())), es_.last_step_norm());
  Log(row);
  if (!options_.quiet) {
    std::printf(
        "[%.2f h] iteration %lld | centre %.1f (%.0f%% done) on its %zu maps | "
        "pair score rms %.4f | %.0f%% of pair episodes differ | step %.3f\n",
        (seconds_before_ + SecondsSince(start_)) / 3600.0, (long long)t, length, 100.0 * done,
        maps.size(), std::sqrt(spread), 100.0 * changed / (pairs * double(maps.size())),
        es_.last_step_norm());
    std::fflush(stdout);
  }
  return true;
}

bool Evolution::Evaluate(std::string* error) {
  if (eval_maps_.empty()) return true;
  std::vector<std::unique_ptr<PolicySnapshot>> centre(1);
  if (!Snapshot(es_.center(), &centre[0], error)) return false;
  double relative = 0.0;
  const bool first = start_eval_.empty();
  for (size_t f = 0; f < eval_maps_.size(); ++f) {
    std::vector<std::vector<EpisodeOutcome>> outcomes;
    if (!RunEpisodes(centre, eval_maps_[f], &outcomes, error)) return false;
    double length = 0.0, done = 0.0;
    for (const EpisodeOutcome& o : outcomes[0]) {
      length += o.length / double(outcomes[0].size());
      done += o.done ? 1.0 / double(outcomes[0].size()) : 0.0;
    }
    if (first) start_eval_.push_back(length);
    relative += length / start_eval_[f] / double(eval_maps_.size());
    char row[512];
    std::snprintf(row, sizeof row, "eval,%lld,%.4f,%s,%.2f,%.3f,,,", (long long)es_.iteration(),
                  (seconds_before_ + SecondsSince(start_)) / 3600.0,
                  std::filesystem::path(options_.eval_maps[f]).filename().c_str(), length, done);
    Log(row);
    if (!options_.quiet) {
      std::printf("  eval %s: %.1f (%.0f%% done)\n", options_.eval_maps[f].c_str(), length,
                  100.0 * done);
    }
  }
  // Model selection: the lowest mean length relative to the start, over the folders.
  if (relative < best_eval_) {
    best_eval_ = relative;
    if (!WriteModel(BestModelPath(options_.out_model), es_.center(), error)) return false;
  }
  // The curves of every evaluation so far, resumed runs' included: the log holds them.
  return WriteEvolutionCurves(WithExtension(options_.out_model, ".csv"),
                              WithExtension(options_.out_model, ".png"),
                              "ariadne-evolve --init " + options_.init_model, error);
}

bool Evolution::WriteModel(const std::string& path, const std::vector<float>& policy,
                           std::string* error) const {
  model_io::Provenance provenance;
  provenance.trainer_version = "ariadne-evolve";
  provenance.config = SettingsJson(options_).dump();
  provenance.seed = options_.seed;
  provenance.steps = uint64_t(es_.iteration());
  provenance.created = model_io::IsoTimestampNow();
  provenance.data = TrainingMapsText();
  provenance.source = "ariadne-evolve --init " + options_.init_model;
  const NetworkConfig& n = init_.network();
  std::vector<uint8_t> bytes;
  if (!model_io::BuildModelFile(
          n, init_.observation_config(), init_.sensor_range(),
          ToNamedTensors(ParameterLayout(n, NetworkRole::kPolicy), policy),
          critic_.empty() ? std::vector<model_io::NamedTensor>{}
                          : ToNamedTensors(ParameterLayout(n, NetworkRole::kCritic), critic_),
          provenance, &bytes, error)) {
    return false;
  }
  return model_io::WriteFileBytes(path, bytes, error);
}

// A JSON line (settings, counters, evaluation state), then the state's float
// arrays as raw little-endian floats in the order the line lists their sizes.
bool Evolution::SaveCheckpoint(std::string* error) {
  const AntitheticEs::State s = es_.state();
  nlohmann::json header = {
      {"magic", kCheckpointMagic},
      {"settings", SettingsJson(options_)},
      {"iteration", s.iteration},
      {"adam_steps", s.adam_steps},
      {"seconds", seconds_before_ + SecondsSince(start_)},
      {"start_eval", start_eval_},
      {"best_eval", best_eval_},
      {"sizes", {s.center.size(), s.scales.size(), s.first_moment.size(), s.second_moment.size()}}};
  const std::string path = options_.resume.empty() ? options_.out_model + ".ckpt" : options_.resume;
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary);
    out << header.dump() << '\n';
    for (const auto* v : {&s.center, &s.scales, &s.first_moment, &s.second_moment}) {
      out.write(reinterpret_cast<const char*>(v->data()), std::streamsize(v->size() * 4));
    }
    if (!out) {
      *error = "cannot write " + temporary;
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    *error = "cannot rename " + temporary + " to " + path + ": " + ec.message();
    return false;
  }
  return true;
}

bool Evolution::ReadCheckpoint(std::string* error) {
  std::ifstream in(options_.resume, std::ios::binary);
  std::string line;
  std::getline(in, line);
  const nlohmann::json header = nlohmann::json::parse(line, nullptr, false);
  if (header.is_discarded() || !header.is_object() ||
      header.value("magic", "") != kCheckpointMagic) {
    *error = options_.resume + " is not an ariadne-evolve checkpoint";
    return false;
  }
  AntitheticEs::State s;
  std::vector<size_t> sizes;
  try {
    if (header.at("settings") != SettingsJson(options_)) {
      *error = options_.resume + " was written with other settings: " + header["settings"].dump();
      return false;
    }
    sizes = header.at("sizes").get<std::vector<size_t>>();
    s.iteration = header.at("iteration").get<int64_t>();
    s.adam_steps = header.at("adam_steps").get<int64_t>();
    seconds_before_ = header.at("seconds").get<double>();
    start_eval_ = header.at("start_eval").get<std::vector<double>>();
    best_eval_ = header.at("best_eval").get<double>();
  } catch (const nlohmann::json::exception& e) {
    *error = options_.resume + ": a malformed header (" + e.what() + ")";
    return false;
  }
  std::vector<float>* arrays[] = {&s.center, &s.scales, &s.first_moment, &s.second_moment};
  if (sizes.size() != 4) {
    *error = options_.resume + ": a malformed header";
    return false;
  }
  for (int i = 0; i < 4; ++i) {
    if (sizes[i] > (size_t(1) << 26)) {
      *error = options_.resume + ": an array of " + std::to_string(sizes[i]) + " values";
      return false;
    }
    arrays[i]->resize(sizes[i]);
    in.read(reinterpret_cast<char*>(arrays[i]->data()), std::streamsize(sizes[i] * 4));
  }
  if (!in) {
    *error = options_.resume + " is truncated";
    return false;
  }
  if (start_eval_.size() != eval_maps_.size() && !start_eval_.empty()) {
    *error = options_.resume + " was evaluated on " + std::to_string(start_eval_.size()) +
             " folders, this run names " + std::to_string(eval_maps_.size());
    return false;
  }
  return es_.Restore(s, error);
}

std::string Evolution::TrainingMapsText() const {
  std::string text;
  for (size_t f = 0; f < train_maps_.size(); ++f) {
    text += (f ? ", " : "") + options_.train_maps[f] + " (" +
            std::to_string(train_maps_[f].size()) + " maps)";
  }
  return text;
}

void Evolution::Log(const std::string& row) {
  log_ << row << '\n';
  log_.flush();
}

EvolutionOutcome Evolution::Run(std::string* error) {
  if (!Load(error)) return EvolutionOutcome::kBadInput;
  if (!options_.resume.empty() && !ReadCheckpoint(error)) return EvolutionOutcome::kBadInput;
  const std::string log_path = WithExtension(options_.out_model, ".csv");
  const bool fresh = options_.resume.empty();
  log_.open(log_path, fresh ? std::ios::trunc : std::ios::app);
  if (!log_) {
    *error = "cannot write " + log_path;
    return EvolutionOutcome::kBadInput;
  }
  if (fresh) log_ << "kind,iteration,hours,folder,length,done,score_rms,differ,step\n";
  if (!options_.quiet) {
    std::printf(
        "ariadne-evolve: %zu tuned weights of %zu, %d pairs, %d maps an iteration from each "
        "of %s, %d thread(s)\n",
        es_.tuned_count(), es_.center().size(), options_.settings.pairs,
        options_.maps_per_iteration, TrainingMapsText().c_str(), options_.threads);
  }
  if (start_eval_.empty() && !Evaluate(error)) return EvolutionOutcome::kFailed;
  Clock::time_point last_checkpoint = Clock::now();
  while (SecondsSince(start_) < options_.hours * 3600.0 &&
         (options_.max_iterations == 0 || es_.iteration() < options_.max_iterations)) {
    if (!Iterate(error)) return EvolutionOutcome::kFailed;
    if (es_.iteration() % options_.eval_interval == 0 && !Evaluate(error)) {
      return EvolutionOutcome::kFailed;
    }
    if (SecondsSince(last_checkpoint) >= options_.checkpoint_seconds) {
      if (!SaveCheckpoint(error)) return EvolutionOutcome::kFailed;
      last_checkpoint = Clock::now();
    }
  }
  if (es_.iteration() % options_.eval_interval != 0 && !Evaluate(error)) {
    return EvolutionOutcome::kFailed;
  }
  if (!SaveCheckpoint(error) || !WriteModel(options_.out_model, es_.center(), error)) {
    return EvolutionOutcome::kFailed;
  }
  return EvolutionOutcome::kOk;
}

}  // namespace

EvolutionOutcome RunEvolution(const EvolutionOptions& options, std::string* error) {
  if (options.threads < 1 || options.maps_per_iteration < 1 || options.eval_interval < 1) {
    *error = "threads, maps per iteration and the evaluation interval must be at least 1";
    return EvolutionOutcome::kBadInput;
  }
  return Evolution(options).Run(error);
}

}  // namespace ariadne::trainer
