// The runtime must not touch the heap after Init(): this binary replaces the
// global operator new and counts every call made between Init() and the end
// of whole episodes.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "ariadne/nearest_frontier_planner.h"
#include "ariadne/observation_builder.h"
#include "ariadne/sim/lidar.h"
#include "ariadne/sim/map_generator.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) { return operator new(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace ariadne {
namespace {

TEST(AllocationTest, ObservationAndPlannerAllocateNothingAfterInit) {
  // The ground truth, belief and lidar are the simulator's, set up first.
  const sim::GroundTruth truth = sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 4});
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  const GridView view{belief.data(), truth.width, truth.height, truth.width};
  ObservationBuilder builder;
  NearestFrontierPlanner planner;
  const ObservationConfig config;
  ASSERT_TRUE(builder.Init(config).ok());
  ASSERT_TRUE(planner.Init(config.max_nodes, config.k).ok());
  std::vector<float> features(size_t(config.max_nodes) * kNodeFeatureDim);

  const long before = g_allocations.load();
  for (int episode = 0; episode < 2; ++episode) {
    std::fill(belief.begin(), belief.end(), kCellUnknown);
    sim::ApplyLidarScan(truth, truth.start, sim::LidarConfig{}, belief.data());
    ASSERT_TRUE(builder.Reset(view, truth.start).ok());
    for (int step = 0; step < 128; ++step) {
      int next = -1;
      if (!planner.Plan(builder, &next).ok()) break;
      const Point p = builder.node_coords()[next];
      const sim::ScanResult scan = sim::ApplyLidarScan(truth, p, sim::LidarConfig{}, belief.data());
      ASSERT_TRUE(builder.Step(view, p, scan.changed).ok());
      ASSERT_TRUE(builder.FillNodeFeatures(features).ok());
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(AllocationTest, CounterSeesAllocations) {
  // Guards the test above against a counter that never counts.
  const long before = g_allocations.load();
  auto* p = new std::vector<int>(10);
  delete p;
  EXPECT_GE(g_allocations.load() - before, 2);
}

}  // namespace
}  // namespace ariadne
