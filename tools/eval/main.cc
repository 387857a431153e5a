// ariadne-eval: runs exploration planners on every DungeonMaps PNG of a folder
// in the published test setting (../shared/docs/reference-setting.md, "Episode, reward,
// done": the test-time done rule, at most 128 decisions; a map of another size
// than 640 x 480 gets sim::EpisodeConfigForMap()'s lattice and step limit) and reports the
// comparison of the ARiADNE paper's Table 1 (Cao et al., ICRA 2023): the
// trajectory length per planner, the success rate and the planning time per
// decision.
//
// Maps run in parallel, one map per worker at a time; every (map, planner)
// episode has its own planner, seeded from --seed and the map's index, so the
// results do not depend on --threads or on scheduling (only the timing
// columns change from run to run).
//
// Exit status: 0 on success, 2 for a bad command line, 1 for a failure while
// running (unreadable folder or map, model, planner error, output error).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/graph_planner.h"
#include "ariadne/model.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/ground_truth.h"
#include "cli/cli.h"
#include "cli/output_paths.h"
#include "cli/tool_main.h"
#include "model_io/model_writer.h"
#include "tools/common/episode_options.h"
#include "tools/common/render.h"

namespace ariadne::tools {
using namespace model_io;  // The model file reader, writer and initialisation.
namespace {

namespace fs = std::filesystem;

constexpr char kUsage[] =
    "usage: ariadne-eval --maps DIR --planner NAME[,NAME...] [--model M.ariadne]\n"
    "                    [--threads N] [--seed S] [--csv FILE] [--plot FILE.png]\n"
    "                    [--max-maps N] [--max-steps N] [--cell-size M]\n"
    "\n"
    "  --maps DIR         every *.png of DIR (DungeonMaps, 640 x 480 or any size), in name\n"
    "                     order; another size than 640 x 480 has a viewpoint every 20 cells\n"
    "                     and a step per 500 free cells (at least 128); every *.yaml is a\n"
    "                     map_server map (a robot's floor) at --cell-size metres a cell\n"
    "  --cell-size M      cells of the map_server maps, in metres (default 0.05: a 4 m\n"
    "                     lidar spans the model's 80 cells)\n"
    "  --planner LIST     comma-separated, from: nearest, utility1, utility10, utility25,\n"
    "                     nbvp, tare_local, tare, ariadne\n"
    "  --model FILE       the model file of planner ariadne (run greedily)\n"
    "  --threads N        maps run in parallel (default: the hardware's thread count)\n"
    "  --seed S           seeds the randomised planners, with each map's index (default 1)\n"
    "  --csv FILE         one row per episode: map,planner,length,steps,explored,done,\n"
    "                     plan_ms_p50,plan_ms_p99,stop\n"
    "  --plot FILE.png    box plot of the trajectory length per planner\n"
    "  --max-maps N       only the first N maps\n"
    "  --max-steps N      decision steps per episode at most (default 128 on 640 x 480)\n"
    "\n"
    "Prints a markdown table: per planner the mean (std) trajectory length over all\n"
    "episodes, how many were done (test-time rule), and the planning time per decision.\n";

struct Options {
  std::string maps_dir;
  std::vector<std::string> planners;
  EpisodeOptions episode;  // --model, --max-steps, --cell-size.
  int threads = 0;
  uint64_t seed = 1;
  std::string csv_path;
  std::string plot_path;
  std::optional<int> max_maps;
  bool help = false;
};

std::vector<std::string> SplitPlanners(const std::string& text) {
  const std::vector<std::string> known = baselines::AllPlannerNames();
  std::vector<std::string> names;
  size_t begin = 0;
  while (true) {
    const size_t comma = text.find(',', begin);
    const std::string name = text.substr(begin, comma - begin);
    if (name.empty()) throw cli::UsageError("--planner: empty name in '" + text + "'");
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw cli::UsageError("--planner: " + cli::NotAPlanner(name));
    }
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      throw cli::UsageError("--planner: '" + name + "' is given twice");
    }
    names.push_back(name);
    if (comma == std::string::npos) return names;
    begin = comma + 1;
  }
}

constexpr int kMaxThreads = 256;

Options ParseArgs(int argc, char** argv) {
  Options options;
  CLI::App app;
  cli::SetUpApp(app, cli::RepeatedOption::kLastWins);
  app.add_option("--maps", options.maps_dir);
  std::string planners;
  app.add_option("--planner", planners);
  AddEpisodeOptions(app, &options.episode);
  cli::AddIntOption(app, "--threads", &options.threads, 1, kMaxThreads);
  cli::AddSeedOption(app, "--seed", &options.seed);
  app.add_option("--csv", options.csv_path);
  app.add_option("--plot", options.plot_path);
  cli::AddIntOption(app, "--max-maps", &options.max_maps, 1, std::numeric_limits<int>::max());
  if (!cli::ParseCommandLine(app, argc, argv)) {
    options.help = true;
    return options;
  }
  if (app.count("--planner") > 0) options.planners = SplitPlanners(planners);
  if (app.count("--csv") > 0 && options.csv_path.empty()) {
    throw cli::UsageError("--csv needs a file name");
  }
  if (app.count("--plot") > 0 && options.plot_path.empty()) {
    throw cli::UsageError("--plot needs a file name");
  }
  if (options.maps_dir.empty()) throw cli::UsageError("--maps DIR is required");
  if (options.planners.empty()) throw cli::UsageError("--planner NAME[,NAME...] is required");
  const bool uses_model = std::find(options.planners.begin(), options.planners.end(), "ariadne") !=
                          options.planners.end();
  ResolveModelForPlanner(uses_model, &options.episode);
  cli::CheckOutputPaths({{"--maps", options.maps_dir}, {"--model", options.episode.model_path}},
                        {{"--csv", options.csv_path}, {"--plot", options.plot_path}});
  if (app.count("--threads") == 0) {
    options.threads = std::clamp(int(std::thread::hardware_concurrency()), 1, kMaxThreads);
  }
  return options;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "ariadne-eval: error: %s\n", message.c_str());
  return 1;
}

// The seed of every planner on map `index`: SplitMix64 of the run's seed and
// the index, so that maps draw unrelated sequences.
uint64_t MapSeed(uint64_t seed, size_t index) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ull * (uint64_t(index) + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// The value of nearest rank ceil(q n) of `sorted` (ascending, not empty).
double NearestRank(const std::vector<double>& sorted, double q) {
  const size_t rank = size_t(std::ceil(q * double(sorted.size())));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

struct EpisodeRecord {
  double length = 0.0;
  int steps = 0;
  double explored = 0.0;
  bool done = false;
  std::string stop;  // done, step_limit, no_target or error.
  std::string error;
  std::vector<double> plan_ms;  // One per decision.
};

// Appends the planning time of every decision that chose a target.
class PlanTimeRecorder : public sim::EpisodeObserver {
 public:
  explicit PlanTimeRecorder(std::vector<double>* plan_ms) : plan_ms_(plan_ms) {}
  bool OnDecision(const sim::Episode&, const sim::Decision& decision) override {
    plan_ms_->push_back(decision.plan_ms);
    return true;
  }

 private:
  std::vector<double>* plan_ms_;
};

// One episode of `planner_name` on `truth` in the test setting.
EpisodeRecord EvaluateEpisode(const sim::GroundTruth& truth, const std::string& planner_name,
                              const Model* model, const Options& options, uint64_t seed) {
  EpisodeRecord record;
  sim::EpisodeConfig config;
  if (!EpisodeConfigFor(truth, planner_name == "ariadne" ? model : nullptr, &config,
                        &record.error)) {
    record.stop = "error";
    return record;
  }
  if (options.episode.max_steps) config.max_steps = *options.episode.max_steps;
  std::unique_ptr<GraphPlanner> planner = baselines::MakePlanner(
      planner_name, model, config.observation.max_nodes, config.observation.k, seed, &record.error);
  sim::Episode episode;
  if (planner == nullptr) {
    record.stop = "error";
    return record;
  }
  if (const Status s = episode.Reset(truth, config); !s.ok()) {
    record.stop = "error";
    record.error = std::string("cannot start the episode: ") + s.message();
    return record;
  }
  record.plan_ms.reserve(config.max_steps);
  PlanTimeRecorder timer(&record.plan_ms);
  sim::RunReport report;
  const Status run = sim::RunEpisode(episode, *planner, {}, &timer, &report);
  // A failed Plan() took its time too.
  if (report.stop == sim::RunStop::kNoTarget || report.stop == sim::RunStop::kPlannerError) {
    record.plan_ms.push_back(report.last.plan_ms);
  }
  if (report.stop == sim::RunStop::kNoTarget) {
    record.stop = "no_target";
  } else if (!run.ok()) {
    record.stop = "error";
    record.error = "step " + std::to_string(episode.steps() + 1) + ": " + run.message();
  }
  if (record.stop.empty()) record.stop = episode.done() ? "done" : "step_limit";
  record.length = episode.travel_distance();
  record.steps = episode.steps();
  record.explored = episode.explored_ratio();
  record.done = episode.done();
  return record;
}

struct MapEntry {
  std::string name;  // File name, e.g. img_10000.png.
  sim::GroundTruth truth;
};

bool LoadMaps(const Options& options, std::vector<MapEntry>* maps, std::string* error) {
  std::error_code ec;
  if (!fs::is_directory(options.maps_dir, ec)) {
    *error = "--maps: '" + options.maps_dir + "' is not a folder";
    return false;
  }
  std::vector<fs::path> paths;
  for (const fs::directory_entry& entry : fs::directory_iterator(options.maps_dir, ec)) {
    if (entry.is_regular_file() &&
        (entry.path().extension() == ".png" || entry.path().extension() == ".yaml")) {
      paths.push_back(entry.path());
    }
  }
  if (ec) {
    *error = "cannot list '" + options.maps_dir + "': " + ec.message();
    return false;
  }
  std::sort(paths.begin(), paths.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  if (options.max_maps && size_t(*options.max_maps) < paths.size()) paths.resize(*options.max_maps);
  if (paths.empty()) {
    *error = "no .png or .yaml maps in '" + options.maps_dir + "'";
    return false;
  }
  maps->resize(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    (*maps)[i].name = paths[i].filename().string();
    // Any size: EpisodeConfigForMap() sets each map's observation and step limit.
    if (!LoadMapFile(paths[i].string(), options.episode.cell_size_m, 0, 0, &(*maps)[i].truth,
                     error)) {
      return false;
    }
  }
  return true;
}

// Runs every planner on every map with `threads` workers; records[m * P + p].
std::vector<EpisodeRecord> RunAll(const Options& options, const std::vector<MapEntry>& maps,
                                  const Model* model) {
  const size_t planners = options.planners.size();
  std::vector<EpisodeRecord> records(maps.size() * planners);
  std::atomic<size_t> next{0};
  std::mutex progress_mutex;
  size_t finished = 0;
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::exception_ptr> failures(size_t(options.threads));
  auto work = [&](size_t worker) {
    try {
      for (size_t m = next++; m < maps.size(); m = next++) {
        for (size_t p = 0; p < planners; ++p) {
          records[m * planners + p] = EvaluateEpisode(maps[m].truth, options.planners[p], model,
                                                      options, MapSeed(options.seed, m));
        }
        const std::lock_guard<std::mutex> lock(progress_mutex);
        ++finished;
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "%sariadne-eval: %zu / %zu maps (%s) %.1f s%s", tty ? "\r" : "",
                     finished, maps.size(), maps[m].name.c_str(), seconds, tty ? "" : "\n");
      }
    } catch (...) {
      failures[worker] = std::current_exception();
      next = maps.size();
    }
  };
  std::vector<std::thread> workers;
  const size_t count = std::min(size_t(options.threads), maps.size());
  for (size_t w = 0; w < count; ++w) workers.emplace_back(work, w);
  for (std::thread& t : workers) t.join();
  if (tty) std::fputc('\n', stderr);
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
  return records;
}

struct Percentiles {
  double p50 = 0.0;
  double p99 = 0.0;
};

Percentiles PlanTimes(std::vector<double> ms) {
  if (ms.empty()) return {};
  std::sort(ms.begin(), ms.end());
  return {NearestRank(ms, 0.50), NearestRank(ms, 0.99)};
}

bool WriteCsv(const Options& options, const std::vector<MapEntry>& maps,
              const std::vector<EpisodeRecord>& records, std::string* error) {
  std::ofstream out(options.csv_path);
  if (!out) {
    *error = "cannot write '" + options.csv_path + "'";
    return false;
  }
  out << "map,planner,length,steps,explored,done,plan_ms_p50,plan_ms_p99,stop\n";
  const size_t planners = options.planners.size();
  char line[512];
  for (size_t m = 0; m < maps.size(); ++m) {
    for (size_t p = 0; p < planners; ++p) {
      const EpisodeRecord& r = records[m * planners + p];
      const Percentiles t = PlanTimes(r.plan_ms);
      std::snprintf(line, sizeof(line), "%s,%s,%.3f,%d,%.5f,%d,%.4f,%.4f,%s\n",
                    maps[m].name.c_str(), options.planners[p].c_str(), r.length, r.steps,
                    r.explored, r.done ? 1 : 0, t.p50, t.p99, r.stop.c_str());
      out << line;
    }
  }
  out.close();
  if (!out) {
    *error = "cannot write '" + options.csv_path + "'";
    return false;
  }
  return true;
}

struct PlannerSummary {
  double mean = 0.0;
  double std = 0.0;  // Population standard deviation (numpy's default).
  int done = 0;
  int episodes = 0;
  Percentiles time;
  std::vector<double> lengths;
};

std::vector<PlannerSummary> Summarise(const Options& options,
                                      const std::vector<EpisodeRecord>& records) {
  const size_t planners = options.planners.size();
  std::vector<PlannerSummary> out(planners);
  for (size_t p = 0; p < planners; ++p) {
    PlannerSummary& s = out[p];
    std::vector<double> ms;
    for (size_t i = p; i < records.size(); i += planners) {
      s.lengths.push_back(records[i].length);
      s.done += records[i].done ? 1 : 0;
      ms.insert(ms.end(), records[i].plan_ms.begin(), records[i].plan_ms.end());
    }
    s.episodes = int(s.lengths.size());
    for (const double l : s.lengths) s.mean += l / s.episodes;
    for (const double l : s.lengths) s.std += (l - s.mean) * (l - s.mean) / s.episodes;
    s.std = std::sqrt(s.std);
    s.time = PlanTimes(std::move(ms));
  }
  return out;
}

void PrintTable(const Options& options, size_t map_count,
                const std::vector<PlannerSummary>& summaries) {
  const std::string limit = options.episode.max_steps
                                ? std::to_string(*options.episode.max_steps) + " steps"
                                : "128 steps (a step per 500 free cells on other sizes)";
  std::printf("%zu maps of %s, seed %llu, test-time done rule, at most %s\n\n", map_count,
              options.maps_dir.c_str(), static_cast<unsigned long long>(options.seed),
              limit.c_str());
  std::printf("| planner | length mean (std) | done | success | plan ms p50 / p99 |\n");
  std::printf("|---|---|---|---|---|\n");
  for (size_t p = 0; p < summaries.size(); ++p) {
    const PlannerSummary& s = summaries[p];
    std::printf("| %s | %.1f (%.1f) | %d / %d | %.0f %% | %.3f / %.3f |\n",
                options.planners[p].c_str(), s.mean, s.std, s.done, s.episodes,
                100.0 * s.done / s.episodes, s.time.p50, s.time.p99);
  }
}

// Quantile `q` of `sorted` with linear interpolation between order statistics.
double Quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * double(sorted.size() - 1);
  const size_t lo = size_t(pos);
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - double(lo)) * (sorted[hi] - sorted[lo]);
}

// A box plot: box from the first to the third quartile, median line, mean
// dot, whiskers to the furthest lengths within 1.5 IQR, outliers as circles.
cv::Mat DrawBoxPlot(const Options& options, const std::vector<PlannerSummary>& summaries) {
  constexpr int kLeft = 80, kRight = 30, kTop = 50, kBottom = 70, kColumn = 110, kPlotH = 380;
  // Wide enough for the caption whatever the planner count.
  const int width = std::max(600, kLeft + kRight + kColumn * int(summaries.size()));
  const int height = kTop + kPlotH + kBottom;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double top = 0.0;
  for (const PlannerSummary& s : summaries) {
    for (const double l : s.lengths) top = std::max(top, l);
  }
  // A round tick step giving 4 to 10 ticks.
  double step = std::pow(10.0, std::floor(std::log10(std::max(top, 1.0))));
  while (top / step < 4.0) step /= 2.0;
  const double y_max = std::ceil(std::max(top, 1.0) / step) * step;
  const auto y_of = [&](double v) { return kTop + int(std::lround(kPlotH * (1.0 - v / y_max))); };
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200), blue(180, 110, 40), red(40, 40, 200);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double v = 0.0; v <= y_max + 1e-9; v += step) {
    const int y = y_of(v);
    cv::line(image, {kLeft, y}, {width - kRight, y}, grey, 1);
    char label[32];
    std::snprintf(label, sizeof(label), "%.0f", v);
    cv::putText(image, label, {8, y + 5}, font, 0.45, black, 1, cv::LINE_AA);
  }
  cv::line(image, {kLeft, kTop}, {kLeft, kTop + kPlotH}, black, 1);
  cv::line(image, {kLeft, kTop + kPlotH}, {width - kRight, kTop + kPlotH}, black, 1);
  cv::putText(image, "trajectory length per planner (pixels)", {kLeft, 30}, font, 0.6, black, 1,
              cv::LINE_AA);
  cv::putText(image, "box: quartiles, bar: median, dot: mean (below the name), whiskers: 1.5 IQR",
              {kLeft, height - 10}, font, 0.4, black, 1, cv::LINE_AA);
  for (size_t p = 0; p < summaries.size(); ++p) {
    std::vector<double> sorted = summaries[p].lengths;
    std::sort(sorted.begin(), sorted.end());
    const int cx = kLeft + kColumn * int(p) + kColumn / 2;
    const int half = kColumn / 4;
    const double q1 = Quantile(sorted, 0.25), q2 = Quantile(sorted, 0.5),
                 q3 = Quantile(sorted, 0.75);
    const double reach = 1.5 * (q3 - q1);
    double lo = q1, hi = q3;
    for (const double l : sorted) {
      if (l >= q1 - reach) lo = std::min(lo, l);
      if (l <= q3 + reach) hi = std::max(hi, l);
      if (l < q1 - reach || l > q3 + reach)
        cv::circle(image, {cx, y_of(l)}, 3, red, 1, cv::LINE_AA);
    }
    cv::line(image, {cx, y_of(lo)}, {cx, y_of(q1)}, black, 1);
    cv::line(image, {cx, y_of(q3)}, {cx, y_of(hi)}, black, 1);
    cv::line(image, {cx - half / 2, y_of(lo)}, {cx + half / 2, y_of(lo)}, black, 1);
    cv::line(image, {cx - half / 2, y_of(hi)}, {cx + half / 2, y_of(hi)}, black, 1);
    cv::rectangle(image, cv::Point(cx - half, y_of(q3)), cv::Point(cx + half, y_of(q1)), blue, 2);
    cv::line(image, {cx - half, y_of(q2)}, {cx + half, y_of(q2)}, black, 2);
    cv::circle(image, {cx, y_of(summaries[p].mean)}, 4, red, cv::FILLED, cv::LINE_AA);
    const std::string& name = options.planners[p];
    const cv::Size text = cv::getTextSize(name, font, 0.5, 1, nullptr);
    cv::putText(image, name, {cx - text.width / 2, kTop + kPlotH + 22}, font, 0.5, black, 1,
                cv::LINE_AA);
    char mean[32];
    std::snprintf(mean, sizeof(mean), "%.0f", summaries[p].mean);
    const cv::Size mean_size = cv::getTextSize(mean, font, 0.45, 1, nullptr);
    cv::putText(image, mean, {cx - mean_size.width / 2, kTop + kPlotH + 42}, font, 0.45, red, 1,
                cv::LINE_AA);
  }
  return image;
}

int Run(const Options& options) {
  std::string error;
  std::vector<uint8_t> model_bytes;
  Model model;
  const Model* model_ptr = nullptr;
  if (!options.episode.model_path.empty()) {
    if (!LoadModelFile(options.episode.model_path, &model_bytes, &model, &error)) {
      return Fail(error);
    }
    model_ptr = &model;
  }
  std::vector<MapEntry> maps;
  if (!LoadMaps(options, &maps, &error)) return Fail(error);

  const std::vector<EpisodeRecord> records = RunAll(options, maps, model_ptr);
  int errors = 0;
  for (size_t i = 0; i < records.size(); ++i) {
    if (records[i].stop != "error") continue;
    ++errors;
    const size_t planners = options.planners.size();
    std::fprintf(stderr, "ariadne-eval: error: %s, %s: %s\n", maps[i / planners].name.c_str(),
                 options.planners[i % planners].c_str(), records[i].error.c_str());
  }
  if (!options.csv_path.empty() && !WriteCsv(options, maps, records, &error)) return Fail(error);
  const std::vector<PlannerSummary> summaries = Summarise(options, records);
  PrintTable(options, maps.size(), summaries);
  if (!options.plot_path.empty() &&
      !cli::WritePng(DrawBoxPlot(options, summaries), options.plot_path, &error)) {
    return Fail(error);
  }
  if (errors > 0) return Fail(std::to_string(errors) + " episode(s) failed");
  return 0;
}

}  // namespace
}  // namespace ariadne::tools

int main(int argc, char** argv) {
  using namespace ariadne::tools;
  return ariadne::cli::ToolMain("ariadne-eval", kUsage, [&] {
    const Options options = ParseArgs(argc, argv);
    if (options.help) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    return Run(options);
  });
}
