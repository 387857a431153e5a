// Runs the ariadne-explore binary as a user would and checks its exit status,
// error messages and outputs.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/common/render.h"
#include "tools/common/trace_json.h"

#include "tests/cli_test_support.h"

namespace ariadne::tools {
namespace {

using testing::CliResult;
using testing::Contains;
using testing::ReadText;

namespace fs = std::filesystem;

// DungeonMaps colours (../shared/docs/reference-setting.md, "Maps"), BGR.
const cv::Scalar kFreeBgr(194, 195, 195);
const cv::Scalar kWallBgr(127, 127, 127);
const cv::Scalar kStartBgr(0, 216, 255);

class ExploreCliTest : public testing::CliTest {
 protected:
  ExploreCliTest() : CliTest("ariadne-explore") {}
};

TEST_F(ExploreCliTest, HelpPrintsUsage) {
  const CliResult r = Run("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "usage: ariadne-explore"));
}

TEST_F(ExploreCliTest, UsageErrorsExitWithTwo) {
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"", "give exactly one of --map"},
      {"--map a.png --generate easy", "give exactly one of --map"},
      {"--generate hard", "--generate: 'hard'"},
      {"--map a.png --seed 3", "--seed needs --generate"},
      {"--generate easy --seed -1", "--seed:"},
      {"--generate easy --bogus", "The following argument was not expected: --bogus"},
      {"--generate easy --max-steps", "--max-steps: 1 required"},
      {"--generate easy --max-steps 0", "--max-steps: Value 0 not in range 1 to 100000"},
      {"--generate easy --max-steps 100001", "--max-steps: Value 100001 not in range 1 to 100000"},
      {"--generate easy --max-steps 5x", "--max-steps: '5x'"},
      {"--generate easy --planner greedy", "--planner: 'greedy' is not a planner (nearest, "},
      {"--generate easy --planner nbvp --model m.ariadne", "--model needs --planner ariadne"},
      {"--generate easy --planner nbvp --sample", "--sample needs --planner ariadne"},
      {"--generate easy --planner-seed x", "--planner-seed: 'x'"},
      {"--generate easy --planner nearest --actions 1",
       "--planner and --actions exclude each other"},
      {"--generate easy --frames d --video v.mp4", "--frames and --video exclude each other"},
      {"--generate easy --video v.mkv", "--video: 'v.mkv' is not .mp4 or .avi"},
      {"--generate easy --done-rule never", "--done-rule: 'never'"},
      {"--generate easy --quiet=1", "quiet was given a disallowed flag override"},
  };
  for (const auto& c : cases) {
    const CliResult r = Run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(Contains(r.err, std::string("ariadne-explore: error: ") + c.message)) << c.args;
  }
}

TEST_F(ExploreCliTest, MalformedActionListIsAUsageError) {
  const CliResult r = Run("--generate easy --actions '3,,7'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "ariadne-explore: error: --actions: item 2 is empty"));
  const CliResult r2 = Run("--generate easy --actions 3,x");
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_TRUE(Contains(r2.err, "--actions: item 2 ('x')"));
}

TEST_F(ExploreCliTest, MissingMapFileIsARuntimeError) {
  const std::string missing = Path("no_such_map.png");
  const CliResult r = Run("--map '" + missing + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "ariadne-explore: error: "));
  EXPECT_TRUE(Contains(r.err, "no_such_map.png"));
  EXPECT_FALSE(fs::exists(Path("run.png")));
}

// A classical planner explores a map of any size; the learned policy only
// maps of its model's window, and says so.
TEST_F(ExploreCliTest, AMapOfAnotherSizeIsForTheClassicalPlannersOnly) {
  cv::Mat image(100, 100, CV_8UC3, kFreeBgr);
  cv::rectangle(image, cv::Rect(40, 40, 16, 16), kStartBgr, cv::FILLED);
  ASSERT_TRUE(cv::imwrite(Path("small.png"), image));
  const CliResult classical = Run("--map '" + Path("small.png") + "' --quiet");
  EXPECT_EQ(classical.exit_code, 0) << classical.err;
  const CliResult learned = Run("--map '" + Path("small.png") + "' --planner ariadne --quiet");
  EXPECT_EQ(learned.exit_code, 1);
  EXPECT_TRUE(Contains(learned.err, "ariadne-explore: error: "));
  EXPECT_TRUE(Contains(learned.err, "expected 640x480")) << learned.err;
}

TEST_F(ExploreCliTest, MapWithoutStartSquareIsARuntimeError) {
  cv::Mat image(480, 640, CV_8UC3, kWallBgr);
  cv::rectangle(image, cv::Rect(100, 100, 300, 200), kFreeBgr, cv::FILLED);
  ASSERT_TRUE(cv::imwrite(Path("no_start.png"), image));
  const CliResult r = Run("--map '" + Path("no_start.png") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "ariadne-explore: error: "));
  EXPECT_TRUE(Contains(r.err, "start"));
}

// Outputs are checked before the episode runs: an unwritable one, two that
// are one file, or one that is the input map is a usage error, and no other
// output is written.
TEST_F(ExploreCliTest, OutputPathsAreCheckedBeforeTheRun) {
  CliResult r =
      Run("--generate easy --seed 3 --max-steps 5 --quiet --dump trace.json "
          "--out absent/run.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out: cannot write absent/run.png: no folder absent")) << r.err;
  EXPECT_FALSE(Contains(r.out, "trajectory length")) << r.out;
  EXPECT_FALSE(fs::exists(Path("trace.json")));

  std::ofstream(Path("plain_file")) << "x";
  r = Run("--generate easy --seed 3 --quiet --out run.png --dump plain_file/trace.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(
      Contains(r.err, "--dump: cannot write plain_file/trace.json: plain_file is not a folder"))
      << r.err;
  EXPECT_FALSE(fs::exists(Path("run.png")));

  r = Run("--generate easy --seed 3 --quiet --out same.png --dump ./same.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out and --dump name the same file ./same.png")) << r.err;
  EXPECT_FALSE(fs::exists(Path("same.png")));

  cv::Mat image(480, 640, CV_8UC3, kFreeBgr);
  cv::rectangle(image, cv::Rect(40, 40, 16, 16), kStartBgr, cv::FILLED);
  ASSERT_TRUE(cv::imwrite(Path("map.png"), image));
  const std::string before = ReadText(Path("map.png"));
  r = Run("--map map.png --quiet --out map.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out would replace the input --map map.png")) << r.err;
  EXPECT_EQ(ReadText(Path("map.png")), before);
}

TEST_F(ExploreCliTest, ActionToMissingNodeIsARuntimeError) {
  const CliResult r = Run("--generate easy --seed 3 --actions 99999");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "ariadne-explore: error: step 1: action 99999 names no node"));
}

TEST_F(ExploreCliTest, ShortRunWritesPictureAndTrace) {
  const CliResult r = Run("--generate easy --seed 3 --max-steps 5 --quiet --out tmp.png --dump '" +
                          Path("trace.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(Contains(r.out, "trajectory length: "));
  EXPECT_TRUE(Contains(r.out, "observation update: "));
  EXPECT_FALSE(Contains(r.out, "step   1  action"));  // --quiet

  const cv::Mat picture = cv::imread(Path("tmp.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty());
  const RenderOptions defaults;
  EXPECT_EQ(picture.cols, 640 * defaults.scale);
  EXPECT_EQ(picture.rows, 480 * defaults.scale + kRenderBannerHeight);

  const auto json = nlohmann::json::parse(ReadText(Path("trace.json")));
  for (const char* key : {"map", "start", "ground_truth_free_cells", "steps"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  const auto& steps = json["steps"];
  ASSERT_TRUE(steps.is_array());
  ASSERT_GE(steps.size(), 2u);
  ASSERT_LE(steps.size(), 6u);
  for (size_t i = 0; i < steps.size(); ++i) {
    for (const char* key :
         {"step", "robot", "node_coords", "utility", "guidepost", "neighbors", "frontiers",
          "known_free_cells", "known_occupied_cells", "travel_dist", "action"}) {
      EXPECT_TRUE(steps[i].contains(key)) << "step " << i << " " << key;
    }
    EXPECT_EQ(steps[i]["step"], i);
    const bool last = i + 1 == steps.size();
    EXPECT_EQ(steps[i]["action"].is_null(), last) << i;
    EXPECT_EQ(steps[i].contains("reward_after_action"), !last) << i;
    EXPECT_EQ(steps[i].contains("done_after_action"), !last) << i;
  }
  EXPECT_EQ(steps[0]["robot"], json["start"]);
  EXPECT_EQ(steps[0]["travel_dist"], 0.0);

  Trace trace;
  std::string error;
  ASSERT_TRUE(ReadTrace(Path("trace.json"), &trace, &error)) << error;
  EXPECT_EQ(trace.steps.size(), steps.size());
  EXPECT_FALSE(trace.steps.back().action.has_value());
  EXPECT_GT(trace.steps.back().travel_dist, 0.0);
}

TEST_F(ExploreCliTest, RunsEveryPlannerOfTheRegistry) {
  const std::string model_tool = std::string(ARIADNE_BIN_DIR) + "/ariadne-model";
  ASSERT_EQ(std::system(
                ("'" + model_tool + "' init --seed 1 --out '" + Path("m.ariadne") + "' >/dev/null")
                    .c_str()),
            0);
  for (const char* planner :
       {"nearest", "utility1", "utility10", "utility25", "nbvp", "tare_local", "ariadne"}) {
    const std::string model = std::string(planner) == "ariadne" ? " --model m.ariadne" : "";
    const CliResult r =
        Run(std::string("--generate medium --seed 2 --max-steps 3 --quiet --planner ") + planner +
            model + " --planner-seed 4");
    EXPECT_EQ(r.exit_code, 0) << planner << ": " << r.err;
    EXPECT_TRUE(Contains(r.out, "steps: 3")) << planner;
  }
  const CliResult sampled =
      Run("--generate medium --seed 2 --max-steps 3 --quiet --planner ariadne --model m.ariadne "
          "--sample --planner-seed 2");
  EXPECT_EQ(sampled.exit_code, 0) << sampled.err;
}

TEST_F(ExploreCliTest, ReplaysActionsAndWritesFrames) {
  const CliResult first =
      Run("--generate easy --seed 3 --max-steps 1 --quiet --dump '" + Path("first.json") + "'");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  Trace planned;
  std::string error;
  ASSERT_TRUE(ReadTrace(Path("first.json"), &planned, &error)) << error;
  ASSERT_EQ(planned.steps.size(), 2u);
  const int action = *planned.steps[0].action;

  const CliResult replay =
      Run("--generate easy --seed 3 --actions " + std::to_string(action) + " --frames '" +
          Path("frames") + "' --dump '" + Path("replay.json") + "'");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_TRUE(Contains(replay.out, "stopped: end of the action list"));
  Trace replayed;
  ASSERT_TRUE(ReadTrace(Path("replay.json"), &replayed, &error)) << error;
  ASSERT_EQ(replayed.steps.size(), 2u);
  EXPECT_EQ(*replayed.steps[0].action, action);
  EXPECT_EQ(replayed.steps[1].robot, planned.steps[1].robot);
  EXPECT_EQ(replayed.steps[1].travel_dist, planned.steps[1].travel_dist);
  EXPECT_TRUE(fs::exists(Path("frames/frame_00000.png")));
  EXPECT_TRUE(fs::exists(Path("frames/frame_00001.png")));
  EXPECT_FALSE(fs::exists(Path("frames/frame_00002.png")));
  EXPECT_TRUE(fs::exists(Path("run.png")));  // The default --out.

  const std::string twice = std::to_string(action) + "," + std::to_string(action);
  const CliResult again = Run("--generate easy --seed 3 --quiet --actions " + twice);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_TRUE(Contains(again.err, "ariadne-explore: error: step 2: cannot move from node " +
                                      std::to_string(action) + " to node " +
                                      std::to_string(action)));
}

}  // namespace
}  // namespace ariadne::tools
