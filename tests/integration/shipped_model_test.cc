// The model we ship (models/default.ariadne): it loads, `ariadne-model
// validate` accepts it, and as the simulator runs "ariadne" it finishes a dev
// map (a generated map where ../shared is absent) with the test done rule.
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

class ShippedModelTest : public testing::CliTest {
 protected:
  ShippedModelTest() : CliTest("ariadne-model") {}
};

TEST_F(ShippedModelTest, LoadsValidatesAndFinishesAMap) {
  const std::string path = tools::ShippedModelPath();
  ASSERT_TRUE(std::filesystem::is_regular_file(path)) << path << " is missing";
  std::vector<uint8_t> bytes;
  Model model;
  std::string error;
  ASSERT_TRUE(model_io::LoadModelFile(path, &bytes, &model, &error)) << error;

  const testing::CliResult validate = Run("validate '" + path + "'");
  EXPECT_EQ(validate.exit_code, 0) << validate.err;
  EXPECT_TRUE(testing::Contains(validate.out, "valid"));

  sim::GroundTruth truth;
  const std::filesystem::path dev_map =
      testing::SharedDir() / "maps" / "dungeon-dev" / "img_10007.png";
  if (std::filesystem::exists(dev_map)) {
    ASSERT_TRUE(sim::LoadDungeonMap(dev_map.string(), &truth, &error)) << error;
  } else {
    sim::MapGeneratorConfig generator;
    generator.level = sim::MapLevel::kMedium;
    generator.seed = 7;
    truth = sim::GenerateDungeonMap(generator);
  }
  sim::EpisodeConfig config;
  config.observation = model.observation_config();
  auto planner = baselines::MakePlanner("ariadne", &model, config.observation.max_nodes,
                                        config.observation.k, 0, &error);
  ASSERT_NE(planner, nullptr) << error;
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  const Status s = sim::RunEpisode(episode, *planner);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(episode.done()) << truth.name << " not explored after " << episode.steps()
                              << " steps";
}

}  // namespace
}  // namespace ariadne
