// ariadne-train: learns the ARiADNE policy and critic with discrete soft
// actor-critic in the simulator of the published setting and writes a model
// file (schema/model.fbs). See trainer/README.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "trainer/training_run.h"

namespace {

// ../shared beside the checkout, or $ARIADNE_SHARED_DIR.
std::string SharedMaps(const char* set) {
  const char* env = std::getenv("ARIADNE_SHARED_DIR");
  const std::filesystem::path shared = env != nullptr ? env : ARIADNE_SHARED_DIR;
  const std::filesystem::path folder = shared / "maps" / set;
  return std::filesystem::is_directory(folder) ? folder.string() : std::string();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ariadne::trainer;
  CLI::App app{"ariadne-train: learn the ARiADNE policy (discrete SAC) and write a model file"};
  std::string config_name, train_maps = SharedMaps("dungeon-train"),
                           eval_maps = SharedMaps("dungeon-dev");
  TrainOptions options;
  app.add_option("--config", config_name, "training configuration")
      ->required()
      ->check(CLI::IsMember(TrainConfigNames()));
  app.add_option("--out", options.out_model, "model file to write")->required();
  app.add_option("--resume", options.resume, "checkpoint to go on from")
      ->check(CLI::ExistingFile);
  app.add_option("--hours", options.hours, "wall-time budget of this run (default: the config's)")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--seed", options.seed, "seed of every random choice")->capture_default_str();
  app.add_option("--threads", options.threads,
                 "threads: 1 runs everything in order (reproducible); N > 1 collects in N - 1 "
                 "workers beside the learner")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--max-episodes", options.max_episodes,
                 "stop after this many episodes (0: no limit; default: the config's)")
      ->check(CLI::Range(0, 100000000));
  app.add_option("--train-maps", train_maps,
                 "DungeonMaps training folder (default ../shared/maps/dungeon-train; '' for "
                 "generated maps only)")
      ->capture_default_str();
  app.add_option("--eval-maps", eval_maps,
                 "dev maps for the greedy evaluation (default ../shared/maps/dungeon-dev; '' "
                 "for none)")
      ->capture_default_str();
  app.add_option("--checkpoint", options.checkpoint, "checkpoint file (default: OUT.ckpt)");
  app.add_option("--log", options.log_csv, "CSV log (default: OUT with .csv)");
  app.add_option("--curve", options.curve_png, "learning curves PNG (default: OUT with .png)");
  app.add_flag("--quiet", options.quiet, "no progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ariadne-train: error: %s\n", e.what());
    return 2;
  }
  TrainConfigByName(config_name, &options.config);
  options.train_maps = train_maps;
  options.eval_maps = eval_maps;
  std::string error;
  const TrainOutcome outcome = RunTraining(options, &error);
  if (outcome != TrainOutcome::kOk) std::fprintf(stderr, "ariadne-train: error: %s\n", error.c_str());
  return int(outcome);
}
