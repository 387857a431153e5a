// Runs the ariadne-mapgen binary as a user would and checks its exit status,
// error messages and the maps it writes.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "ariadne/sim/map_generator.h"
#include "ariadne/sim/map_png.h"
#include "tests/cli_test_support.h"

namespace ariadne::tools {
namespace {

using testing::CliResult;
using testing::Contains;

namespace fs = std::filesystem;

class MapgenCliTest : public testing::CliTest {
 protected:
  MapgenCliTest() : CliTest("ariadne-mapgen") {}
};

TEST_F(MapgenCliTest, HelpPrintsUsage) {
  const CliResult r = Run("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "usage: ariadne-mapgen"));
}

TEST_F(MapgenCliTest, UsageErrorsExitWithTwo) {
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"--seed 1 --out m.png", "--level is required"},
      {"--level easy --out m.png", "--seed is required"},
      {"--level easy --seed 1", "--out is required"},
      {"--level hard --seed 1 --out m.png", "--level: 'hard' is not easy, medium or complex"},
      {"--level easy --seed -1 --out m.png", "--seed: '-1' is not a non-negative integer"},
      // --count is range-checked.
      {"--level easy --seed 1 --count 0 --out d", "--count: Value 0 not in range 1 to 100000"},
      {"--level easy --seed 1 --count 100001 --out d", "--count: Value 100001 not in range"},
      {"--level easy --seed 1 --count 2 --out m.png", "--out names one file but --count is 2"},
      {"--level easy --seed 18446744073709551615 --count 2 --out d",
       "--seed + --count - 1 exceeds the largest 64-bit seed"},
      {"--level easy --seed 1 --out ''", "--out: needs a value"},
      {"--level easy --seed 1 --seed 2 --out m.png", "--seed: At Most 1 required but received 2"},
      {"--level easy --seed 1 --out m.png --bogus",
       "The following argument was not expected: --bogus"},
  };
  for (const auto& c : cases) {
    const CliResult r = Run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(Contains(r.err, std::string("ariadne-mapgen: error: ") + c.message)) << c.args;
    EXPECT_TRUE(Contains(r.err, "usage: ariadne-mapgen")) << c.args;
    EXPECT_FALSE(fs::exists(Path("m.png"))) << c.args;
  }
}

// The output is checked before a map is generated: exit 2.
TEST_F(MapgenCliTest, UnwritableOutputIsRefusedBeforeTheMaps) {
  CliResult r = Run("--level easy --seed 1 --out absent/m.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out: cannot write absent/m.png: no folder absent")) << r.err;
  EXPECT_FALSE(fs::exists(Path("absent")));

  std::ofstream(Path("plain_file")) << "x";
  r = Run("--level easy --seed 1 --count 2 --out plain_file/maps");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "plain_file is not a folder")) << r.err;
  EXPECT_FALSE(Contains(r.out, "easy_1.png")) << r.out;
}

TEST_F(MapgenCliTest, WritesOneFileOrAFolderOfMaps) {
  CliResult r = Run("--level easy --seed 4 --out one.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  sim::GroundTruth truth;
  std::string error;
  EXPECT_TRUE(sim::LoadDungeonMap(Path("one.png"), &truth, &error)) << error;

  r = Run("--level=medium --seed=7 --count=2 --out maps");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(Path("maps/medium_7.png")));
  EXPECT_TRUE(fs::exists(Path("maps/medium_8.png")));
  EXPECT_FALSE(fs::exists(Path("maps/medium_9.png")));
  EXPECT_TRUE(Contains(r.out, "medium_8.png: "));
}

TEST_F(MapgenCliTest, WritesFloorsOfAnySize) {
  const CliResult r = Run("--level complex --seed 3 --width 1280 --height 960 --out floors");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  sim::GroundTruth truth;
  std::string error;
  ASSERT_TRUE(sim::LoadDungeonMap(Path("floors/complex_1280x960_3.png"), &truth, &error, 0, 0))
      << error;
  EXPECT_EQ(truth.width, 1280);
  EXPECT_EQ(truth.height, 960);
  const sim::GroundTruth same = sim::GenerateDungeonMap({1280, 960, sim::MapLevel::kComplex, 3});
  EXPECT_EQ(truth.cells, same.cells);
  EXPECT_EQ(Run("--level easy --seed 1 --width 32767 --height 32767 --out x.png").exit_code, 2);
  EXPECT_EQ(Run("--level easy --seed 1 --width 63 --out x.png").exit_code, 2);
}

}  // namespace
}  // namespace ariadne::tools
