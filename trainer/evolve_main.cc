// ariadne-evolve: evolution strategies with antithetic pairs on the
// whole-episode objective (trainer/evolution_run.h), from a model file.
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/tool_main.h"
#include "trainer/evolution_run.h"
#include "trainer/learning_curve.h"

namespace {

constexpr char kUsage[] =
    "usage: ariadne-evolve --init MODEL --train-maps DIR --out MODEL.ariadne [options]\n"
    "       ariadne-evolve --plot LOG.csv --out CURVES.png   (a run's log as its curves)\n"
    "  --init MODEL             the start (its network, observation and critic)\n"
    "  --train-maps DIR         .png maps of the iterations (any size the model's observation\n"
    "                           takes); repeatable: each folder gives an equal share\n"
    "  --eval-maps DIR          a folder of the evaluation that selects OUT.best.ariadne\n"
    "                           (repeatable: the mean length relative to the start's, averaged)\n"
    "  --resume CKPT            go on from a checkpoint of the same settings (OUT.ckpt)\n"
    "  --tune P1,P2             prefixes of the tensors that move (default decoder.,pointer.)\n"
    "  --pairs N                antithetic pairs per iteration (default 8)\n"
    "  --sigma S                perturbation in each tensor's start RMS (default 0.03)\n"
    "  --learning-rate L        Adam's, in the same units (default 0.003)\n"
    "  --maps-per-iteration N   maps an iteration takes from each training folder (default 24)\n"
    "  --eval-every N           iterations between evaluations (default 5)\n"
    "  --hours H                wall time of this run (default 1)\n"
    "  --max-iterations N       iterations in all, over resumes (default 0: no limit)\n"
    "  --checkpoint-every S     seconds between checkpoints (default 600)\n"
    "  --seed S                 the seed of the noise and of the maps (default 1)\n"
    "  --threads N              episodes run on N threads; the result does not depend on N\n"
    "  --quiet                  no progress lines\n"
    "writes OUT, OUT with .best.ariadne, OUT.ckpt, OUT with .csv (the log) and with .png\n"
    "(the evaluations' curves)\n"
    "exit status: 0 done, 1 failed, 2 bad command line or input\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace ariadne;
  return cli::ToolMain("ariadne-evolve", kUsage, [&] {
    CLI::App app{"ariadne-evolve"};
    cli::SetUpApp(app, cli::RepeatedOption::kLastWins);
    trainer::EvolutionOptions o;
    std::string plot;
    app.add_option("--plot", plot)->check(CLI::ExistingFile);
    app.add_option("--init", o.init_model)->check(CLI::ExistingFile);
    app.add_option("--train-maps", o.train_maps)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->allow_extra_args(false)
        ->check(CLI::ExistingDirectory);
    app.add_option("--out", o.out_model)->required()->check(cli::NonEmpty());
    app.add_option("--eval-maps", o.eval_maps)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->allow_extra_args(false)
        ->check(CLI::ExistingDirectory);
    app.add_option("--resume", o.resume)->check(CLI::ExistingFile);
    std::string tune;
    app.add_option("--tune", tune);
    cli::AddIntOption(app, "--pairs", &o.settings.pairs, 1, 4096);
    cli::AddDoubleOption(app, "--sigma", &o.settings.sigma, 1e-6, 10.0);
    cli::AddDoubleOption(app, "--learning-rate", &o.settings.learning_rate, 1e-9, 10.0);
    cli::AddIntOption(app, "--maps-per-iteration", &o.maps_per_iteration, 1, 100000);
    cli::AddIntOption(app, "--eval-every", &o.eval_interval, 1, 1000000);
    cli::AddDoubleOption(app, "--hours", &o.hours, 0.0, 10000.0);
    cli::AddIntOption(app, "--max-iterations", &o.max_iterations, 0, 100000000);
    cli::AddIntOption(app, "--checkpoint-every", &o.checkpoint_seconds, 1, 1000000);
    cli::AddSeedOption(app, "--seed", &o.seed);
    cli::AddIntOption(app, "--threads", &o.threads, 1, 64);
    app.add_flag("--quiet", o.quiet);
    if (!cli::ParseCommandLine(app, argc, argv)) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::string error;
    if (!plot.empty()) {
      if (!trainer::WriteEvolutionCurves(plot, o.out_model, "ariadne-evolve log " + plot, &error)) {
        throw cli::UsageError(error);
      }
      return 0;
    }
    if (o.init_model.empty() || o.train_maps.empty()) {
      throw cli::UsageError("--init and --train-maps are required (or --plot LOG.csv)");
    }
    if (!tune.empty()) {
      o.settings.tuned_prefixes.clear();
      std::istringstream list(tune);
      for (std::string prefix; std::getline(list, prefix, ',');) {
        if (!prefix.empty()) o.settings.tuned_prefixes.push_back(prefix);
      }
    }
    const trainer::EvolutionOutcome outcome = trainer::RunEvolution(o, &error);
    if (outcome != trainer::EvolutionOutcome::kOk) {
      std::fprintf(stderr, "ariadne-evolve: error: %s\n", error.c_str());
    }
    return int(outcome);
  });
}
