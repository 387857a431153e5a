#include "trainer/privileged_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/sim/map_generator.h"

namespace ariadne::trainer {
namespace {

// The features against a direct count over the ground truth and the belief.
TEST(PrivilegedFeaturesTest, CountTheTrueFreeCellsTheRobotHasNotSeen) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kMedium, .seed = 4});
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, sim::EpisodeConfig{}).ok());
  for (int step = 0; step < 3; ++step) {
    const ObservationBuilder& obs = episode.observation();
    std::vector<float> features;
    AppendPrivilegedFeatures(episode, &features);
    ASSERT_EQ(features.size(), size_t(obs.node_count()) * kPrivilegedFeatureDim);
    const GridView belief = episode.belief();
    const auto unseen = [&](int x, int y) {
      return truth.at(x, y) == kCellFree && belief.cells[size_t(y) * belief.stride + x] == kCellUnknown;
    };
    // The lidar is exact: what is unseen of the free space is what is not known free.
    const int left = truth.free_cells - episode.known_free_cells();
    ASSERT_GT(left, 0);
    const int r = obs.config().utility_range;
    for (int i = 0; i < obs.node_count(); ++i) {
      const Point p = obs.node_coords()[i];
      int near = 0;
      for (int y = std::max(0, p.y - r); y <= std::min(truth.height - 1, p.y + r); ++y) {
        for (int x = std::max(0, p.x - r); x <= std::min(truth.width - 1, p.x + r); ++x) {
          near += unseen(x, y);
        }
      }
      EXPECT_FLOAT_EQ(features[2 * i], float(near) / 1000.0f) << i;
      EXPECT_FLOAT_EQ(features[2 * i + 1], float(left) / 10000.0f) << i;
    }
    // Move on to the first neighbour.
    const auto list = obs.neighbors(obs.current_node());
    ASSERT_GT(list.size(), 1u);
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(list[1], &result).ok());
  }
}

}  // namespace
}  // namespace ariadne::trainer
