// The command lines of the ariadne tools, on CLI11 (conventions: a command-line
// parser is written once). A tool builds a CLI::App, sets it up with
// SetUpApp(), adds its options with CLI11 and the value checks below, and
// calls ParseCommandLine(): CLI11's parse errors become a UsageError (exit 2
// in ToolMain) carrying CLI11's one-line message, which names the option.
// --help prints the tool's own usage text, as before: that text is the one
// description of the options, so the options here carry none.
//
// Range checks use CLI::Range; every integer option first goes through
// Decimal(), because CLI11 2.1 reads "010" as octal, "0x10" as hex and wraps
// "-1" into an unsigned type. Floating-point options use FiniteRange(), not
// CLI::Range, which lets "nan" through (every comparison with NaN is false).
#ifndef ARIADNE_CLI_CLI_H_
#define ARIADNE_CLI_CLI_H_

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ariadne::cli {

// What an option given twice does.
enum class RepeatedOption {
  kLastWins,  // ariadne-explore and ariadne-eval: the last value counts.
  kError,     // ariadne-mapgen and ariadne-model: a usage error.
};

// -h/--help (taking no value) and the policy for repeated options, for `app`
// and the subcommands added to it afterwards.
void SetUpApp(CLI::App& app, RepeatedOption repeated);

// Parses `argv` into `app`. False when -h or --help was given (the tool prints
// its usage and exits 0); a UsageError for any other CLI11 parse error.
bool ParseCommandLine(CLI::App& app, int argc, char** argv);

// A strict unsigned decimal integer that fits in 64 bits: digits only (no
// sign, blank or prefix; leading zeros are decimal). Rewrites the text to its
// plain decimal form for CLI11's conversion. Message: "'x' is not a
// non-negative integer".
CLI::Validator Decimal();

// An unsigned 64-bit seed: Decimal().
CLI::Option* AddSeedOption(CLI::App& app, const std::string& name, uint64_t* seed);
// An integer in [min, max]: Decimal() then CLI::Range(min, max).
CLI::Option* AddIntOption(CLI::App& app, const std::string& name, int* value, int min, int max);
CLI::Option* AddIntOption(CLI::App& app, const std::string& name, std::optional<int>* value,
                          int min, int max);

// A finite number in [min, max]: refuses "nan" and "inf" as well as a
// number outside, with CLI::Range's message ("Value x not in range a to b").
CLI::Validator FiniteRange(double min, double max);
// A floating-point option in [min, max]: FiniteRange(min, max).
CLI::Option* AddDoubleOption(CLI::App& app, const std::string& name, double* value, double min,
                             double max);

// A comma-separated list of node indices ("12,40,7"; blanks around an item
// allowed): each a non-negative decimal int. Rejects an empty list and empty
// items (CLI11's own delimiter drops them), naming the item by its 1-based
// position.
CLI::Option* AddIndexListOption(CLI::App& app, const std::string& name,
                                std::optional<std::vector<int>>* list);

// One of the planner registry's names (tools/common/planner_registry.h).
CLI::Validator PlannerName();
// The message for a name that is not a planner: "'x' is not a planner (nearest, ...)".
std::string NotAPlanner(const std::string& name);

// easy, medium or complex (sim/map_generator.h).
CLI::Validator MapLevelName();

// A non-empty value (a file name, say); message "needs a value".
CLI::Validator NonEmpty();

}  // namespace ariadne::cli

#endif  // ARIADNE_CLI_CLI_H_
