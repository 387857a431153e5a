#include "cli/cli.h"
#include "tools/common/episode_options.h"

#include <climits>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/tool_main.h"
#include "tests/cli_test_support.h"

namespace ariadne::tools {
namespace {

using testing::Contains;

// argv for `args` (split at spaces), with a program name first.
class Argv {
 public:
  explicit Argv(const std::vector<std::string>& args) : words_{"tool"} {
    words_.insert(words_.end(), args.begin(), args.end());
    for (std::string& w : words_) pointers_.push_back(w.data());
  }
  int argc() const { return int(pointers_.size()); }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> words_;
  std::vector<char*> pointers_;
};

// Every helper of cli.h on one App, as a tool would set it up.
struct TestApp {
  explicit TestApp(cli::RepeatedOption repeated = cli::RepeatedOption::kLastWins) {
    cli::SetUpApp(app, repeated);
    cli::AddSeedOption(app, "--seed", &seed);
    cli::AddIntOption(app, "--threads", &threads, 1, 256);
    cli::AddIntOption(app, "--max-maps", &max_maps, 1, INT_MAX);
    cli::AddIndexListOption(app, "--actions", &actions);
    cli::AddDoubleOption(app, "--hours", &hours, 0.0, 100.0);
    app.add_option("--planner", planner)->check(cli::PlannerName());
    app.add_option("--level", level)->check(cli::MapLevelName());
    app.add_option("--out", out)->check(cli::NonEmpty());
    app.add_flag("--quiet", quiet)->disable_flag_override();
  }

  // cli::ParseCommandLine() on `args`: "help", "ok", or the cli::UsageError's message.
  std::string Parse(const std::vector<std::string>& args) {
    Argv argv(args);
    try {
      return cli::ParseCommandLine(app, argv.argc(), argv.argv()) ? "ok" : "help";
    } catch (const cli::UsageError& e) {
      return e.what();
    }
  }

  CLI::App app;
  uint64_t seed = 1;
  int threads = 0;
  std::optional<int> max_maps;
  std::optional<std::vector<int>> actions;
  std::string planner;
  std::string level;
  std::string out;
  bool quiet = false;
  double hours = 1.0;
};

TEST(CliTest, ParsesValuesInBothForms) {
  TestApp t;
  ASSERT_EQ(
      t.Parse({"--seed", "18446744073709551615", "--threads=3", "--max-maps", "007", "--actions",
               "12,40,7", "--planner", "nbvp", "--level=complex", "--out", "x.png", "--quiet"}),
      "ok");
  EXPECT_EQ(t.seed, UINT64_MAX);
  EXPECT_EQ(t.threads, 3);
  EXPECT_EQ(t.max_maps, 7);  // Leading zeros are decimal, not octal.
  EXPECT_EQ(t.actions, (std::vector<int>{12, 40, 7}));
  EXPECT_EQ(t.planner, "nbvp");
  EXPECT_EQ(t.level, "complex");
  EXPECT_EQ(t.out, "x.png");
  EXPECT_TRUE(t.quiet);
}

TEST(CliTest, FiniteRangeTakesTheWholeRange) {
  for (const char* text : {"0", "100", "2.5", "1e1"}) {
    TestApp t;
    EXPECT_EQ(t.Parse({"--hours", text}), "ok") << text;
  }
  TestApp t;
  ASSERT_EQ(t.Parse({"--hours=2.5"}), "ok");
  EXPECT_EQ(t.hours, 2.5);
}

TEST(CliTest, HelpIsNotAnError) {
  EXPECT_EQ(TestApp().Parse({"--help"}), "help");
  EXPECT_EQ(TestApp().Parse({"--seed", "3", "-h"}), "help");
  EXPECT_TRUE(Contains(TestApp().Parse({"--help=1"}), "help"));
  EXPECT_NE(TestApp().Parse({"--help=1"}), "help");
}

struct BadLine {
  std::vector<std::string> args;
  const char* message;
};

class CliBadLineTest : public ::testing::TestWithParam<BadLine> {};

TEST_P(CliBadLineTest, IsAUsageErrorNamingTheOption) {
  TestApp t;
  EXPECT_TRUE(Contains(t.Parse(GetParam().args), GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    Values, CliBadLineTest,
    ::testing::Values(
        // Integers are strict decimals: CLI11 alone reads 0x10 as hex and wraps -1.
        BadLine{{"--seed", "-1"}, "--seed: '-1' is not a non-negative integer"},
        BadLine{{"--seed", "0x10"}, "--seed: '0x10' is not a non-negative integer"},
        BadLine{{"--seed", "+1"}, "--seed: '+1' is not a non-negative integer"},
        BadLine{{"--seed", "1e3"}, "--seed: '1e3'"},
        BadLine{{"--seed", "18446744073709551616"},
                "--seed: '18446744073709551616' is out of range"},
        BadLine{{"--seed="}, "--seed"}, BadLine{{"--seed"}, "--seed"},
        // Range checks.
        BadLine{{"--threads", "0"}, "--threads: Value 0 not in range 1 to 256"},
        BadLine{{"--threads", "257"}, "--threads: Value 257 not in range 1 to 256"},
        BadLine{{"--threads", "99999999999"}, "--threads: Value 99999999999 not in range"},
        BadLine{{"--threads", "x"}, "--threads: 'x' is not a non-negative integer"},
        BadLine{{"--max-maps", "0"}, "--max-maps: Value 0 not in range 1 to"},
        // Floating-point ranges: CLI::Range alone passes NaN, whose comparisons are all false.
        BadLine{{"--hours", "nan"}, "--hours: Value nan not in range"},
        BadLine{{"--hours", "NaN"}, "--hours: Value NaN not in range"},
        BadLine{{"--hours", "-nan"}, "--hours: Value -nan not in range"},
        BadLine{{"--hours", "inf"}, "--hours: Value inf not in range"},
        BadLine{{"--hours", "-1"}, "--hours: Value -1 not in range"},
        BadLine{{"--hours", "100.5"}, "--hours: Value 100.5 not in range"},
        BadLine{{"--hours", "x"}, "--hours: 'x' is not a number"},
        // Index lists.
        BadLine{{"--actions", ""}, "--actions: the list is empty"},
        BadLine{{"--actions", "   "}, "--actions: the list is empty"},
        BadLine{{"--actions", "1,,2"}, "--actions: item 2 is empty"},
        BadLine{{"--actions", ",1"}, "--actions: item 1 is empty"},
        BadLine{{"--actions", "1,2,"}, "--actions: item 3 is empty (trailing comma)"},
        BadLine{{"--actions", "1,x7"}, "--actions: item 2 ('x7') is not a node index"},
        BadLine{{"--actions", "4,-4"}, "--actions: item 2 ('-4')"},
        BadLine{{"--actions", "+4"}, "--actions: item 1 ('+4')"},
        BadLine{{"--actions", "1 2"}, "--actions: item 1 ('1 2')"},
        BadLine{{"--actions", "1.5"}, "--actions: item 1 ('1.5')"},
        BadLine{{"--actions", "1,99999999999"}, "--actions: item 2 ('99999999999') is too large"},
        // Names.
        BadLine{{"--planner", "greedy"}, "--planner: 'greedy' is not a planner (nearest, "},
        BadLine{{"--level", "hard"}, "--level: 'hard' is not easy, medium or complex"},
        BadLine{{"--out", ""}, "--out: needs a value"},
        // Flags and unknown arguments.
        BadLine{{"--quiet=1"}, "quiet"}, BadLine{{"--bogus"}, "--bogus"},
        BadLine{{"stray"}, "stray"}));

TEST(CliTest, IndexListsAllowBlanksAroundItems) {
  TestApp t;
  ASSERT_EQ(t.Parse({"--actions", " 3 ,\t0,  007 "}), "ok");
  EXPECT_EQ(t.actions, (std::vector<int>{3, 0, 7}));
  ASSERT_EQ(t.Parse({"--actions", std::to_string(INT_MAX)}), "ok");
  EXPECT_EQ(t.actions, (std::vector<int>{INT_MAX}));
}

TEST(CliTest, RepeatedOptionsFollowTheToolsPolicy) {
  TestApp last(cli::RepeatedOption::kLastWins);
  ASSERT_EQ(last.Parse({"--threads", "3", "--threads", "5", "--actions", "1", "--actions", "2"}),
            "ok");
  EXPECT_EQ(last.threads, 5);
  EXPECT_EQ(last.actions, (std::vector<int>{2}));
  TestApp strict(cli::RepeatedOption::kError);
  EXPECT_TRUE(Contains(strict.Parse({"--threads", "3", "--threads", "5"}), "--threads"));
}

TEST(CliTest, ModelGoesWithTheLearnedPlanner) {
  EpisodeOptions options;
  EXPECT_NO_THROW(ResolveModelForPlanner(false, &options));
  EXPECT_TRUE(options.model_path.empty());
  // Without --model the policy planner runs the shipped model, or says it is missing.
  if (std::filesystem::is_regular_file(ShippedModelPath())) {
    EXPECT_NO_THROW(ResolveModelForPlanner(true, &options));
    EXPECT_EQ(options.model_path, ShippedModelPath());
  } else {
    EXPECT_THROW(ResolveModelForPlanner(true, &options), cli::UsageError);
  }
  options.model_path = "m.ariadne";
  EXPECT_NO_THROW(ResolveModelForPlanner(true, &options));
  EXPECT_EQ(options.model_path, "m.ariadne");
  EXPECT_THROW(ResolveModelForPlanner(false, &options), cli::UsageError);

  CLI::App app;
  cli::SetUpApp(app, cli::RepeatedOption::kLastWins);
  AddEpisodeOptions(app, &options);
  Argv argv({"--model", "n.ariadne", "--max-steps", "100000"});
  ASSERT_TRUE(cli::ParseCommandLine(app, argv.argc(), argv.argv()));
  EXPECT_EQ(options.model_path, "n.ariadne");
  EXPECT_EQ(options.max_steps, kMaxEpisodeSteps);
  Argv over({"--max-steps", "100001"});
  EXPECT_THROW(cli::ParseCommandLine(app, over.argc(), over.argv()), cli::UsageError);
}

}  // namespace
}  // namespace ariadne::tools
