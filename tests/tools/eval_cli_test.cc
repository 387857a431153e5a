// Runs the ariadne-eval binary as a user would, on a folder of generated maps,
// and checks its exit status, CSV, table and plot.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ariadne/sim/map_generator.h"
#include "ariadne/sim/map_png.h"
#include "tests/cli_test_support.h"

namespace ariadne::tools {
namespace {

using testing::CliResult;
using testing::Contains;
using testing::ReadText;

namespace fs = std::filesystem;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
  return fields;
}

// The CSV without the timing columns plan_ms_p50 and plan_ms_p99 (6 and 7),
// which change from run to run.
std::string WithoutTimes(const std::string& csv) {
  std::string out;
  for (const std::string& line : Lines(csv)) {
    std::vector<std::string> fields = Fields(line);
    if (fields.size() > 7) fields.erase(fields.begin() + 6, fields.begin() + 8);
    for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
    out += "\n";
  }
  return out;
}

class EvalCliTest : public testing::CliTest {
 protected:
  EvalCliTest() : CliTest("ariadne-eval") {}

  void SetUp() override {
    CliTest::SetUp();
    fs::create_directories(dir_ / "maps");
    // Written out of name order, so that the tool must sort them.
    const struct {
      const char* name;
      sim::MapLevel level;
      uint64_t seed;
    } maps[] = {{"c_medium.png", sim::MapLevel::kMedium, 4},
                {"a_easy.png", sim::MapLevel::kEasy, 2},
                {"b_complex.png", sim::MapLevel::kComplex, 3}};
    for (const auto& m : maps) {
      const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = m.level, .seed = m.seed});
      std::string error;
      ASSERT_TRUE(sim::SaveDungeonMap(truth, (dir_ / "maps" / m.name).string(), &error)) << error;
    }
    std::ofstream(dir_ / "maps" / "notes.txt") << "not a map\n";
  }

  // An untrained model file (ariadne-model init) at `name` in the test's folder.
  void WriteInitModel(const std::string& name) {
    const std::string model_tool = (testing::BinDir() / "ariadne-model").string();
    ASSERT_EQ(
        std::system(
            ("'" + model_tool + "' init --seed 1 --out '" + Path(name) + "' >/dev/null").c_str()),
        0);
  }
};

TEST_F(EvalCliTest, HelpPrintsUsage) {
  const CliResult r = Run("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "usage: ariadne-eval"));
}

TEST_F(EvalCliTest, UsageErrorsExitWithTwo) {
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"--planner nearest", "--maps DIR is required"},
      {"--maps maps", "--planner NAME[,NAME...] is required"},
      {"--maps maps --planner greedy", "--planner: 'greedy' is not a planner"},
      {"--maps maps --planner nearest,,nbvp", "--planner: empty name"},
      {"--maps maps --planner nearest,nearest", "--planner: 'nearest' is given twice"},
      {"--maps maps --planner nearest --threads 0", "--threads: Value 0 not in range 1 to 256"},
      {"--maps maps --planner nearest --threads 257", "--threads: Value 257 not in range 1 to 256"},
      {"--maps maps --planner nearest --threads x", "--threads: 'x'"},
      {"--maps maps --planner nearest --max-steps", "--max-steps: 1 required"},
      {"--maps maps --planner nearest --max-steps 100001",
       "--max-steps: Value 100001 not in range"},
      {"--maps maps --planner nearest --max-maps 0", "--max-maps: Value 0 not in range 1 to"},
      {"--maps maps --planner nearest --max-maps -2", "--max-maps: '-2' is not a non-negative"},
      {"--maps maps --planner nearest --seed -1", "--seed:"},
      {"--maps maps --planner nearest --model m.ariadne", "--model needs --planner ariadne"},
      {"--maps maps --planner nearest --bogus", "The following argument was not expected: --bogus"},
      {"--maps maps --planner nearest --help=1", "help was given a disallowed flag override"},
  };
  for (const auto& c : cases) {
    const CliResult r = Run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(Contains(r.err, std::string("ariadne-eval: error: ") + c.message)) << c.args;
    EXPECT_TRUE(Contains(r.err, "usage: ariadne-eval")) << c.args;
  }
}

// Outputs are checked before any episode runs: exit 2, and the other output
// is not written.
TEST_F(EvalCliTest, OutputPathsAreCheckedBeforeTheEpisodes) {
  CliResult r = Run("--maps maps --planner nearest --plot plot.png --csv absent/results.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--csv: cannot write absent/results.csv: no folder absent")) << r.err;
  EXPECT_FALSE(fs::exists(Path("plot.png")));
  EXPECT_FALSE(Contains(r.out, "nearest")) << r.out;  // No table: no episode ran.

  r = Run("--maps maps --planner nearest --csv out.png --plot maps/../out.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--csv and --plot name the same file maps/../out.png")) << r.err;
  EXPECT_FALSE(fs::exists(Path("out.png")));

  r = Run("--maps maps --planner nearest --csv maps");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--csv would replace the input --maps maps")) << r.err;
}

TEST_F(EvalCliTest, MissingOrEmptyFolderIsARuntimeError) {
  const CliResult missing = Run("--maps no_such_dir --planner nearest");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_TRUE(Contains(missing.err, "ariadne-eval: error: --maps: 'no_such_dir' is not a folder"));
  fs::create_directories(dir_ / "empty");
  const CliResult empty = Run("--maps empty --planner nearest");
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_TRUE(Contains(empty.err, "no .png or .yaml maps in 'empty'"));
}

TEST_F(EvalCliTest, WritesCsvTableAndPlotIndependentOfThreads) {
  const std::string common = "--maps maps --planner nearest,nbvp,utility10 --max-steps 6 --seed 3";
  const CliResult one = Run(common + " --threads 1 --csv one.csv --plot lengths.png");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const CliResult two = Run(common + " --threads 2 --csv two.csv");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_TRUE(Contains(one.err, "3 / 3 maps"));

  const std::string csv = ReadText(Path("one.csv"));
  const std::vector<std::string> lines = Lines(csv);
  ASSERT_EQ(lines.size(), 10u) << csv;  // Header + 3 maps x 3 planners.
  EXPECT_EQ(lines[0], "map,planner,length,steps,explored,done,plan_ms_p50,plan_ms_p99,stop");
  const char* maps[] = {"a_easy.png", "b_complex.png", "c_medium.png"};
  const char* planners[] = {"nearest", "nbvp", "utility10"};
  for (int m = 0; m < 3; ++m) {
    for (int p = 0; p < 3; ++p) {
      const std::vector<std::string> f = Fields(lines[1 + m * 3 + p]);
      ASSERT_EQ(f.size(), 9u) << lines[1 + m * 3 + p];
      EXPECT_EQ(f[0], maps[m]);
      EXPECT_EQ(f[1], planners[p]);
      EXPECT_GT(std::stod(f[2]), 0.0);
      const int steps = std::stoi(f[3]);
      EXPECT_GE(steps, 1);
      EXPECT_LE(steps, 6);
      EXPECT_GT(std::stod(f[4]), 0.0);
      EXPECT_TRUE(f[5] == "0" || f[5] == "1");
      EXPECT_GE(std::stod(f[7]), std::stod(f[6]));
      EXPECT_TRUE(f[8] == "done" || f[8] == "step_limit" || f[8] == "no_target") << f[8];
    }
  }
  EXPECT_EQ(WithoutTimes(ReadText(Path("two.csv"))), WithoutTimes(csv));

  EXPECT_TRUE(
      Contains(one.out, "| planner | length mean (std) | done | success | plan ms p50 / p99 |"));
  for (const char* p : planners) EXPECT_TRUE(Contains(one.out, std::string("| ") + p + " | "));
  const cv::Mat plot = cv::imread(Path("lengths.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(plot.empty());
  EXPECT_GT(plot.cols, 3 * 100);

  // --max-maps keeps the first maps in name order.
  const CliResult first =
      Run("--maps maps --planner nearest --max-steps 3 --max-maps 1 --csv f.csv");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::vector<std::string> rows = Lines(ReadText(Path("f.csv")));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(Fields(rows[1])[0], "a_easy.png");
}

TEST_F(EvalCliTest, RunsEveryPlanner) {
  ASSERT_NO_FATAL_FAILURE(WriteInitModel("m.ariadne"));
  const CliResult r =
      Run("--maps maps --max-maps 2 --max-steps 4 --model m.ariadne --csv all.csv --planner "
          "nearest,utility1,utility10,utility25,nbvp,tare_local,ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(ReadText(Path("all.csv")));
  ASSERT_EQ(lines.size(), 1u + 2 * 7);
  EXPECT_EQ(Fields(lines[7])[1], "ariadne");
  EXPECT_EQ(Fields(lines[14])[1], "ariadne");
  for (size_t i = 1; i < lines.size(); ++i) EXPECT_NE(Fields(lines[i])[8], "error") << lines[i];
}

// A floor of four times the paper's area: the classical planners explore it
// with the spaced lattice and finish; a model of the published window says
// that it sees maps of another size.
TEST_F(EvalCliTest, AFloorOfAnotherSizeRunsTheClassicalPlannersAndRefusesTheWindowsModel) {
  fs::create_directories(dir_ / "floors");
  const sim::GroundTruth floor = sim::GenerateDungeonMap({1280, 960, sim::MapLevel::kMedium, 5});
  std::string error;
  ASSERT_TRUE(sim::SaveDungeonMap(floor, (dir_ / "floors" / "floor.png").string(), &error))
      << error;
  ASSERT_NO_FATAL_FAILURE(WriteInitModel("m.ariadne"));
  const CliResult r =
      Run("--maps floors --model m.ariadne --csv floor.csv --planner utility10,ariadne");
  EXPECT_EQ(r.exit_code, 1) << "a failed episode fails the run: " << r.err;
  const std::vector<std::string> lines = Lines(ReadText(Path("floor.csv")));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(Fields(lines[1])[1], "utility10");
  EXPECT_EQ(Fields(lines[1])[5], "1") << lines[1];  // Done.
  EXPECT_GT(std::stoi(Fields(lines[1])[3]), 128) << "the step limit grows with the floor";
  EXPECT_EQ(Fields(lines[2])[8], "error") << lines[2];
  EXPECT_TRUE(Contains(r.err + r.out,
                       "the model does not take a map of 1280 x 960 cells (its own are "
                       "640 x 480)"))
      << r.err << r.out;
}

// A robot's map_server map is a world too, at the cell size given.
TEST_F(EvalCliTest, AMapServerMapIsAWorldAtTheCellSizeGiven) {
  fs::create_directories(dir_ / "robot");
  // 200 x 150 pixels of 0.1 m: a free room (254) in a wall (0), and two
  // walls across it with doors.
  std::string pixels(200 * 150, char(254));
  for (int y = 0; y < 150; ++y) {
    for (int x = 0; x < 200; ++x) {
      const bool border = x < 2 || y < 2 || x >= 198 || y >= 148;
      const bool walls = (x == 70 || x == 140) && (y < 60 || y > 80);
      if (border || walls) pixels[size_t(y) * 200 + x] = char(0);
    }
  }
  std::ofstream(dir_ / "robot" / "floor.pgm", std::ios::binary) << "P5\n200 150\n255\n" << pixels;
  std::ofstream(dir_ / "robot" / "floor.yaml")
      << "image: floor.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
         "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const CliResult r = Run("--maps robot --cell-size 0.05 --csv robot.csv --planner utility10");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(ReadText(Path("robot.csv")));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(Fields(lines[1])[0], "floor.yaml");
  EXPECT_EQ(Fields(lines[1])[8], "done") << lines[1];
  EXPECT_EQ(Run("--maps robot --cell-size 0 --planner utility10").exit_code, 2);
}

TEST_F(EvalCliTest, SeedChangesOnlyTheRandomisedPlanners) {
  const std::string common = "--maps maps --planner nearest,nbvp --max-steps 8 --threads 2";
  ASSERT_EQ(Run(common + " --seed 1 --csv s1.csv").exit_code, 0);
  ASSERT_EQ(Run(common + " --seed 1 --csv s1b.csv").exit_code, 0);
  ASSERT_EQ(Run(common + " --seed 2 --csv s2.csv").exit_code, 0);
  const std::vector<std::string> s1 = Lines(WithoutTimes(ReadText(Path("s1.csv"))));
  const std::vector<std::string> s2 = Lines(WithoutTimes(ReadText(Path("s2.csv"))));
  EXPECT_EQ(WithoutTimes(ReadText(Path("s1b.csv"))), WithoutTimes(ReadText(Path("s1.csv"))));
  ASSERT_EQ(s1.size(), s2.size());
  bool nbvp_differs = false;
  for (size_t i = 1; i < s1.size(); ++i) {
    const std::string planner = Fields(s1[i])[1];
    if (planner == "nearest") {
      EXPECT_EQ(s1[i], s2[i]);
    } else if (s1[i] != s2[i]) {
      nbvp_differs = true;
    }
  }
  EXPECT_TRUE(nbvp_differs);
}

}  // namespace
}  // namespace ariadne::tools
