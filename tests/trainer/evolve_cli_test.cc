// ariadne-evolve end to end on generated maps from the shipped model: one run
// against a run stopped and resumed on another thread count, two training
// folders, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "ariadne/model.h"
#include "model_io/model_writer.h"
#include "tests/cli_test_support.h"
#include "trainer/parameters.h"

namespace ariadne::trainer {
namespace {

using ariadne::testing::Contains;

class EvolveCliTest : public ariadne::testing::CliTest {
 protected:
  EvolveCliTest() : CliTest("ariadne-evolve") {}
  void SetUp() override {
    CliTest::SetUp();
    const std::string mapgen = (ariadne::testing::BinDir() / "ariadne-mapgen").string();
    for (const char* folder : {"train", "dev"}) {
      ASSERT_EQ(std::system(("'" + mapgen + "' --level easy --seed " +
                             (folder[0] == 't' ? "1000000000" : "1000000500") +
                             " --count 3 --out '" + Path(folder) + "' > /dev/null")
                                .c_str()),
                0);
    }
  }
  std::string Common() const {
    return "--init '" + ariadne::testing::ShippedModelPath() +
           "' --train-maps train --eval-maps dev --pairs 2 --maps-per-iteration 2 --eval-every 1 ";
  }
  // The policy weights of a model file the run wrote.
  std::vector<float> Policy(const std::string& file) const {
    std::vector<uint8_t> bytes;
    std::string error;
    Model model;
    EXPECT_TRUE(model_io::ReadFileBytes(Path(file), &bytes, &error)) << error;
    EXPECT_TRUE(model.Load(bytes).ok()) << file;
    std::vector<float> policy;
    EXPECT_TRUE(
        ReadModelParameters(Path(file), model.network(), NetworkRole::kPolicy, &policy, &error))
        << error;
    return policy;
  }
};

TEST_F(EvolveCliTest, AResumedRunOnTwoThreadsEndsAsOneRunOnOne) {
  auto r = Run(Common() + "--max-iterations 2 --out whole.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "iteration 1 |"));
  EXPECT_TRUE(Contains(r.out, "eval dev:"));
  for (const char* file :
       {"whole.ariadne", "whole.best.ariadne", "whole.ariadne.ckpt", "whole.csv", "whole.png"}) {
    EXPECT_TRUE(std::filesystem::exists(Path(file))) << file;
  }
  r = Run(Common() + "--max-iterations 1 --out part.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run(Common() +
          "--max-iterations 2 --threads 2 --resume part.ariadne.ckpt --out part.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(Contains(r.out, "iteration 0 |"));
  const std::vector<float> whole = Policy("whole.ariadne"), part = Policy("part.ariadne");
  ASSERT_FALSE(whole.empty());
  EXPECT_EQ(whole, part);
  EXPECT_NE(whole, Policy(ariadne::testing::ShippedModelPath()));
  const std::string log = ariadne::testing::ReadText(Path("part.csv"));
  EXPECT_TRUE(Contains(log, "\niteration,0,"));
  EXPECT_TRUE(Contains(log, "\niteration,1,"));
  EXPECT_TRUE(Contains(log, "\neval,2,"));
}

// Width and height from a PNG's header; {0, 0} when it is not a PNG.
std::pair<int, int> PngSize(const std::string& bytes) {
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0) return {0, 0};
  const auto word = [&](size_t at) {
    return int(uint8_t(bytes[at])) << 24 | int(uint8_t(bytes[at + 1])) << 16 |
           int(uint8_t(bytes[at + 2])) << 8 | int(uint8_t(bytes[at + 3]));
  };
  return {word(16), word(20)};
}

// The run draws its evaluations as it goes; --plot draws a committed log, a
// panel per evaluation folder, and refuses a log that is not one.
TEST_F(EvolveCliTest, TheCurvesOfARunAndOfALogArePanelsPerEvaluationFolder) {
  auto r = Run(Common() + "--max-iterations 1 --out run.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::pair<int, int> one = PngSize(ariadne::testing::ReadText(Path("run.png")));
  EXPECT_GT(one.first, 0);
  {
    std::ofstream log(Path("two.csv"));
    log << "kind,iteration,hours,folder,length,done,score_rms,differ,step\n"
        << "eval,0,0.01,dev,1200.0,1.000,,,\neval,0,0.02,x4,12000.0,1.000,,,\n"
        << "iteration,0,0.03,,2400.0,1.000,0.01,0.5,0.2\n"
        << "eval,5,0.04,dev,1190.0,1.000,,,\neval,5,0.05,x4,11900.0,1.000,,,\n";
  }
  r = Run("--plot two.csv --out two.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::pair<int, int> two = PngSize(ariadne::testing::ReadText(Path("two.png")));
  EXPECT_EQ(two.first, one.first);
  EXPECT_GT(two.second, one.second) << "two folders, two panels";
  {
    std::ofstream log(Path("bad.csv"));
    log << "kind,iteration,hours,folder,length\neval,0,0.01,dev,1200.0\neval,one,0.02,dev,1.0\n";
  }
  r = Run("--plot bad.csv --out bad.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "line 3")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("bad.png")));
}

TEST_F(EvolveCliTest, EachTrainingFolderGivesAnIterationItsShare) {
  const auto r = Run(Common() + "--train-maps dev --max-iterations 1 --out two.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "2 maps an iteration from each of train (3 maps), dev (3 maps)"))
      << r.out;
  EXPECT_TRUE(Contains(r.out, "on its 4 maps")) << r.out;
}

TEST_F(EvolveCliTest, RefusesACheckpointOfOtherSettingsAndTooFewMaps) {
  auto r = Run(Common() + "--max-iterations 1 --out m.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run(Common() + "--sigma 0.1 --max-iterations 2 --resume m.ariadne.ckpt --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "written with other settings")) << r.err;
  // A checkpoint of one training folder does not resume a run of two.
  r = Run(Common() + "--train-maps dev --max-iterations 2 --resume m.ariadne.ckpt --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "written with other settings")) << r.err;
  // A truncated checkpoint and one that is not a checkpoint.
  const std::string bytes = ariadne::testing::ReadText(Path("m.ariadne.ckpt"));
  std::ofstream(Path("cut.ckpt"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  r = Run(Common() + "--max-iterations 2 --resume cut.ckpt --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "cut.ckpt is truncated")) << r.err;
  std::ofstream(Path("other.ckpt")) << "{\"magic\": \"ariadne-evolve checkpoint 1\"}\n";
  r = Run(Common() + "--max-iterations 2 --resume other.ckpt --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "malformed header")) << r.err;
  r = Run(Common() + "--maps-per-iteration 4 --out n.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "train has 3 maps, fewer than the 4")) << r.err;
  r = Run(Common() + "--tune nothing. --out n.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "no tensor")) << r.err;
}

}  // namespace
}  // namespace ariadne::trainer
