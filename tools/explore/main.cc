// ariadne-explore: runs one exploration episode in the published setting
// (../shared/docs/reference-setting.md) on a DungeonMaps PNG or a generated map, driven by
// any planner of the registry (tools/common/planner_registry.h: the baselines
// or the learned policy of a model file) or by a fixed list of actions, and
// writes pictures, a video or a trace of it.
//
// Exit status: 0 on success, 2 for a bad command line, 1 for a failure while
// running (unreadable map, impossible action, planner or output error).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/graph_planner.h"
#include "ariadne/model.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/map_generator.h"
#include "cli/cli.h"
#include "cli/output_paths.h"
#include "cli/tool_main.h"
#include "model_io/model_writer.h"
#include "tools/common/episode_options.h"
#include "tools/common/render.h"
#include "tools/common/trace_json.h"

namespace ariadne::tools {
using namespace model_io;  // The model file reader, writer and initialisation.
namespace {

constexpr char kUsage[] =
    "usage: ariadne-explore (--map FILE.png | --generate easy|medium|complex [--seed S]\n"
    "                        [--width W --height H])\n"
    "                       [--planner NAME [--planner-seed S]\n"
    "                        | --planner ariadne --model M.ariadne [--sample]]\n"
    "                       [--actions 12,40,7] [--dump FILE.json]\n"
    "                       [--out RUN.png] [--frames DIR | --video FILE.mp4]\n"
    "                       [--max-steps N] [--done-rule test|train] [--full-rebuild] [--quiet]\n"
    "\n"
    "  --map FILE.png     a DungeonMaps PNG with a yellow start square: 640 x 480 (the\n"
    "                     model's window for ariadne), or any size for the classical planners,\n"
    "                     which then have a viewpoint every 20 cells; or FILE.yaml, a\n"
    "                     map_server map (a robot's floor) at --cell-size M metres a cell\n"
    "                     (default 0.05: a 4 m lidar spans the model's 80 cells)\n"
    "  --generate LEVEL   a generated dungeon map; --seed S picks it (default 1), --width and\n"
    "                     --height its size (default the model's window or 640 x 480)\n"
    "  --planner NAME     nearest (the default), utility1, utility10, utility25, nbvp,\n"
    "                     tare_local, tare, or ariadne: the learned policy of --model,\n"
    "                     greedy unless --sample\n"
    "  --planner-seed S   seeds nbvp, tare_local, tare and --sample (default 1)\n"
    "  --model FILE       a model file (ariadne-model import or init)\n"
    "  --sample           sample the policy instead of taking its argmax\n"
    "  --actions LIST     move to these node indices in order instead of planning; a node\n"
    "                     that is not a neighbour is accepted along a clear line\n"
    "  --dump FILE.json   write the episode trace in the reference fixtures' format\n"
    "  --out RUN.png      picture of the final state (default run.png)\n"
    "  --frames DIR       a picture of every state as DIR/frame_NNNNN.png\n"
    "  --video FILE       a video of every state (.mp4 or .avi)\n"
    "  --max-steps N      decision steps at most (default 128 on 640 x 480, a step per 500\n"
    "                     free cells on other sizes)\n"
    "  --done-rule RULE   test: ~99 % explored or no utility left (default);\n"
    "                     train: no utility left\n"
    "  --full-rebuild     recompute the whole observation each step (reference path)\n"
    "  --quiet            no per-step lines\n";

struct Options {
  std::string map_path;
  std::optional<sim::MapLevel> level;
  uint64_t seed = 1;
  bool seed_given = false;
  std::optional<int> width, height;  // --generate's size.
  std::optional<std::vector<int>> actions;
  std::string planner = "nearest";
  EpisodeOptions episode;  // --model, --max-steps, --cell-size.
  bool sample = false;
  uint64_t planner_seed = 1;
  std::string dump_path;
  std::string out_path = "run.png";
  std::string frames_dir;
  std::string video_path;
  sim::DoneRule done_rule = sim::DoneRule::kTesting;
  bool full_rebuild = false;
  bool quiet = false;
  bool help = false;
};

Options ParseArgs(int argc, char** argv) {
  Options options;
  CLI::App app;
  cli::SetUpApp(app, cli::RepeatedOption::kLastWins);
  app.add_option("--map", options.map_path);
  std::string level;
  app.add_option("--generate", level)->check(cli::MapLevelName());
  cli::AddSeedOption(app, "--seed", &options.seed);
  cli::AddIntOption(app, "--width", &options.width, 64, 32767);
  cli::AddIntOption(app, "--height", &options.height, 64, 32767);
  app.add_option("--planner", options.planner)->check(cli::PlannerName());
  AddEpisodeOptions(app, &options.episode);
  app.add_flag("--sample", options.sample)->disable_flag_override();
  cli::AddSeedOption(app, "--planner-seed", &options.planner_seed);
  cli::AddIndexListOption(app, "--actions", &options.actions);
  app.add_option("--dump", options.dump_path);
  app.add_option("--out", options.out_path);
  app.add_option("--frames", options.frames_dir);
  app.add_option("--video", options.video_path)
      ->check(CLI::Validator(
          [](std::string& path) {
            return path.ends_with(".mp4") || path.ends_with(".avi")
                       ? std::string()
                       : "'" + path + "' is not .mp4 or .avi";
          },
          "", "VIDEO"));
  std::string done_rule = "test";
  app.add_option("--done-rule", done_rule)
      ->check(CLI::Validator(
          [](std::string& rule) {
            return rule == "test" || rule == "train" ? std::string()
                                                     : "'" + rule + "' is not test or train";
          },
          "", "RULE"));
  app.add_flag("--full-rebuild", options.full_rebuild)->disable_flag_override();
  app.add_flag("--quiet", options.quiet)->disable_flag_override();
  if (!cli::ParseCommandLine(app, argc, argv)) {
    options.help = true;
    return options;
  }
  if (app.count("--generate") > 0) {
    sim::MapLevel parsed;
    sim::ParseMapLevel(level, &parsed);  // Checked by cli::MapLevelName().
    options.level = parsed;
  }
  options.seed_given = app.count("--seed") > 0;
  options.done_rule = done_rule == "train" ? sim::DoneRule::kTraining : sim::DoneRule::kTesting;

  if (options.map_path.empty() == !options.level.has_value()) {
    throw cli::UsageError("give exactly one of --map FILE.png and --generate LEVEL");
  }
  if (options.seed_given && !options.level) throw cli::UsageError("--seed needs --generate");
  if ((options.width || options.height) && !options.level) {
    throw cli::UsageError("--width and --height need --generate");
  }
  if (options.width && options.height && int64_t{*options.width} * *options.height > 1 << 26) {
    throw cli::UsageError("--width x --height exceeds 2^26 cells");
  }
  if (app.count("--planner") > 0 && options.actions) {
    throw cli::UsageError("--planner and --actions exclude each other");
  }
  const bool use_policy = options.planner == "ariadne";
  ResolveModelForPlanner(use_policy, &options.episode);
  if (options.sample && !use_policy) throw cli::UsageError("--sample needs --planner ariadne");
  if (!options.frames_dir.empty() && !options.video_path.empty()) {
    throw cli::UsageError("--frames and --video exclude each other");
  }
  if (options.out_path.empty()) throw cli::UsageError("--out needs a file name");
  cli::CheckOutputPaths({{"--map", options.map_path}, {"--model", options.episode.model_path}},
                        {{"--out", options.out_path},
                         {"--dump", options.dump_path},
                         {"--video", options.video_path},
                         {"--frames", options.frames_dir, cli::OutputKind::kFolder}});
  return options;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "ariadne-explore: error: %s\n", message.c_str());
  return 1;
}

// Median, 99th percentile (nearest rank) and maximum of `values`, in a line.
std::string TimingSummary(std::vector<double> values) {
  if (values.empty()) return "n/a (no steps)";
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  const double median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  const size_t p99_rank = (99 * n + 99) / 100;  // ceil(0.99 n), 1-based.
  char text[128];
  std::snprintf(text, sizeof(text), "median %.3f  p99 %.3f  max %.3f ms (%zu steps)", median,
                values[p99_rank - 1], values.back(), n);
  return text;
}

// Writes a picture of every state to --frames or --video when one is given.
class FrameSink {
 public:
  explicit FrameSink(const Options& options) : options_(options) {}

  bool Add(const sim::Episode& episode, std::string* error) {
    if (options_.frames_dir.empty() && options_.video_path.empty()) return true;
    const cv::Mat frame = RenderEpisode(episode);
    if (!opened_) {
      const bool ok = options_.frames_dir.empty()
                          ? writer_.OpenVideo(options_.video_path, kFps, frame.size(), error)
                          : writer_.OpenFrames(options_.frames_dir, error);
      if (!ok) return false;
      opened_ = true;
    }
    return writer_.Write(frame, error);
  }

  int frames() const { return writer_.frames_written(); }

 private:
  static constexpr double kFps = 4.0;
  const Options& options_;
  AnimationWriter writer_;
  bool opened_ = false;
};

// Replays --actions: the next node of the list at every decision, accepted
// along a clear line when it is not a neighbour; kFailedPrecondition at the end
// of the list, kOutOfRange for a node the graph does not have.
class ActionListPlanner : public GraphPlanner {
 public:
  explicit ActionListPlanner(std::vector<int> actions) : actions_(std::move(actions)) {}

  const char* name() const override { return "actions"; }
  void Reset() override { next_ = 0; }
  Status Plan(const GridView&, const ObservationBuilder& observation, int* next_node) override {
    ARIADNE_ENSURE(next_ < actions_.size(), kFailedPrecondition, "end of the action list");
    last_action_ = actions_[next_++];
    ARIADNE_ENSURE(last_action_ < observation.node_count(), kOutOfRange, "action names no node");
    *next_node = last_action_;
    return Status::Ok();
  }
  bool MovesAlongGraph() const override { return false; }

  // The action the last Plan() took from the list.
  int last_action() const { return last_action_; }

 private:
  std::vector<int> actions_;
  size_t next_ = 0;
  int last_action_ = -1;
};

// Records every step in the trace, renders it to --frames or --video, prints
// its line and keeps its timings for the summary. Stops the run when a frame
// cannot be written (error()).
class StepLog : public sim::EpisodeObserver {
 public:
  StepLog(const Options& options, TraceRecorder* recorder, FrameSink* frames)
      : options_(options), recorder_(recorder), frames_(frames) {}

  bool OnStep(const sim::Episode& episode, const sim::Decision& decision,
              const sim::StepResult& result) override {
    recorder_->RecordAction(decision.target, result.reward, result.done);
    recorder_->RecordState(episode);
    if (!frames_->Add(episode, &error_)) return false;
    sensor_ms_.push_back(result.sensor_ms);
    observation_ms_.push_back(result.observation_ms);

    if (result.off_graph && options_.actions) {
      std::printf("step %d: node %d is not a neighbour of node %d; moved along a clear line\n",
                  decision.step, decision.target, decision.from);
    }
    if (!options_.quiet) {
      std::printf(
          "step %3d  action %4d  reward %8.4f  nodes %4d  frontiers %4d  sensor %7.3f ms  "
          "observation %7.3f ms\n",
          decision.step, decision.target, result.reward, episode.observation().node_count(),
          static_cast<int>(episode.observation().frontiers().size()), result.sensor_ms,
          result.observation_ms);
    }
    return true;
  }

  const std::string& error() const { return error_; }
  const std::vector<double>& sensor_ms() const { return sensor_ms_; }
  const std::vector<double>& observation_ms() const { return observation_ms_; }

 private:
  const Options& options_;
  TraceRecorder* recorder_;
  FrameSink* frames_;
  std::string error_;
  std::vector<double> sensor_ms_;
  std::vector<double> observation_ms_;
};

int Run(const Options& options) {
  // The learned policy sees the observation it was trained with.
  std::vector<uint8_t> model_bytes;
  Model model;
  const bool learned = !options.episode.model_path.empty();
  if (learned) {
    std::string error;
    if (!LoadModelFile(options.episode.model_path, &model_bytes, &model, &error)) {
      return Fail(error);
    }
  }
  const ObservationConfig window = learned ? model.observation_config() : ObservationConfig{};

  sim::GroundTruth truth;
  if (options.level) {
    sim::MapGeneratorConfig generator;
    generator.width = options.width.value_or(window.map_width);
    generator.height = options.height.value_or(window.map_height);
    generator.level = *options.level;
    generator.seed = options.seed;
    truth = sim::GenerateDungeonMap(generator);
  } else {
    std::string error;
    // Any size for the classical planners; the model's window for the policy.
    if (!LoadMapFile(options.map_path, options.episode.cell_size_m, learned ? window.map_width : 0,
                     learned ? window.map_height : 0, &truth, &error)) {
      return Fail(error);
    }
  }
  sim::EpisodeConfig config;
  if (std::string error; !EpisodeConfigFor(truth, learned ? &model : nullptr, &config, &error)) {
    return Fail(error);
  }
  config.done_rule = options.done_rule;
  if (options.episode.max_steps) config.max_steps = *options.episode.max_steps;
  if (options.full_rebuild) config.update_mode = UpdateMode::kFullRebuild;

  sim::Episode episode;
  if (const Status s = episode.Reset(truth, config); !s.ok()) {
    return Fail(std::string("cannot start the episode on ") + truth.name + ": " + s.message());
  }
  std::unique_ptr<GraphPlanner> planner;
  const ActionListPlanner* action_list = nullptr;
  if (options.sample) {
    std::string error;
    planner =
        baselines::MakeLearnedPlanner(model, config.observation.max_nodes, config.observation.k,
                                      /*greedy=*/false, options.planner_seed, &error);
    if (planner == nullptr) return Fail(error);
  } else if (options.actions) {
    auto list = std::make_unique<ActionListPlanner>(*options.actions);
    action_list = list.get();
    planner = std::move(list);
  } else {
    std::string error;
    planner = baselines::MakePlanner(
        options.planner, options.episode.model_path.empty() ? nullptr : &model,
        config.observation.max_nodes, config.observation.k, options.planner_seed, &error);
    if (planner == nullptr) return Fail(error);
  }

  TraceRecorder recorder;
  recorder.BeginEpisode(episode);
  recorder.RecordState(episode);
  FrameSink frames(options);
  std::string error;
  if (!frames.Add(episode, &error)) return Fail(error);

  StepLog log(options, &recorder, &frames);
  sim::RunReport report;
  // The report says how the run ended; its status is the one RunEpisode() returns.
  (void)sim::RunEpisode(episode, *planner, {}, &log, &report);
  const sim::Decision& last = report.last;
  const std::string step = "step " + std::to_string(last.step);
  std::string stop_reason;
  switch (report.stop) {
    case sim::RunStop::kFinished:
    case sim::RunStop::kStepBudget:
      stop_reason = episode.done() ? "done" : "step limit";
      break;
    case sim::RunStop::kNoTarget:
      stop_reason = action_list != nullptr ? "end of the action list"
                                           : std::string("the planner found nothing to explore (") +
                                                 report.status.message() + ")";
      break;
    case sim::RunStop::kObserver:
      return Fail(log.error());
    case sim::RunStop::kPlannerError:
      if (action_list != nullptr) {
        return Fail(step + ": action " + std::to_string(action_list->last_action()) +
                    " names no node (the graph has " +
                    std::to_string(episode.observation().node_count()) + " nodes)");
      }
      return Fail(step + ": planner failed: " + report.status.message());
    case sim::RunStop::kStepError:
      return Fail(step + ": cannot move from node " + std::to_string(last.from) + " to node " +
                  std::to_string(last.target) + ": " + report.status.message());
  }

  if (!options.dump_path.empty() && !recorder.WriteFile(options.dump_path, &error)) {
    return Fail(error);
  }
  if (!cli::WritePng(RenderEpisode(episode), options.out_path, &error)) return Fail(error);

  std::printf("map: %s\n", truth.name.c_str());
  std::printf("stopped: %s\n", stop_reason.c_str());
  std::printf("steps: %d\n", episode.steps());
  std::printf("done: %s\n", episode.done() ? "yes" : "no");
  std::printf("trajectory length: %.2f\n", episode.travel_distance());
  std::printf("explored: %.2f %% (%d of %d free cells known)\n", 100.0 * episode.explored_ratio(),
              episode.known_free_cells(), truth.free_cells);
  std::printf("observation update: %s\n", TimingSummary(log.observation_ms()).c_str());
  std::printf("sensor: %s\n", TimingSummary(log.sensor_ms()).c_str());
  std::printf("picture: %s\n", options.out_path.c_str());
  if (!options.dump_path.empty()) std::printf("trace: %s\n", options.dump_path.c_str());
  if (frames.frames() > 0) {
    std::printf(
        "frames: %d in %s\n", frames.frames(),
        options.frames_dir.empty() ? options.video_path.c_str() : options.frames_dir.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace ariadne::tools

int main(int argc, char** argv) {
  using namespace ariadne::tools;
  return ariadne::cli::ToolMain("ariadne-explore", kUsage, [&] {
    const Options options = ParseArgs(argc, argv);
    if (options.help) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    return Run(options);
  });
}
