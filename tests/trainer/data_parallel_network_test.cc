#include "trainer/data_parallel_network.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "tests/test_graph.h"
#include "trainer/parameters.h"

namespace ariadne::trainer {
namespace {

using ariadne::testing::Graph;
using ariadne::testing::RandomGraph;

NetworkConfig SmallConfig() {
  NetworkConfig c;
  c.embedding_dim = 32;
  c.heads = 2;
  c.encoder_layers = 2;
  c.decoder_layers = 1;
  c.feed_forward_dim = 48;
  c.k = 8;
  return c;
}

std::vector<Graph> Graphs(int k, std::mt19937_64& rng) {
  std::vector<Graph> graphs;
  for (const int n : {12, 3, 30, 7, 19, 2, 25}) graphs.push_back(RandomGraph(n, k, n / 2, rng));
  return graphs;
}

GraphBatch Batch(const std::vector<Graph>& graphs, int k) {
  GraphBatch batch;
  batch.Clear(4, k);
  for (const Graph& g : graphs) batch.Add(g.input());
  return batch;
}

TEST(SplitTest, PartsHoldEveryGraphInOrderWithTheirOwnNodeIndices) {
  std::mt19937_64 rng(3);
  const std::vector<Graph> graphs = Graphs(8, rng);
  const GraphBatch batch = Batch(graphs, 8);
  SplitBatch split;
  for (const int parts : {1, 2, 3, 7, 20}) {
    Split(batch, parts, &split);
    ASSERT_EQ(split.part_count(), std::min(parts, int(graphs.size()))) << parts;
    ASSERT_EQ(split.graphs(), int(graphs.size()));
    for (int p = 0; p < split.part_count(); ++p) {
      const GraphBatch& part = split.parts[p];
      ASSERT_EQ(part.graphs(), split.first_graph[p + 1] - split.first_graph[p]) << parts;
      ASSERT_GT(part.graphs(), 0) << parts << " " << p;
      // Each part is the batch its graphs would make alone.
      std::vector<Graph> own(graphs.begin() + split.first_graph[p],
                             graphs.begin() + split.first_graph[p + 1]);
      const GraphBatch alone = Batch(own, 8);
      EXPECT_EQ(part.node_offset(), alone.node_offset());
      EXPECT_EQ(part.features(), alone.features());
      EXPECT_EQ(part.neighbors(), alone.neighbors());
      EXPECT_EQ(part.neighbor_counts(), alone.neighbor_counts());
      EXPECT_EQ(part.current(), alone.current());
    }
  }
  // Two parts split the nodes about evenly: no part holds more than half the
  // nodes plus its largest graph.
  Split(batch, 2, &split);
  for (const GraphBatch& part : split.parts) {
    EXPECT_LE(part.total_nodes(), batch.total_nodes() / 2 + 30);
  }
}

// The network over two threads' parts gives the whole batch's outputs,
// mask and gradients.
void CheckAgainstWholeBatch(NetworkRole role) {
  const NetworkConfig config = SmallConfig();
  std::mt19937_64 rng(5);
  const std::vector<Graph> graphs = Graphs(config.k, rng);
  const GraphBatch batch = Batch(graphs, config.k);
  const std::vector<float> params = InitParameters(config, role, 7);
  const size_t outputs = size_t(batch.graphs()) * config.k;
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> d_out(outputs);
  for (float& v : d_out) v = u(rng);

  TrainableNetwork<float> whole(config, role);
  std::vector<float> expected(outputs), expected_grad(params.size(), 0.0f);
  whole.Forward(params, batch, expected);
  whole.Backward(params, batch, d_out, expected_grad);

  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  DataParallelNetwork parallel(config, role);
  SplitBatch split;
  Split(batch, 2, &split);
  ASSERT_EQ(split.part_count(), 2);
  std::vector<float> out(outputs), grad(params.size(), 0.0f);
  parallel.Forward(params, split, out);
  parallel.Backward(params, split, d_out, grad);
  omp_set_num_threads(threads);

  EXPECT_EQ(parallel.mask(), whole.mask());
  EXPECT_NEAR(parallel.forward_flops(), whole.forward_flops(), 1e-6 * whole.forward_flops());
  for (size_t i = 0; i < outputs; ++i) EXPECT_NEAR(out[i], expected[i], 1e-5) << i;
  float scale = 0.0f;
  for (const float g : expected_grad) scale = std::max(scale, std::abs(g));
  ASSERT_GT(scale, 0.0f);
  double worst = 0.0;
  for (size_t i = 0; i < grad.size(); ++i) {
    worst = std::max(worst, double(std::abs(grad[i] - expected_grad[i])));
  }
  EXPECT_LT(worst, 1e-5 * scale);
}

TEST(DataParallelNetworkTest, PolicyOnTwoThreadsMatchesTheWholeBatch) {
  CheckAgainstWholeBatch(NetworkRole::kPolicy);
}

TEST(DataParallelNetworkTest, CriticOnTwoThreadsMatchesTheWholeBatch) {
  CheckAgainstWholeBatch(NetworkRole::kCritic);
}

}  // namespace
}  // namespace ariadne::trainer
