// A seeded generator of dungeon maps in the DungeonMaps style: rooms joined by
// corridors on a 640 x 480 grid, or on a floor of any size with the level's
// rooms once per 640 x 480 of area, so the project has unlimited maps of its
// own. The same seed, level and size always give the same map.
#ifndef ARIADNE_SIM_MAP_GENERATOR_H_
#define ARIADNE_SIM_MAP_GENERATOR_H_

#include <cstdint>
#include <string>

#include "ariadne/sim/ground_truth.h"

namespace ariadne::sim {

enum class MapLevel : uint8_t {
  kEasy = 0,     // One room.
  kMedium = 1,   // A few rooms, straight or L-shaped corridors.
  kComplex = 2,  // Many rooms, winding corridors.
};

// Parses "easy", "medium" or "complex"; false for anything else.
bool ParseMapLevel(const std::string& text, MapLevel* level);
const char* MapLevelName(MapLevel level);

struct MapGeneratorConfig {
  int width = 640;
  int height = 480;
  MapLevel level = MapLevel::kMedium;
  uint64_t seed = 1;
};

// For sizes of at least 64 x 64 the start lies in free space with room for
// the 16 x 16 start square around it; smaller sizes give an empty map (width 0).
GroundTruth GenerateDungeonMap(const MapGeneratorConfig& config);

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_MAP_GENERATOR_H_
