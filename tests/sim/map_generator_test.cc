#include "ariadne/sim/map_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "ariadne/geometry.h"

namespace ariadne::sim {
namespace {

constexpr MapLevel kLevels[] = {MapLevel::kEasy, MapLevel::kMedium, MapLevel::kComplex};
constexpr uint64_t kSeeds = 30;  // Seeds 1..kSeeds per level for the statistical properties.

bool IsFree(const GroundTruth& t, int x, int y) {
  return x >= 0 && y >= 0 && x < t.width && y < t.height && t.at(x, y) == kCellFree;
}

// Labels the 4-connected components of `mask` (width * height, nonzero = in);
// returns how many there are and, in `largest`, the size of the largest.
int CountComponents(const std::vector<uint8_t>& mask, int width, int height,
                    int* largest = nullptr) {
  std::vector<uint8_t> seen(mask.size(), 0);
  int components = 0;
  int biggest = 0;
  std::vector<Point> stack;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = size_t(y) * size_t(width) + size_t(x);
      if (mask[i] == 0 || seen[i] != 0) continue;
      ++components;
      int size = 0;
      seen[i] = 1;
      stack.push_back({x, y});
      while (!stack.empty()) {
        const Point p = stack.back();
        stack.pop_back();
        ++size;
        const Point next[4] = {{p.x - 1, p.y}, {p.x + 1, p.y}, {p.x, p.y - 1}, {p.x, p.y + 1}};
        for (const Point& q : next) {
          if (q.x < 0 || q.y < 0 || q.x >= width || q.y >= height) continue;
          const size_t j = size_t(q.y) * size_t(width) + size_t(q.x);
          if (mask[j] == 0 || seen[j] != 0) continue;
          seen[j] = 1;
          stack.push_back(q);
        }
      }
      biggest = std::max(biggest, size);
    }
  }
  if (largest != nullptr) *largest = biggest;
  return components;
}

std::vector<uint8_t> FreeMask(const GroundTruth& t) {
  std::vector<uint8_t> mask(t.cells.size());
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = t.cells[i] == kCellFree ? 1 : 0;
  return mask;
}

// Rooms, counted as the free components left after an erosion by a 40 x 40
// box: corridors (32 px wide) vanish, rooms (48 px or more) survive.
int CountRooms(const GroundTruth& t) {
  constexpr int kBox = 40;
  const size_t stride = size_t(t.width) + 1;
  // sum[(y * stride) + x]: free cells in [0, x) x [0, y).
  std::vector<int> sum(stride * (size_t(t.height) + 1), 0);
  auto at = [&](int x, int y) -> int& { return sum[size_t(y) * stride + size_t(x)]; };
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      at(x + 1, y + 1) = (t.at(x, y) == kCellFree ? 1 : 0) + at(x + 1, y) + at(x, y + 1) - at(x, y);
    }
  }
  std::vector<uint8_t> eroded(t.cells.size(), 0);
  for (int y = 0; y + kBox <= t.height; ++y) {
    for (int x = 0; x + kBox <= t.width; ++x) {
      const int free = at(x + kBox, y + kBox) - at(x, y + kBox) - at(x + kBox, y) + at(x, y);
      eroded[size_t(y) * size_t(t.width) + size_t(x)] = free == kBox * kBox ? 1 : 0;
    }
  }
  return CountComponents(eroded, t.width, t.height);
}

// The structural promises of the header, for one map.
void ExpectWellFormed(const GroundTruth& t, int width, int height) {
  ASSERT_EQ(t.width, width);
  ASSERT_EQ(t.height, height);
  ASSERT_EQ(t.cells.size(), size_t(width) * size_t(height));
  int free_cells = 0;
  for (uint8_t c : t.cells) {
    ASSERT_TRUE(c == kCellFree || c == kCellOccupied) << int(c);
    free_cells += c == kCellFree ? 1 : 0;
  }
  EXPECT_EQ(t.free_cells, free_cells);
  // At least 2 cells of wall around the map.
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (x < 2 || y < 2 || x >= width - 2 || y >= height - 2) {
        ASSERT_FALSE(IsFree(t, x, y)) << t.name << " free border cell " << x << ", " << y;
      }
    }
  }
  // The 16 x 16 start square, top-left (start.x - 15, start.y - 7), is free.
  for (int y = t.start.y - 7; y < t.start.y + 9; ++y) {
    for (int x = t.start.x - 15; x < t.start.x + 1; ++x) {
      ASSERT_TRUE(IsFree(t, x, y)) << t.name << " start square cell " << x << ", " << y;
    }
  }
  // All free space in one 4-connected piece, so the robot can reach all of it.
  int largest = 0;
  EXPECT_EQ(CountComponents(FreeMask(t), width, height, &largest), 1) << t.name;
  EXPECT_EQ(largest, free_cells) << t.name;
}

TEST(MapLevelTest, ParsesAndNamesEachLevel) {
  for (MapLevel level : kLevels) {
    MapLevel parsed = level == MapLevel::kEasy ? MapLevel::kComplex : MapLevel::kEasy;
    ASSERT_TRUE(ParseMapLevel(MapLevelName(level), &parsed)) << MapLevelName(level);
    EXPECT_EQ(parsed, level);
  }
  EXPECT_STREQ(MapLevelName(MapLevel::kEasy), "easy");
  EXPECT_STREQ(MapLevelName(MapLevel::kMedium), "medium");
  EXPECT_STREQ(MapLevelName(MapLevel::kComplex), "complex");
}

TEST(MapLevelTest, RejectsOtherText) {
  MapLevel level = MapLevel::kMedium;
  for (const char* text : {"", "hard", "Easy", "easy ", "1"}) {
    EXPECT_FALSE(ParseMapLevel(text, &level)) << '"' << text << '"';
  }
  EXPECT_EQ(level, MapLevel::kMedium);
}

TEST(MapGeneratorTest, SameSeedGivesSameMap) {
  for (MapLevel level : kLevels) {
    const GroundTruth a = GenerateDungeonMap({640, 480, level, 7});
    const GroundTruth b = GenerateDungeonMap({640, 480, level, 7});
    EXPECT_EQ(a.cells, b.cells) << MapLevelName(level);
    EXPECT_EQ(a.start, b.start) << MapLevelName(level);
    EXPECT_EQ(a.name, b.name);
  }
}

TEST(MapGeneratorTest, OtherSeedOrLevelGivesOtherMap) {
  for (MapLevel level : kLevels) {
    const GroundTruth a = GenerateDungeonMap({640, 480, level, 1});
    for (uint64_t seed = 2; seed <= 5; ++seed) {
      EXPECT_NE(a.cells, GenerateDungeonMap({640, 480, level, seed}).cells)
          << MapLevelName(level) << " seed " << seed;
    }
  }
  EXPECT_NE(GenerateDungeonMap({640, 480, MapLevel::kEasy, 3}).cells,
            GenerateDungeonMap({640, 480, MapLevel::kComplex, 3}).cells);
}

// The maps depend only on the mt19937_64 sequence and integer arithmetic, so
// these values hold with every standard library. They change only when the
// generator itself changes; update them deliberately then.
TEST(MapGeneratorTest, MapsAreStableAcrossBuilds) {
  struct Golden {
    MapLevel level;
    uint64_t seed;
    int free_cells;
    Point start;
    uint64_t hash;
  };
  const Golden goldens[] = {
      {MapLevel::kEasy, 1, 20480, {271, 71}, 17892648084572017539ull},
      {MapLevel::kMedium, 1, 58880, {207, 359}, 7249525287871059843ull},
      {MapLevel::kComplex, 1, 66304, {191, 71}, 5352470932313526659ull},
  };
  for (const Golden& g : goldens) {
    const GroundTruth t = GenerateDungeonMap({640, 480, g.level, g.seed});
    uint64_t hash = 1469598103934665603ull;  // FNV-1a over the cells.
    for (uint8_t c : t.cells) hash = (hash ^ c) * 1099511628211ull;
    EXPECT_EQ(t.free_cells, g.free_cells) << t.name;
    EXPECT_EQ(t.start, g.start) << t.name << ": " << t.start.x << ", " << t.start.y;
    EXPECT_EQ(hash, g.hash) << t.name;
  }
}

TEST(MapGeneratorTest, NamesTheMap) {
  EXPECT_EQ(GenerateDungeonMap({640, 480, MapLevel::kMedium, 7}).name, "generated-medium-seed-7");
  EXPECT_EQ(GenerateDungeonMap({320, 240, MapLevel::kEasy, 2}).name,
            "generated-easy-seed-2-320x240");
}

TEST(MapGeneratorTest, EveryLevelIsWellFormed) {
  for (MapLevel level : kLevels) {
    for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
      const GroundTruth t = GenerateDungeonMap({640, 480, level, seed});
      SCOPED_TRACE(t.name);
      ExpectWellFormed(t, 640, 480);
      // The real maps hold 40k to 108k free cells; the levels spread a little wider.
      EXPECT_GE(t.free_cells, 20000);
      EXPECT_LE(t.free_cells, 130000);
    }
  }
}

TEST(MapGeneratorTest, OtherSizesAreWellFormed) {
  struct Size {
    int width;
    int height;
  };
  for (const Size size : {Size{64, 64}, Size{100, 70}, Size{200, 640}, Size{1000, 300}}) {
    for (MapLevel level : kLevels) {
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        const GroundTruth t = GenerateDungeonMap({size.width, size.height, level, seed});
        SCOPED_TRACE(t.name);
        ExpectWellFormed(t, size.width, size.height);
      }
    }
  }
}

// A floor of four times the area holds four times the level's rooms, and
// the published size is the published generator's.
TEST(MapGeneratorTest, ALargerFloorHoldsMoreRooms) {
  double published = 0.0, large = 0.0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    published += CountRooms(GenerateDungeonMap({640, 480, MapLevel::kMedium, seed})) / 10.0;
    const GroundTruth t = GenerateDungeonMap({1280, 960, MapLevel::kMedium, seed});
    SCOPED_TRACE(t.name);
    ExpectWellFormed(t, 1280, 960);
    large += CountRooms(t) / 10.0;
  }
  EXPECT_GE(large, 2.5 * published);
}

TEST(MapGeneratorTest, TooSmallGivesEmptyMap) {
  const GroundTruth t = GenerateDungeonMap({63, 480, MapLevel::kEasy, 1});
  EXPECT_EQ(t.width, 0);
  EXPECT_EQ(t.height, 0);
  EXPECT_TRUE(t.cells.empty());
}

TEST(MapGeneratorTest, LevelsDifferInRoomCount) {
  double rooms[3] = {0, 0, 0};
  for (MapLevel level : kLevels) {
    for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
      const GroundTruth t = GenerateDungeonMap({640, 480, level, seed});
      const int count = CountRooms(t);
      if (level == MapLevel::kEasy) {
        EXPECT_EQ(count, 1) << t.name;
      } else {
        EXPECT_GE(count, 2) << t.name;
      }
      rooms[int(level)] += count / double(kSeeds);
    }
  }
  EXPECT_GE(rooms[int(MapLevel::kMedium)], 2.0);
  EXPECT_LE(rooms[int(MapLevel::kMedium)], 4.5);
  EXPECT_GE(rooms[int(MapLevel::kComplex)], rooms[int(MapLevel::kMedium)] + 1.5);
}

}  // namespace
}  // namespace ariadne::sim
