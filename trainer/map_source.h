// The maps training episodes run on: the DungeonMaps training folder and maps
// of the seeded generator (sim/map_generator.h), drawn at random. Generated
// maps take seeds from kTrainingSeedBase up, which no evaluation uses.
#ifndef ARIADNE_TRAINER_MAP_SOURCE_H_
#define ARIADNE_TRAINER_MAP_SOURCE_H_

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/map_generator.h"

namespace ariadne::trainer {

inline constexpr uint64_t kTrainingSeedBase = 1'000'000'000ull;

class MapSource {
 public:
  // Loads every .png of `folder` (none when empty), sorted by name, at most
  // `limit` of them when limit > 0; generated maps of `levels` are drawn with
  // probability `generated_fraction` (1 when the folder gives none). False
  // with a message when the folder has no loadable map, or nothing is left
  // to draw from.
  bool Load(const std::string& folder, int limit, std::vector<sim::MapLevel> levels,
            double generated_fraction, std::string* error);

  // A map drawn with `rng`: thread-safe (the loaded maps are read-only).
  std::shared_ptr<const sim::GroundTruth> Draw(std::mt19937_64& rng) const;
  int loaded_count() const { return int(loaded_.size()); }
  const std::vector<std::shared_ptr<const sim::GroundTruth>>& loaded() const { return loaded_; }

 private:
  std::vector<std::shared_ptr<const sim::GroundTruth>> loaded_;
  std::vector<sim::MapLevel> levels_;
  double generated_fraction_ = 0.0;
};

// Loads the .png maps of `folder` sorted by name, the first `limit` when limit > 0.
bool LoadMapFolder(const std::string& folder, int limit,
                   std::vector<std::shared_ptr<const sim::GroundTruth>>* out, std::string* error);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_MAP_SOURCE_H_
