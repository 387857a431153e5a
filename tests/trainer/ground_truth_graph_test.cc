// The ground-truth critic's graph: every node the policy sees is in it, the
// robot's node lists the policy's actions at their positions, node 0 is the
// policy's node 0, and the networks mask the same actions on both graphs.
#include "trainer/ground_truth_graph.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/sim/map_generator.h"
#include "tests/trainer/one_openmp_thread.h"
#include "trainer/parameters.h"
#include "trainer/trainable_network.h"

namespace ariadne::trainer {
namespace {

// The (x, y) features of node i of `g`: both graphs use the same formula.
std::pair<float, float> Position(const GraphRecord& g, int i) {
  return {g.features[size_t(i) * kNodeFeatureDim], g.features[size_t(i) * kNodeFeatureDim + 1]};
}

// The mask a critic puts on graph `g`'s actions.
std::vector<uint8_t> Mask(const GraphRecord& g, int k) {
  NetworkConfig n;
  n.embedding_dim = 16;
  n.heads = 2;
  n.encoder_layers = 1;
  n.feed_forward_dim = 32;
  n.k = k;
  TrainableNetwork<float> net(n, NetworkRole::kCritic);
  const std::vector<float> params = InitParameters(n, NetworkRole::kCritic, 1);
  GraphBatch batch;
  batch.Clear(kNodeFeatureDim, k);
  batch.Add(g.node_count, g.features.data(), g.neighbors.data(), g.counts.data(), k, g.current);
  std::vector<float> out(static_cast<size_t>(k), 0.0f);
  net.Forward(params, batch, out);
  return net.mask();
}

// Along the first `steps` decisions of a nearest-frontier episode on a
// generated map of `width` x `height`.
void CheckAlongAnEpisode(const ObservationConfig& setting, int width, int height, int steps) {
  const ariadne::testing::OneOpenMpThread one_thread;
  const sim::GroundTruth truth = sim::GenerateDungeonMap(
      {.width = width, .height = height, .level = sim::MapLevel::kMedium, .seed = 11});
  sim::EpisodeConfig base;
  base.observation = setting;
  const sim::EpisodeConfig config = sim::EpisodeConfigForMap(truth, base);
  sim::Episode episode;
  ASSERT_TRUE(episode.Reset(truth, config).ok());
  const ObservationConfig& obs = episode.observation().config();
  GroundTruthGraph graph;
  std::string error;
  ASSERT_TRUE(graph.Build(truth, obs, &error)) << error;
  std::unique_ptr<planning::KeyNodeGraph> view;
  if (obs.policy_window > 0) {
    view = std::make_unique<planning::KeyNodeGraph>();
    ASSERT_TRUE(view->Init(obs, obs.max_nodes).ok());
  }
  baselines::NearestFrontierPlanner planner;
  ASSERT_TRUE(planner.Init(obs.max_nodes, obs.k).ok());
  bool saw_unseen = false, saw_other_zero = false;
  const Point start = episode.observation().node_coords()[0];
  for (int step = 0; step < steps && !episode.done(); ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    GraphRecord policy;
    if (view != nullptr) {
      ASSERT_TRUE(view->Build(episode.observation()).ok());
      policy = GraphRecord::FromView(*view, obs.k);
    } else {
      policy = GraphRecord::FromObservation(episode.observation());
    }
    GraphRecord critic;
    ASSERT_TRUE(graph.CriticGraph(episode, view.get(), &critic, &error)) << error;
    EXPECT_EQ(critic.node_count, graph.node_count());
    EXPECT_GE(critic.node_count, episode.observation().node_count());
    EXPECT_EQ(Position(critic, 0), Position(policy, 0));
    // The robot's node: the policy's actions, each at its position.
    EXPECT_EQ(Position(critic, critic.current), Position(policy, policy.current));
    ASSERT_EQ(critic.counts[critic.current], policy.counts[policy.current]);
    for (int a = 0; a < policy.counts[policy.current]; ++a) {
      EXPECT_EQ(Position(critic, critic.neighbors[size_t(critic.current) * obs.k + a]),
                Position(policy, policy.neighbors[size_t(policy.current) * obs.k + a]))
          << "action " << a;
    }
    // The robot's cell is known; its utility is the observation's.
    const float* at_robot = critic.features.data() + size_t(critic.current) * kNodeFeatureDim;
    EXPECT_EQ(at_robot[3], 0.0f);
    EXPECT_EQ(at_robot[2], policy.features[size_t(policy.current) * kNodeFeatureDim + 2]);
    for (int i = 0; i < critic.node_count; ++i) {
      saw_unseen = saw_unseen || critic.features[size_t(i) * kNodeFeatureDim + 2] == -1.0f;
    }
    EXPECT_EQ(Mask(critic, obs.k), Mask(policy, obs.k));
    const int zero_source = view == nullptr ? 0 : view->source_nodes()[0];
    saw_other_zero = saw_other_zero || episode.observation().node_coords()[zero_source] != start;
    int target = -1;
    ASSERT_TRUE(planner.Plan(episode.belief(), episode.observation(), &target).ok());
    sim::StepResult result;
    ASSERT_TRUE(episode.Step(target, &result).ok());
  }
  EXPECT_TRUE(saw_unseen) << "the truth has viewpoints the robot has not reached";
  // A key-node view's node 0 leaves the start once the robot is far from it.
  EXPECT_EQ(saw_other_zero, view != nullptr);
}

TEST(GroundTruthGraphTest, MatchesThePublishedObservation) {
  CheckAlongAnEpisode(ObservationConfig{}, 640, 480, 40);
}

// On a 4x floor, where the robot leaves the start's window.
TEST(GroundTruthGraphTest, MatchesTheScaleFreeKeyNodeView) {
  CheckAlongAnEpisode(sim::ScaleFreeObservation(), 1280, 960, 150);
}

}  // namespace
}  // namespace ariadne::trainer
