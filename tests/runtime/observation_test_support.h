// Compares two observations accessor by accessor, for the tests of copies
// (ObservationBuilder::CopyFrom, Episode::CopyFrom).
#ifndef ARIADNE_TESTS_RUNTIME_OBSERVATION_TEST_SUPPORT_H_
#define ARIADNE_TESTS_RUNTIME_OBSERVATION_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "ariadne/observation_builder.h"

namespace ariadne::testing {

// Success when every accessor of `a` and `b` gives the same values: nodes,
// current node, coordinates, utilities, guideposts, neighbour lists, frontiers,
// frontiers removed, observed frontiers and node features; else the first
// difference.
inline ::testing::AssertionResult SameObservation(const ObservationBuilder& a,
                                                  const ObservationBuilder& b) {
  const auto differ = [](const char* what, int node = -1) {
    auto failure = ::testing::AssertionFailure() << what << " differ";
    if (node >= 0) failure << " at node " << node;
    return failure;
  };
  if (a.node_count() != b.node_count()) {
    return ::testing::AssertionFailure()
           << "node counts differ: " << a.node_count() << " vs " << b.node_count();
  }
  if (a.current_node() != b.current_node()) return differ("current nodes");
  if (!std::ranges::equal(a.node_coords(), b.node_coords())) return differ("node coords");
  if (!std::ranges::equal(a.utilities(), b.utilities())) return differ("utilities");
  if (!std::ranges::equal(a.guidepost(), b.guidepost())) return differ("guideposts");
  if (!std::ranges::equal(a.frontiers(), b.frontiers())) return differ("frontiers");
  if (a.frontiers_removed() != b.frontiers_removed()) return differ("frontiers removed");
  std::vector<int32_t> list_a(a.max_observed_frontiers());
  std::vector<int32_t> list_b(b.max_observed_frontiers());
  for (int i = 0; i < a.node_count(); ++i) {
    if (!std::ranges::equal(a.neighbors(i), b.neighbors(i))) return differ("neighbours", i);
    const int na = a.ObservedFrontiers(i, list_a);
    const int nb = b.ObservedFrontiers(i, list_b);
    if (na != nb || !std::equal(list_a.begin(), list_a.begin() + std::min(na, int(list_a.size())),
                                list_b.begin())) {
      return differ("observed frontiers", i);
    }
  }
  std::vector<float> fa(size_t(a.node_count()) * kNodeFeatureDim);
  std::vector<float> fb(fa.size());
  if (!a.FillNodeFeatures(fa).ok() || !b.FillNodeFeatures(fb).ok() || fa != fb) {
    return differ("node features");
  }
  return ::testing::AssertionSuccess();
}

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_RUNTIME_OBSERVATION_TEST_SUPPORT_H_
