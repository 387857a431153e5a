// Graphs the network tests own (the runtime's and the trainer's), and random ones.
#ifndef ARIADNE_TESTS_TEST_GRAPH_H_
#define ARIADNE_TESTS_TEST_GRAPH_H_

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "ariadne/planning/attention_network.h"

namespace ariadne::testing {

// A graph the tests own: features and k-strided neighbour lists.
struct Graph {
  int n = 0;
  int k = 0;
  std::vector<float> features;
  std::vector<int32_t> neighbors;
  std::vector<uint8_t> counts;
  int current = 0;
  planning::GraphInput input() const {
    return {n, features.data(), neighbors.data(), counts.data(), k, current};
  }
};

// n nodes with `features` random features each; each lists itself, then
// distinct random nodes (node 0 among them sometimes, to exercise the
// published mask).
inline Graph RandomGraph(int n, int k, int current, std::mt19937_64& rng, int features = 4) {
  Graph g;
  g.n = n;
  g.k = k;
  g.current = current;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < n * features; ++i) g.features.push_back(u(rng));
  g.neighbors.assign(size_t(n) * k, 0);
  for (int i = 0; i < n; ++i) {
    std::vector<int> others;
    for (int j = 0; j < n; ++j) {
      if (j != i) others.push_back(j);
    }
    std::shuffle(others.begin(), others.end(), rng);
    const int count = std::min<int>(1 + int(rng() % k), n);
    g.neighbors[size_t(i) * k] = i;
    for (int j = 1; j < count; ++j) g.neighbors[size_t(i) * k + j] = others[j - 1];
    g.counts.push_back(uint8_t(count));
  }
  g.counts[current] = uint8_t(std::min(k, n));  // The robot has choices.
  return g;
}

// A case of ../shared/fixtures/reference/network_cases.json as a graph with
// `k` neighbours a node: its node inputs, neighbour lists and current node.
inline Graph FixtureCaseGraph(const nlohmann::json& c, int k) {
  Graph g;
  g.k = k;
  g.n = c["n_nodes"];
  g.current = c["current_index"];
  for (const auto& row : c["node_inputs"]) {
    for (const auto& v : row) g.features.push_back(v.get<float>());
  }
  g.neighbors.assign(size_t(g.n) * g.k, 0);
  for (int i = 0; i < g.n; ++i) {
    const auto& list = c["node_neighbors"][i];
    for (size_t j = 0; j < list.size(); ++j) g.neighbors[size_t(i) * g.k + j] = list[j];
    g.counts.push_back(uint8_t(list.size()));
  }
  return g;
}

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_TEST_GRAPH_H_
