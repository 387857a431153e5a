// The models we ship: models/default.ariadne (the scale-free setting: maps of
// any size), its int8 file models/default-int8.ariadne, and
// models/published-setting.ariadne (the paper's window). Each
// loads, `ariadne-model validate` accepts it, and as the simulator runs
// "ariadne" it finishes a dev map (a generated one where ../shared is absent)
// with the test done rule; the default also a floor of four times the area,
// which the published-setting model refuses with a message naming the sizes.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/model.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/episode_runner.h"
#include "ariadne/sim/map_generator.h"
#include "ariadne/sim/map_png.h"
#include "model_io/model_writer.h"
#include "tests/cli_test_support.h"
#include "tests/test_paths.h"
#include "tools/common/episode_options.h"

namespace ariadne {
namespace {

// A model file of this checkout's models/.
std::string ModelInTree(const char* file) {
  return (std::filesystem::path(ARIADNE_SOURCE_DIR) / "models" / file).string();
}

class ShippedModelTest : public testing::CliTest {
 protected:
  ShippedModelTest() : CliTest("ariadne-model") {}

  // Loads `path` into model_ after `ariadne-model validate` accepts it.
  void LoadValid(const std::string& path) {
    ASSERT_TRUE(std::filesystem::is_regular_file(path)) << path << " is missing";
    std::string error;
    ASSERT_TRUE(model_io::LoadModelFile(path, &bytes_, &model_, &error)) << error;
    const testing::CliResult validate = Run("validate '" + path + "'");
    EXPECT_EQ(validate.exit_code, 0) << validate.err;
    EXPECT_TRUE(testing::Contains(validate.out, "valid"));
  }

  // Runs the learned planner on `truth` in the evaluation's setting (the
  // model's observation at the map's size); expects the done rule to end it.
  void ExpectDone(const sim::GroundTruth& truth) {
    std::string error;
    sim::EpisodeConfig config;
    ASSERT_TRUE(tools::EpisodeConfigFor(truth, &model_, &config, &error)) << error;
    auto planner = baselines::MakePlanner("ariadne", &model_, config.observation.max_nodes,
                                          config.observation.k, 0, &error);
    ASSERT_NE(planner, nullptr) << error;
    sim::Episode episode;
    ASSERT_TRUE(episode.Reset(truth, config).ok());
    const Status s = sim::RunEpisode(episode, *planner);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_TRUE(episode.done()) << truth.name << " not explored after " << episode.steps()
                                << " steps";
  }

  std::vector<uint8_t> bytes_;
  Model model_;
};

sim::GroundTruth DevMapOrGenerated() {
  sim::GroundTruth truth;
  const std::filesystem::path dev_map =
      testing::SharedDir() / "maps" / "dungeon-dev" / "img_10007.png";
  std::string error;
  if (std::filesystem::exists(dev_map) && sim::LoadDungeonMap(dev_map.string(), &truth, &error)) {
    return truth;
  }
  return sim::GenerateDungeonMap({.level = sim::MapLevel::kMedium, .seed = 7});
}

// A floor of twice the paper's width and height, of a seed no evaluation uses.
sim::GroundTruth LargeFloor() {
  return sim::GenerateDungeonMap(
      {.width = 1280, .height = 960, .level = sim::MapLevel::kMedium, .seed = 3'000'000});
}

TEST_F(ShippedModelTest, TheDefaultFinishesADevMapAndAFloorOfFourTimesTheArea) {
  ASSERT_NO_FATAL_FAILURE(LoadValid(tools::ShippedModelPath()));
  EXPECT_GT(model_.observation_config().lattice_spacing, 0)
      << "the default must be a scale-free model: the ROS node plans with it on maps of any size";
  ExpectDone(DevMapOrGenerated());
  const sim::GroundTruth large = LargeFloor();
  ASSERT_EQ(large.width, 1280);
  ExpectDone(large);
}

// The same policy in int8, on the int8 products.
TEST_F(ShippedModelTest, TheInt8DefaultFinishesADevMapAndAFloorOfFourTimesTheArea) {
  ASSERT_NO_FATAL_FAILURE(LoadValid(ModelInTree("default-int8.ariadne")));
  EXPECT_GT(model_.observation_config().lattice_spacing, 0);
  ExpectDone(DevMapOrGenerated());
  ExpectDone(LargeFloor());
}

TEST_F(ShippedModelTest, ThePublishedSettingModelFinishesADevMapAndRefusesALargerOne) {
  ASSERT_NO_FATAL_FAILURE(LoadValid(ModelInTree("published-setting.ariadne")));
  EXPECT_EQ(model_.observation_config().lattice_spacing, 0);
  ExpectDone(DevMapOrGenerated());
  sim::EpisodeConfig config;
  std::string error;
  EXPECT_FALSE(tools::EpisodeConfigFor(LargeFloor(), &model_, &config, &error));
  EXPECT_TRUE(testing::Contains(error, "1280 x 960")) << error;
}

}  // namespace
}  // namespace ariadne
