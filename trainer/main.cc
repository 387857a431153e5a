// ariadne-train: learns the ARiADNE policy and critic with discrete soft
// actor-critic in the simulator of the published setting and writes a model
// file (schema/model.fbs). See trainer/README.md.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/output_paths.h"
#include "cli/tool_main.h"
#include "trainer/mpi_collection.h"
#include "trainer/training_run.h"

namespace {

constexpr char kOptions[] =
    "  --set FIELD=VALUE    change one field of the config (repeatable), e.g.\n"
    "                       --set sac.critic_input=privileged; the fields: --show-config\n"
    "  --show-config        print the config (after --set) as JSON and exit\n"
    "  --resume CKPT        go on from a checkpoint (written to OUT.ckpt by default); the\n"
    "                       config must be the checkpoint's, field for field\n"
    "  --init MODEL         start from MODEL's weights, not the initialisation (fine-tuning;\n"
    "                       the network must be the config's; ignored with --resume)\n"
    "  --hours H            wall-time budget of this run (default: the config's)\n"
    "  --max-episodes N     stop after N episodes in all (0: no limit; default: the config's)\n"
    "  --seed S             seed of every random choice (default 1)\n"
    "  --threads N          1: everything in order, reproducible (default); N > 1: N - 1\n"
    "                       workers collect episodes beside the learner\n"
    "  --max-staleness N    under mpirun: a collector rank that has sent N episodes on one\n"
    "                       snapshot waits for a newer one (default 8)\n"
    "  --train-maps DIR     DungeonMaps training folder (default ../shared/maps/dungeon-train;\n"
    "                       '' for generated maps only); maps of another size than 640 x 480\n"
    "                       (ariadne-mapgen --width --height) need the scale-free observation\n"
    "  --eval-maps DIR      dev maps of the greedy evaluation (default\n"
    "                       ../shared/maps/dungeon-dev; '' for none)\n"
    "  --checkpoint PATH    checkpoint file (default OUT.ckpt)\n"
    "  --checkpoint-every S seconds between checkpoints (default: the config's)\n"
    "  --log PATH           CSV log (default OUT with .csv)\n"
    "  --curve PATH         learning curves PNG (default OUT with .png)\n"
    "  --quiet              no progress lines\n"
    "under mpirun (or srun) rank 0 learns as above and every other rank collects with its\n"
    "own --threads workers (trainer/README.md, docs/distributed.md)\n"
    "exit status: 0 done, 1 training failed, 2 bad command line or input\n";

// The usage: the options and every configuration of the table with its summary.
std::string Usage() {
  std::string usage =
      "usage: ariadne-train --config NAME --out MODEL.ariadne [options]\n"
      "  --config NAME        one of the configurations below (trainer/README.md)\n";
  usage += kOptions;
  usage += "configurations (each derives from another and changes what it says):\n";
  for (const ariadne::trainer::NamedTrainConfig& entry : ariadne::trainer::TrainConfigTable()) {
    usage += std::string("  ") + entry.name + " (from " + (*entry.base ? entry.base : "defaults") +
             "): " + entry.summary + "\n";
  }
  return usage;
}

// ../shared beside the checkout (or $ARIADNE_SHARED_DIR)/maps/`set`, if it exists.
std::string SharedMaps(const char* set) {
  const char* env = std::getenv("ARIADNE_SHARED_DIR");
  const std::filesystem::path shared = env != nullptr ? env : ARIADNE_SHARED_DIR;
  const std::filesystem::path folder = shared / "maps" / set;
  return std::filesystem::is_directory(folder) ? folder.string() : std::string();
}

// Every output can be written, no two are one file and none is an input,
// before any work. A resumed run goes on writing its checkpoint and its log:
// the checkpoint output may be the --resume input.
void CheckPaths(const ariadne::trainer::TrainOptions& given) {
  using ariadne::cli::CommandOutput;
  const ariadne::trainer::TrainOptions o = ariadne::trainer::WithDefaultPaths(given);
  const bool resumes_in_place = !o.resume.empty() && ariadne::cli::SameFile(o.resume, o.checkpoint);
  ariadne::cli::CheckOutputPaths(
      {{"--init", o.init_model}, {"--resume", resumes_in_place ? std::string() : o.resume}},
      {{"--out", o.out_model},
       {"--out (best model)", ariadne::trainer::BestModelPath(o.out_model)},
       {"--checkpoint", o.checkpoint},
       {"--log", o.log_csv},
       {"--curve", o.curve_png}});
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ariadne;
  const std::string usage = Usage();
  return cli::ToolMain("ariadne-train", usage.c_str(), [&] {
    CLI::App app{"ariadne-train"};
    cli::SetUpApp(app, cli::RepeatedOption::kLastWins);  // A resume line may repeat options.
    trainer::TrainOptions options;
    std::string config_name;
    options.train_maps = SharedMaps("dungeon-train");
    options.eval_maps = SharedMaps("dungeon-dev");
    app.add_option("--config", config_name)
        ->required()
        ->check(CLI::IsMember(trainer::TrainConfigNames()));
    std::vector<std::string> overrides;
    app.add_option("--set", overrides)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->allow_extra_args(false);
    bool show_config = false;
    app.add_flag("--show-config", show_config);
    CLI::Option* out = app.add_option("--out", options.out_model)->check(cli::NonEmpty());
    app.add_option("--resume", options.resume)->check(CLI::ExistingFile);
    app.add_option("--init", options.init_model)->check(CLI::ExistingFile);
    cli::AddDoubleOption(app, "--hours", &options.hours, 0.0, 10000.0);
    cli::AddIntOption(app, "--max-episodes", &options.max_episodes, 0, 100000000);
    cli::AddSeedOption(app, "--seed", &options.seed);
    cli::AddIntOption(app, "--threads", &options.threads, 1, 64);
    cli::AddIntOption(app, "--max-staleness", &options.max_staleness, 1, 1000000);
    app.add_option("--train-maps", options.train_maps);
    app.add_option("--eval-maps", options.eval_maps);
    app.add_option("--checkpoint", options.checkpoint);
    cli::AddIntOption(app, "--checkpoint-every", &options.checkpoint_seconds, 1, 1000000);
    app.add_option("--log", options.log_csv);
    app.add_option("--curve", options.curve_png);
    app.add_flag("--quiet", options.quiet);
    if (!cli::ParseCommandLine(app, argc, argv)) {
      std::fputs(usage.c_str(), stdout);
      return 0;
    }
    trainer::TrainConfigByName(config_name, &options.config);
    std::string error;
    for (const std::string& assignment : overrides) {
      if (!trainer::ApplyOverride(assignment, &options.config, &error)) {
        throw cli::UsageError(error);
      }
    }
    if (!options.config.Validate(&error)) throw cli::UsageError(error);
    if (show_config) {
      std::printf("%s\n", options.config.ToJson().c_str());
      return 0;
    }
    if (out->count() == 0) throw cli::UsageError("--out is required");
    CheckPaths(options);
    trainer::MpiWorld world;
    if (!trainer::StartMpiIfLaunched(&argc, &argv, &world, &error)) throw cli::UsageError(error);
    const trainer::MessageLimits limits = trainer::MessageLimitsFor(options.config);
    trainer::TrainOutcome outcome;
    if (world.rank > 0) {
      const auto link = trainer::MakeMpiCollectorLink(world, limits);
      outcome = trainer::RunCollection(options, *link, &error);
    } else if (world.size > 1) {
      const auto link = trainer::MakeMpiLearnerLink(world, limits);
      outcome = trainer::RunTraining(options, &error, link.get());
    } else {
      outcome = trainer::RunTraining(options, &error);
    }
    if (outcome != trainer::TrainOutcome::kOk) {
      std::fprintf(stderr, "ariadne-train: error%s: %s\n",
                   world.size > 1 ? (" on rank " + std::to_string(world.rank)).c_str() : "",
                   error.c_str());
    }
    // A failed rank ends every rank: a collector cannot go on without its learner, nor the
    // learner wait for a lost collector (OpenMPI 4.1 recovers no lost rank).
    trainer::EndMpi(world, outcome == trainer::TrainOutcome::kOk);
    return int(outcome);
  });
}
