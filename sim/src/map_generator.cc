// Dungeon maps in the style of the DungeonMaps set (Chen et al., AIAA SciTech
// 2019), after measuring its 600 maps in ../shared/maps: every wall lies on a
// 16 px lattice, the narrowest free passage is 32 px (two lattice blocks),
// rooms are mostly 64 to 128 px wide, and free space keeps 32 px from the
// border. The generator works on that lattice of 16 x 16 blocks: it carves
// rooms and 2-block corridors out of solid wall, then maps blocks to cells.
//
// 32 px corridors also matter to the planner: the viewpoint lattice is spaced
// about 22 x 16.5 px (../shared/docs/reference-setting.md, "Viewpoint graph"), so every 2 x 2
// block of free space holds a candidate viewpoint and no corridor is a gap in
// the graph.
//
// Only the mt19937_64 sequence (fixed by the standard) and integer arithmetic
// decide the map, so a seed gives the same map with every standard library.
#include "ariadne/sim/map_generator.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace ariadne::sim {
namespace {

constexpr int kBlock = 16;     // Pixels per lattice block.
constexpr int kCorridor = 2;   // Corridor width, in blocks.
constexpr int kMaxMargin = 2;  // Blocks of wall kept around the map, as in the real maps.
constexpr int kRoomGap = 2;    // Blocks of wall between two rooms before corridors.
constexpr int kPlacementTries = 200;
constexpr int kMinSide = 64;  // Smallest map side: a margin, a corridor, a margin.
// The start square's top-left is (start.x - 15, start.y - 7)
// (../shared/docs/reference-setting.md, "Maps").
constexpr int kStartDx = 15;
constexpr int kStartDy = 7;

// Uniform in [lo, hi] by rejection sampling; std::uniform_int_distribution
// would make maps depend on the standard library.
int UniformInt(std::mt19937_64& rng, int lo, int hi) {
  const uint64_t span = uint64_t(int64_t(hi) - int64_t(lo)) + 1;
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  const uint64_t limit = max - max % span;  // A multiple of span: no bias below it.
  uint64_t r = rng();
  while (r >= limit) r = rng();
  return lo + int(r % span);
}

bool Chance(std::mt19937_64& rng, int percent) { return UniformInt(rng, 0, 99) < percent; }

// A box of blocks, half-open: [x0, x1) x [y0, y1).
struct Rect {
  int x0 = 0;
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

// Rooms at least `gap` blocks apart on one axis are separate rooms.
bool Apart(const Rect& a, const Rect& b, int gap) {
  return a.x1 + gap <= b.x0 || b.x1 + gap <= a.x0 || a.y1 + gap <= b.y0 || b.y1 + gap <= a.y0;
}

struct LevelSpec {
  int min_rooms, max_rooms;
  int min_room_width, max_room_width;  // Blocks.
  int min_room_height, max_room_height;
  int max_wings;        // Rectangles grown onto the room (easy: an L, T or cross shape).
  int max_loops;        // Corridors beyond the spanning tree of rooms.
  int winding_percent;  // Chance that a corridor bends twice (Z or U) instead of straight or L.
  int max_spurs;        // Dead-end corridors.
};

// Sizes chosen so that free space is about as large as in the real maps
// (40k to 108k cells). Measured over seeds 1-300: easy 20k-95k cells (mean
// 54k), medium 23k-104k (54k), complex 43k-130k (80k).
constexpr LevelSpec kEasySpec{1, 1, 10, 22, 8, 16, 2, 0, 0, 0};
constexpr LevelSpec kMediumSpec{2, 4, 6, 12, 5, 9, 0, 0, 0, 0};
constexpr LevelSpec kComplexSpec{5, 8, 3, 7, 3, 6, 0, 2, 50, 2};

const LevelSpec& SpecOf(MapLevel level) {
  switch (level) {
    case MapLevel::kEasy:
      return kEasySpec;
    case MapLevel::kMedium:
      return kMediumSpec;
    case MapLevel::kComplex:
      break;
  }
  return kComplexSpec;
}

// The lattice: solid wall, carved free inside the interior (all but the margin).
class BlockMap {
 public:
  BlockMap(int cols, int rows, int margin)
      : cols_(cols),
        rows_(rows),
        interior_{margin, margin, cols - margin, rows - margin},
        free_(size_t(cols) * size_t(rows), 0) {}

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  const Rect& interior() const { return interior_; }
  bool free(int bx, int by) const { return free_[Index(bx, by)] != 0; }
  void set_free(int bx, int by, bool value) { free_[Index(bx, by)] = value ? 1 : 0; }

  void Carve(const Rect& r) {
    for (int by = std::max(r.y0, interior_.y0); by < std::min(r.y1, interior_.y1); ++by) {
      for (int bx = std::max(r.x0, interior_.x0); bx < std::min(r.x1, interior_.x1); ++bx) {
        set_free(bx, by, true);
      }
    }
  }

 private:
  size_t Index(int bx, int by) const { return size_t(by) * size_t(cols_) + size_t(bx); }

  int cols_;
  int rows_;
  Rect interior_;
  std::vector<uint8_t> free_;
};

// Corridor pieces through the top-left blocks of 2 x 2 squares.
void CarveHorizontal(BlockMap& map, int xa, int xb, int y) {
  map.Carve({std::min(xa, xb), y, std::max(xa, xb) + kCorridor, y + kCorridor});
}
void CarveVertical(BlockMap& map, int x, int ya, int yb) {
  map.Carve({x, std::min(ya, yb), x + kCorridor, std::max(ya, yb) + kCorridor});
}

// The top-left block of a random corridor-wide square inside `room`.
Point AnchorIn(std::mt19937_64& rng, const Rect& room) {
  return {UniformInt(rng, room.x0, room.x1 - kCorridor),
          UniformInt(rng, room.y0, room.y1 - kCorridor)};
}

// Joins two rooms: straight when they face each other, else with one bend
// (L), or with two bends (Z, or U when the middle leg passes beside both).
void Connect(std::mt19937_64& rng, const LevelSpec& spec, const Rect& a, const Rect& b,
             BlockMap& map) {
  const bool winding = Chance(rng, spec.winding_percent);
  const Point pa = AnchorIn(rng, a);
  const Point pb = AnchorIn(rng, b);
  const int overlap_x0 = std::max(a.x0, b.x0);
  const int overlap_x1 = std::min(a.x1, b.x1);
  const int overlap_y0 = std::max(a.y0, b.y0);
  const int overlap_y1 = std::min(a.y1, b.y1);
  if (!winding && overlap_x1 - overlap_x0 >= kCorridor) {
    CarveVertical(map, UniformInt(rng, overlap_x0, overlap_x1 - kCorridor), pa.y, pb.y);
    return;
  }
  if (!winding && overlap_y1 - overlap_y0 >= kCorridor) {
    CarveHorizontal(map, pa.x, pb.x, UniformInt(rng, overlap_y0, overlap_y1 - kCorridor));
    return;
  }
  const bool horizontal_first = Chance(rng, 50);
  if (!winding) {
    if (horizontal_first) {
      CarveHorizontal(map, pa.x, pb.x, pa.y);
      CarveVertical(map, pb.x, pa.y, pb.y);
    } else {
      CarveVertical(map, pa.x, pa.y, pb.y);
      CarveHorizontal(map, pa.x, pb.x, pb.y);
    }
    return;
  }
  // The middle leg may stray up to 6 blocks beyond the rooms, within the interior.
  constexpr int kDetour = 6;
  const Rect& in = map.interior();
  if (horizontal_first) {
    const int lo = std::max(in.x0, std::min(pa.x, pb.x) - kDetour);
    const int hi = std::min(in.x1 - kCorridor, std::max(pa.x, pb.x) + kDetour);
    const int mid = UniformInt(rng, lo, hi);
    CarveHorizontal(map, pa.x, mid, pa.y);
    CarveVertical(map, mid, pa.y, pb.y);
    CarveHorizontal(map, mid, pb.x, pb.y);
  } else {
    const int lo = std::max(in.y0, std::min(pa.y, pb.y) - kDetour);
    const int hi = std::min(in.y1 - kCorridor, std::max(pa.y, pb.y) + kDetour);
    const int mid = UniformInt(rng, lo, hi);
    CarveVertical(map, pa.x, pa.y, mid);
    CarveHorizontal(map, pa.x, pb.x, mid);
    CarveVertical(map, pb.x, mid, pb.y);
  }
}

// A rectangle overlapping one side of `room` over at least 3 blocks along it
// and 1 block into it, so that the room stays one room (no 2-block neck).
void CarveWing(std::mt19937_64& rng, const Rect& room, BlockMap& map) {
  constexpr int kMinContact = 3;
  const int side = UniformInt(rng, 0, 3);  // Top, bottom, left, right.
  const int along = UniformInt(rng, 3, 8);
  const int depth = UniformInt(rng, 3, 8);
  const int inside = UniformInt(rng, 1, depth - 1);
  if (side < 2) {
    const int x0 = UniformInt(rng, room.x0 - along + kMinContact, room.x1 - kMinContact);
    const int y0 = side == 0 ? room.y0 + inside - depth : room.y1 - inside;
    map.Carve({x0, y0, x0 + along, y0 + depth});
  } else {
    const int y0 = UniformInt(rng, room.y0 - along + kMinContact, room.y1 - kMinContact);
    const int x0 = side == 2 ? room.x0 + inside - depth : room.x1 - inside;
    map.Carve({x0, y0, x0 + depth, y0 + along});
  }
}

// A dead-end corridor leaving `room` in one of the four directions.
void CarveSpur(std::mt19937_64& rng, const Rect& room, BlockMap& map) {
  const Point p = AnchorIn(rng, room);
  const int direction = UniformInt(rng, 0, 3);
  const int length = UniformInt(rng, 4, 10);
  if (direction < 2) {
    CarveHorizontal(map, p.x, direction == 0 ? p.x - length : p.x + length, p.y);
  } else {
    CarveVertical(map, p.x, p.y, direction == 2 ? p.y - length : p.y + length);
  }
}

std::vector<Rect> PlaceRooms(std::mt19937_64& rng, const LevelSpec& spec, const Rect& in) {
  const int count = UniformInt(rng, spec.min_rooms, spec.max_rooms);
  std::vector<Rect> rooms;
  for (int i = 0; i < count; ++i) {
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const int w = std::min(in.width(), UniformInt(rng, spec.min_room_width, spec.max_room_width));
      const int h =
          std::min(in.height(), UniformInt(rng, spec.min_room_height, spec.max_room_height));
      const int x0 = UniformInt(rng, in.x0, in.x1 - w);
      const int y0 = UniformInt(rng, in.y0, in.y1 - h);
      const Rect room{x0, y0, x0 + w, y0 + h};
      if (std::all_of(rooms.begin(), rooms.end(),
                      [&](const Rect& other) { return Apart(room, other, kRoomGap); })) {
        rooms.push_back(room);
        break;
      }
    }
  }
  return rooms;
}

// Walls in every free block not 4-connected to `seed`. Every piece carved
// above already touches room 0 through the tree of corridors; this check
// keeps the promise that all free space is reachable should that change.
void KeepComponentOf(Point seed, BlockMap& map) {
  std::vector<uint8_t> reached(size_t(map.cols()) * size_t(map.rows()), 0);
  std::vector<Point> stack{seed};
  reached[size_t(seed.y) * size_t(map.cols()) + size_t(seed.x)] = 1;
  while (!stack.empty()) {
    const Point p = stack.back();
    stack.pop_back();
    const Point next[4] = {{p.x - 1, p.y}, {p.x + 1, p.y}, {p.x, p.y - 1}, {p.x, p.y + 1}};
    for (const Point& q : next) {
      if (q.x < 0 || q.y < 0 || q.x >= map.cols() || q.y >= map.rows()) continue;
      uint8_t& seen = reached[size_t(q.y) * size_t(map.cols()) + size_t(q.x)];
      if (seen != 0 || !map.free(q.x, q.y)) continue;
      seen = 1;
      stack.push_back(q);
    }
  }
  for (int by = 0; by < map.rows(); ++by) {
    for (int bx = 0; bx < map.cols(); ++bx) {
      if (reached[size_t(by) * size_t(map.cols()) + size_t(bx)] == 0) map.set_free(bx, by, false);
    }
  }
}

// A random free block; the start square is that block.
Point PickStart(std::mt19937_64& rng, const BlockMap& map) {
  int free_blocks = 0;
  for (int by = 0; by < map.rows(); ++by) {
    for (int bx = 0; bx < map.cols(); ++bx) free_blocks += map.free(bx, by) ? 1 : 0;
  }
  int k = UniformInt(rng, 0, free_blocks - 1);
  for (int by = 0; by < map.rows(); ++by) {
    for (int bx = 0; bx < map.cols(); ++bx) {
      if (map.free(bx, by) && k-- == 0) return {bx * kBlock + kStartDx, by * kBlock + kStartDy};
    }
  }
  return {};  // Not reached: free_blocks > 0 because room 0 is never walled in.
}

}  // namespace

bool ParseMapLevel(const std::string& text, MapLevel* level) {
  for (MapLevel candidate : {MapLevel::kEasy, MapLevel::kMedium, MapLevel::kComplex}) {
    if (text == MapLevelName(candidate)) {
      *level = candidate;
      return true;
    }
  }
  return false;
}

const char* MapLevelName(MapLevel level) {
  switch (level) {
    case MapLevel::kEasy:
      return "easy";
    case MapLevel::kMedium:
      return "medium";
    case MapLevel::kComplex:
      return "complex";
  }
  return "unknown";
}

// Sizes below 64 x 64 leave no room for a margin and a corridor: the result
// is then empty (width and height 0).
GroundTruth GenerateDungeonMap(const MapGeneratorConfig& config) {
  GroundTruth truth;
  truth.name = std::string("generated-") + MapLevelName(config.level) + "-seed-" +
               std::to_string(config.seed);
  if (config.width != 640 || config.height != 480) {
    truth.name += "-" + std::to_string(config.width) + "x" + std::to_string(config.height);
  }
  if (config.width < kMinSide || config.height < kMinSide) return truth;

  const int cols = config.width / kBlock;
  const int rows = config.height / kBlock;
  const int margin = std::min(kMaxMargin, (std::min(cols, rows) - kCorridor) / 2);
  BlockMap map(cols, rows, margin);
  // A larger floor holds proportionally more rooms, loops and spurs: the
  // level's counts once per 640 x 480 of area (1 at the published size).
  const int published_blocks = (640 / kBlock) * (480 / kBlock);
  const int per_area = std::max(1, cols * rows / published_blocks);
  LevelSpec spec = SpecOf(config.level);
  spec.min_rooms *= per_area;
  spec.max_rooms *= per_area;
  spec.max_loops *= per_area;
  spec.max_spurs *= per_area;
  std::mt19937_64 rng(config.seed);

  const std::vector<Rect> rooms = PlaceRooms(rng, spec, map.interior());
  for (const Rect& room : rooms) map.Carve(room);
  const Rect& first = rooms.front();  // The first room always fits in the empty interior.
  if (first.width() >= 3 && first.height() >= 3) {
    const int wings = UniformInt(rng, 0, spec.max_wings);
    for (int i = 0; i < wings; ++i) CarveWing(rng, first, map);
  }
  const int n = int(rooms.size());
  for (int i = 1; i < n; ++i) {
    Connect(rng, spec, rooms[size_t(i)], rooms[size_t(UniformInt(rng, 0, i - 1))], map);
  }
  if (n >= 2) {
    const int loops = UniformInt(rng, 0, spec.max_loops);
    for (int i = 0; i < loops; ++i) {
      const int a = UniformInt(rng, 0, n - 1);
      const int b = (a + UniformInt(rng, 1, n - 1)) % n;
      Connect(rng, spec, rooms[size_t(a)], rooms[size_t(b)], map);
    }
  }
  const int spurs = UniformInt(rng, 0, spec.max_spurs);
  for (int i = 0; i < spurs; ++i) {
    CarveSpur(rng, rooms[size_t(UniformInt(rng, 0, n - 1))], map);
  }
  KeepComponentOf({first.x0, first.y0}, map);

  truth.width = config.width;
  truth.height = config.height;
  truth.start = PickStart(rng, map);
  truth.cells.assign(size_t(config.width) * size_t(config.height), kCellOccupied);
  for (int y = 0; y < rows * kBlock; ++y) {
    for (int x = 0; x < cols * kBlock; ++x) {
      if (map.free(x / kBlock, y / kBlock)) {
        truth.cells[size_t(y) * size_t(config.width) + size_t(x)] = kCellFree;
        ++truth.free_cells;
      }
    }
  }
  return truth;
}

}  // namespace ariadne::sim
