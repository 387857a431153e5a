// The runtime must not touch the heap after Init(): this binary replaces the
// global operator new and interposes malloc, calloc, realloc and the aligned
// allocators (glibc lets a program define them; the originals stay reachable
// as __libc_*), and counts every call made between Init() and the end of
// whole episodes.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <initializer_list>
#include <new>
#include <vector>

#include "ariadne/ariadne.h"
#include "ariadne/baselines/nbvp_planner.h"
#include "ariadne/baselines/nearest_frontier_planner.h"
#include "ariadne/baselines/tare_local_planner.h"
#include "ariadne/baselines/tare_planner.h"
#include "ariadne/baselines/utility_planner.h"
#include "ariadne/graph_planner.h"
#include "ariadne/observation_builder.h"
#include "ariadne/planner.h"
#include "ariadne/sim/episode.h"
#include "ariadne/sim/lidar.h"
#include "ariadne/sim/map_generator.h"
#include "model_io/model_writer.h"
#include "tests/emulation.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

void* malloc(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, size_t alignment, size_t size) {
  *out = memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}  // extern "C"

// operator new goes through the counted malloc above.
void* operator new(size_t size) {
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) { return operator new(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept {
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

TEST(AllocationTest, ObservationAndGraphPlannersAllocateNothingAfterInit) {
  // The ground truth, belief and lidar are the simulator's, set up first.
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 4});
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  const GridView view{belief.data(), truth.width, truth.height, truth.width};
  ObservationBuilder builder;
  const ObservationConfig config;
  ASSERT_TRUE(builder.Init(config).ok());
  baselines::NearestFrontierPlanner nearest;
  baselines::UtilityPlanner utility(10.0, "utility10");
  baselines::TareLocalPlanner tare;
  // TARE's hierarchy with a horizon small enough for its global layer to plan.
  baselines::TarePlanner hierarchy;
  baselines::TareConfig small_horizon;
  small_horizon.horizon_cells = 100;
  ASSERT_TRUE(nearest.Init(config.max_nodes, config.k).ok());
  ASSERT_TRUE(utility.Init(config.max_nodes, config.k).ok());
  ASSERT_TRUE(tare.Init(config.max_nodes, config.k, /*seed=*/1).ok());
  ASSERT_TRUE(hierarchy.Init(config.max_nodes, config.k, /*seed=*/1, small_horizon).ok());
  std::vector<float> features(size_t(config.max_nodes) * kNodeFeatureDim);

  for (GraphPlanner* planner :
       std::initializer_list<GraphPlanner*>{&nearest, &utility, &tare, &hierarchy}) {
    const long before = g_allocations.load();
    int steps = 0;
    for (int episode = 0; episode < 2; ++episode) {
      std::fill(belief.begin(), belief.end(), kCellUnknown);
      sim::ApplyLidarScan(truth, truth.start, sim::LidarConfig{}, belief.data());
      ASSERT_TRUE(builder.Reset(view, truth.start).ok());
      planner->Reset();
      for (int step = 0; step < 128; ++step, ++steps) {
        int next = -1;
        if (!planner->Plan(view, builder, &next).ok()) break;
        const Point p = builder.node_coords()[next];
        const sim::ScanResult scan =
            sim::ApplyLidarScan(truth, p, sim::LidarConfig{}, belief.data());
        ASSERT_TRUE(builder.Step(view, p, scan.changed).ok());
        ASSERT_TRUE(builder.FillNodeFeatures(features).ok());
      }
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << planner->name();
    EXPECT_GT(steps, 40) << planner->name();
  }
}

// A model file of the published sizes with initialised policy weights.
void BuildInitModel(std::vector<uint8_t>* bytes) {
  std::string error;
  const NetworkConfig network;
  ASSERT_TRUE(model_io::BuildModelFile(network, ObservationConfig{}, 80,
                                       model_io::InitTensors(network, NetworkRole::kPolicy, 2), {},
                                       model_io::Provenance{}, bytes, &error))
      << error;
}

// The medium map's graphs (hundreds of nodes) and two whole episodes; under
// emulation one episode on an easy map.
// Whole episodes with `planner` (initialised) on a ROS grid read in place:
// nothing allocated from the first Reset() to the last Plan().
void ExpectWholeEpisodesAllocateNothing(Planner& planner) {
  const int episodes = testing::kEmulated ? 1 : 2;
  const sim::GroundTruth truth = sim::GenerateDungeonMap(
      {.level = testing::kEmulated ? sim::MapLevel::kEasy : sim::MapLevel::kMedium, .seed = 9});
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  // A robot's ROS grid: -1 unknown, 0 free, 100 occupied, read in place.
  const GridView view{belief.data(), truth.width, truth.height, truth.width,
                      CellEncoding::kRosOccupancy, 65};
  std::vector<uint8_t> published(truth.cells.size());
  auto to_ros = [&] {
    for (size_t i = 0; i < published.size(); ++i) {
      belief[i] = published[i] == kCellFree      ? 0
                  : published[i] == kCellUnknown ? uint8_t(int8_t(-1))
                                                 : 100;
    }
  };
  const long before = g_allocations.load();
  int steps = 0;
  int done = 0;
  for (int episode = 0; episode < episodes; ++episode) {
    std::fill(published.begin(), published.end(), kCellUnknown);
    sim::ApplyLidarScan(truth, truth.start, sim::LidarConfig{}, published.data());
    to_ros();
    ASSERT_TRUE(planner.Reset(view, truth.start).ok());
    for (int step = 0; step < 128; ++step, ++steps) {
      PlanResult plan;
      ASSERT_TRUE(planner.Plan(&plan).ok());
      if (plan.done()) {  // The map is explored: the done report ends the episode.
        ++done;
        break;
      }
      const sim::ScanResult scan =
          sim::ApplyLidarScan(truth, plan.target, sim::LidarConfig{}, published.data());
      to_ros();
      ASSERT_TRUE(planner.Update(view, plan.target, scan.changed).ok());
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // Every episode ends by the done report, which the count covers too.
  EXPECT_EQ(done, episodes);
  EXPECT_GT(steps, 10 * episodes);
}

TEST(AllocationTest, PlannerAllocatesNothingAfterInitOverWholeEpisodes) {
  std::vector<uint8_t> bytes;
  ASSERT_NO_FATAL_FAILURE(BuildInitModel(&bytes));
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  Planner planner;
  ASSERT_TRUE(planner.Init(model, PlannerConfig{.max_nodes = 901, .greedy = false}).ok());
  ExpectWholeEpisodesAllocateNothing(planner);
}

// The scale-free model at a capacity of four times its window, on such a
// floor: the key-node view included, nothing allocated after Init().
TEST(AllocationTest, ScaleFreePlannerOnALargerFloorAllocatesNothingAfterInit) {
  std::string error;
  NetworkConfig network;
  network.embedding_dim = 16;
  network.heads = 2;
  network.encoder_layers = 1;
  network.feed_forward_dim = 32;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(model_io::BuildModelFile(network, sim::ScaleFreeObservation(), 80,
                                       model_io::InitTensors(network, NetworkRole::kPolicy, 2), {},
                                       model_io::Provenance{}, &bytes, &error))
      << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  Planner planner;
  ASSERT_TRUE(planner.Init(model, {.map_width = 1280, .map_height = 960}).ok());
  const sim::GroundTruth truth = sim::GenerateDungeonMap({1280, 960, sim::MapLevel::kComplex, 8});
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  const GridView view{belief.data(), truth.width, truth.height, truth.width};
  sim::ApplyLidarScan(truth, truth.start, sim::LidarConfig{}, belief.data());
  const long before = g_allocations.load();
  ASSERT_TRUE(planner.Reset(view, truth.start).ok());
  int steps = 0;
  for (; steps < (testing::kEmulated ? 20 : 120); ++steps) {
    PlanResult plan;
    ASSERT_TRUE(planner.Plan(&plan).ok());
    if (plan.done()) break;
    const sim::ScanResult scan =
        sim::ApplyLidarScan(truth, plan.target, sim::LidarConfig{}, belief.data());
    ASSERT_TRUE(planner.Update(view, plan.target, scan.changed).ok());
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(steps, 10);
}

TEST(AllocationTest, PlannerOverAClassicalPlannerAllocatesNothingAfterInit) {
  const ObservationConfig observation;
  baselines::TareLocalPlanner tare;
  ASSERT_TRUE(tare.Init(observation.max_nodes, observation.k, /*seed=*/1).ok());
  Planner planner;
  ASSERT_TRUE(planner.Init(tare, observation, {}).ok());
  ExpectWholeEpisodesAllocateNothing(planner);
}

TEST(AllocationTest, CApiAllocatesNothingFromArenaSizeToDestroy) {
  const sim::GroundTruth truth = sim::GenerateDungeonMap(
      {.level = testing::kEmulated ? sim::MapLevel::kEasy : sim::MapLevel::kMedium, .seed = 9});
  std::vector<uint8_t> bytes;
  ASSERT_NO_FATAL_FAILURE(BuildInitModel(&bytes));
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  const ariadne_grid grid{belief.data(),           truth.width, truth.height, truth.width,
                          ARIADNE_CELLS_PUBLISHED, 65,          belief.size()};
  // Bigger than needed: its size is only known once counting has begun.
  std::vector<std::byte> arena(16 << 20);
  const ariadne_config config = ariadne_default_config();

  const long before = g_allocations.load();
  size_t need = 0;
  ASSERT_EQ(ariadne_planner_arena_size(bytes.data(), bytes.size(), &config, &need, nullptr),
            ARIADNE_OK);
  ASSERT_LE(need, arena.size());
  ariadne_planner* planner = nullptr;
  ASSERT_EQ(ariadne_planner_create(bytes.data(), bytes.size(), &config, arena.data(), need,
                                   &planner, nullptr),
            ARIADNE_OK);
  sim::ApplyLidarScan(truth, truth.start, sim::LidarConfig{}, belief.data());
  ASSERT_EQ(ariadne_planner_reset(planner, &grid, {truth.start.x, truth.start.y}), ARIADNE_OK);
  int steps = 0;
  bool done = false;
  for (; steps < 64; ++steps) {
    ariadne_plan plan;
    ASSERT_EQ(ariadne_planner_plan(planner, &plan), ARIADNE_OK);
    if ((done = plan.done != 0)) break;  // Explored (after 54 moves on the medium map).
    const Point target{plan.target.x, plan.target.y};
    const Window changed =
        sim::ApplyLidarScan(truth, target, sim::LidarConfig{}, belief.data()).changed;
    ASSERT_EQ(ariadne_planner_update(planner, &grid, plan.target,
                                     {changed.x0, changed.y0, changed.x1, changed.y1}),
              ARIADNE_OK);
  }
  ASSERT_EQ(ariadne_planner_destroy(planner), ARIADNE_OK);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(done);
  EXPECT_GT(steps, 10);
}

TEST(AllocationTest, NbvpPlannerAllocatesNothingAfterInit) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 6});
  std::vector<uint8_t> belief(truth.cells.size(), kCellUnknown);
  const GridView view{belief.data(), truth.width, truth.height, truth.width};
  ObservationBuilder builder;
  baselines::NbvpPlanner planner;
  const ObservationConfig config;
  ASSERT_TRUE(builder.Init(config).ok());
  ASSERT_TRUE(planner.Init(config.max_nodes, 3).ok());

  const long before = g_allocations.load();
  int steps = 0;
  for (int episode = 0; episode < 2; ++episode) {
    std::fill(belief.begin(), belief.end(), kCellUnknown);
    sim::ApplyLidarScan(truth, truth.start, sim::LidarConfig{}, belief.data());
    ASSERT_TRUE(builder.Reset(view, truth.start).ok());
    planner.Reset();
    for (int step = 0; step < 128; ++step, ++steps) {
      int next = -1;
      if (!planner.Plan(view, builder, &next).ok()) break;
      const Point p = builder.node_coords()[next];
      const sim::ScanResult scan = sim::ApplyLidarScan(truth, p, sim::LidarConfig{}, belief.data());
      ASSERT_TRUE(builder.Step(view, p, scan.changed).ok());
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(steps, 20);
}

// graph_planner.h's contract: given a caller's arena, Init() takes nothing
// else (the builder's and the baselines' alike).
TEST(AllocationTest, InitInACallersArenaAllocatesNothing) {
  const ObservationConfig config;
  const int n = config.max_nodes, k = config.k;
  const size_t sizes[] = {ObservationBuilder::RequiredArenaBytes(config),
                          baselines::NearestFrontierPlanner::RequiredArenaBytes(n, k),
                          baselines::UtilityPlanner::RequiredArenaBytes(n, k),
                          baselines::NbvpPlanner::RequiredArenaBytes(n),
                          baselines::TareLocalPlanner::RequiredArenaBytes(n, k)};
  std::vector<std::vector<std::byte>> arenas;
  for (const size_t bytes : sizes) arenas.emplace_back(bytes);
  ObservationBuilder builder;
  baselines::NearestFrontierPlanner nearest;
  baselines::UtilityPlanner utility(10.0, "utility10");
  baselines::NbvpPlanner nbvp;
  baselines::TareLocalPlanner tare;

  const long before = g_allocations.load();
  EXPECT_TRUE(builder.Init(config, arenas[0]).ok());
  EXPECT_TRUE(nearest.Init(n, k, arenas[1]).ok());
  EXPECT_TRUE(utility.Init(n, k, arenas[2]).ok());
  EXPECT_TRUE(nbvp.Init(n, /*seed=*/1, {}, arenas[3]).ok());
  EXPECT_TRUE(tare.Init(n, k, /*seed=*/1, {}, arenas[4]).ok());
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(AllocationTest, EpisodeCopyBetweenEpisodesResetOnOneMapAllocatesNothing) {
  const sim::GroundTruth truth =
      sim::GenerateDungeonMap({.level = sim::MapLevel::kComplex, .seed = 4});
  const sim::EpisodeConfig config;
  sim::Episode source;
  sim::Episode target;
  ASSERT_TRUE(source.Reset(truth, config).ok());
  ASSERT_TRUE(target.Reset(truth, config).ok());
  baselines::NearestFrontierPlanner nearest;
  ASSERT_TRUE(nearest.Init(config.observation.max_nodes, config.observation.k).ok());
  sim::StepResult result;
  long copied = 0;
  const long before = g_allocations.load();
  for (int step = 0; step < 60 && !source.finished(); ++step) {
    int next = -1;
    ASSERT_TRUE(nearest.Plan(source.belief(), source.observation(), &next).ok());
    ASSERT_TRUE(source.Step(next, &result).ok());
    ASSERT_TRUE(target.CopyFrom(source).ok());
    ++copied;
    // The copy goes one step further, so that the next copy also shortens its trajectory.
    const ObservationBuilder& obs = target.observation();
    ASSERT_TRUE(target.Step(obs.neighbors(obs.current_node()).back(), &result).ok());
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(target.steps(), source.steps() + 1);
  EXPECT_GT(copied, 40);
}

TEST(AllocationTest, CounterSeesAllocations) {
  // Guards the test above against a counter that never counts.
  const long before = g_allocations.load();
  auto* p = new std::vector<int>(10);
  delete p;
  void* raw = std::malloc(64);
  std::free(raw);
  EXPECT_GE(g_allocations.load() - before, 3);
}

}  // namespace
}  // namespace ariadne
