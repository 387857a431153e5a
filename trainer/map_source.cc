#include "trainer/map_source.h"

#include <algorithm>
#include <filesystem>

#include "ariadne/sim/map_png.h"

namespace ariadne::trainer {

bool LoadMapFolder(const std::string& folder, int limit,
                   std::vector<std::shared_ptr<const sim::GroundTruth>>* out, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    *error = "map folder " + folder + " is not a directory";
    return false;
  }
  std::vector<fs::path> paths;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".png") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  if (limit > 0 && int(paths.size()) > limit) paths.resize(limit);
  if (paths.empty()) {
    *error = "map folder " + folder + " has no .png maps";
    return false;
  }
  out->clear();
  for (const fs::path& path : paths) {
    auto truth = std::make_shared<sim::GroundTruth>();
    // Any size: whether the observation takes it is the run's to say.
    if (!sim::LoadDungeonMap(path.string(), truth.get(), error, 0, 0)) return false;
    out->push_back(std::move(truth));
  }
  return true;
}

bool MapSource::Load(const std::string& folder, int limit, std::vector<sim::MapLevel> levels,
                     double generated_fraction, std::string* error) {
  loaded_.clear();
  if (!folder.empty() && !LoadMapFolder(folder, limit, &loaded_, error)) return false;
  levels_ = std::move(levels);
  generated_fraction_ = loaded_.empty() ? 1.0 : generated_fraction;
  if (levels_.empty() && (loaded_.empty() || generated_fraction_ > 0.0)) {
    *error = loaded_.empty() ? "no maps to train on: no map folder and no generated levels"
                             : "a generated fraction above 0 needs generated levels";
    return false;
  }
  return true;
}

std::shared_ptr<const sim::GroundTruth> MapSource::Draw(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) < generated_fraction_) {
    sim::MapGeneratorConfig config;
    config.level = levels_[rng() % levels_.size()];
    config.seed = kTrainingSeedBase + rng() % kTrainingSeedBase;
    return std::make_shared<const sim::GroundTruth>(sim::GenerateDungeonMap(config));
  }
  return loaded_[rng() % loaded_.size()];
}

}  // namespace ariadne::trainer
