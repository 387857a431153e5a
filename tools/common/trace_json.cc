#include "tools/common/trace_json.h"

#include <cstdint>
#include <exception>
#include <fstream>
#include <limits>
#include <span>
#include <utility>

namespace ariadne::tools {
namespace {

using Json = nlohmann::ordered_json;

Json PointJson(Point p) { return Json::array({p.x, p.y}); }

Json PointsJson(std::span<const Point> points) {
  Json out = Json::array();
  for (const Point& p : points) out.push_back(PointJson(p));
  return out;
}

template <typename T>
Json IntsJson(std::span<const T> values) {
  Json out = Json::array();
  for (const T v : values) out.push_back(static_cast<int64_t>(v));
  return out;
}

// Readers: each checks the type of `j` and names it by `where` in the message.

bool GetInt(const Json& j, const std::string& where, int* out, std::string* error) {
  if (!j.is_number_integer()) {
    *error = where + ": expected an integer";
    return false;
  }
  const int64_t v = j.get<int64_t>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    *error = where + ": integer out of range";
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

bool GetDouble(const Json& j, const std::string& where, double* out, std::string* error) {
  if (!j.is_number()) {
    *error = where + ": expected a number";
    return false;
  }
  *out = j.get<double>();
  return true;
}

bool GetPoint(const Json& j, const std::string& where, Point* out, std::string* error) {
  if (!j.is_array() || j.size() != 2) {
    *error = where + ": expected [x, y]";
    return false;
  }
  return GetInt(j[0], where + "[0]", &out->x, error) && GetInt(j[1], where + "[1]", &out->y, error);
}

bool GetInts(const Json& j, const std::string& where, std::vector<int>* out, std::string* error) {
  if (!j.is_array()) {
    *error = where + ": expected an array";
    return false;
  }
  out->resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    if (!GetInt(j[i], where + "[" + std::to_string(i) + "]", &(*out)[i], error)) return false;
  }
  return true;
}

bool GetPoints(const Json& j, const std::string& where, std::vector<Point>* out,
               std::string* error) {
  if (!j.is_array()) {
    *error = where + ": expected an array";
    return false;
  }
  out->resize(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    if (!GetPoint(j[i], where + "[" + std::to_string(i) + "]", &(*out)[i], error)) return false;
  }
  return true;
}

// The member `key` of object `j`, or null with a message when it is missing.
const Json* Member(const Json& j, const std::string& where, const char* key, std::string* error) {
  const auto it = j.find(key);
  if (it == j.end()) {
    *error = where + ": missing key \"" + key + "\"";
    return nullptr;
  }
  return &*it;
}

bool ParseStep(const Json& j, const std::string& where, TraceStep* step, std::string* error) {
  if (!j.is_object()) {
    *error = where + ": expected an object";
    return false;
  }
  const Json* v = nullptr;
  const auto field = [&](const char* key) {
    v = Member(j, where, key, error);
    return v != nullptr;
  };
  const auto at = [&](const char* key) { return where + "." + key; };
  if (!field("step") || !GetInt(*v, at("step"), &step->step, error)) return false;
  if (!field("robot") || !GetPoint(*v, at("robot"), &step->robot, error)) return false;
  if (!field("node_coords") || !GetPoints(*v, at("node_coords"), &step->node_coords, error)) {
    return false;
  }
  if (!field("utility") || !GetInts(*v, at("utility"), &step->utility, error)) return false;
  if (!field("guidepost") || !GetInts(*v, at("guidepost"), &step->guidepost, error)) return false;
  if (!field("neighbors")) return false;
  if (!v->is_array()) {
    *error = at("neighbors") + ": expected an array";
    return false;
  }
  step->neighbors.resize(v->size());
  for (size_t i = 0; i < v->size(); ++i) {
    const std::string list_where = at("neighbors") + "[" + std::to_string(i) + "]";
    if (!GetInts((*v)[i], list_where, &step->neighbors[i], error)) return false;
  }
  if (!field("frontiers") || !GetPoints(*v, at("frontiers"), &step->frontiers, error)) {
    return false;
  }
  if (!field("known_free_cells") ||
      !GetInt(*v, at("known_free_cells"), &step->known_free_cells, error)) {
    return false;
  }
  if (!field("known_occupied_cells") ||
      !GetInt(*v, at("known_occupied_cells"), &step->known_occupied_cells, error)) {
    return false;
  }
  if (!field("travel_dist") || !GetDouble(*v, at("travel_dist"), &step->travel_dist, error)) {
    return false;
  }

  const size_t nodes = step->node_coords.size();
  if (step->utility.size() != nodes || step->guidepost.size() != nodes ||
      step->neighbors.size() != nodes) {
    *error = where + ": utility, guidepost and neighbors must have one entry per node (" +
             std::to_string(nodes) + ")";
    return false;
  }

  step->action.reset();
  const auto action = j.find("action");
  if (action == j.end() || action->is_null()) return true;
  int value = 0;
  if (!GetInt(*action, at("action"), &value, error)) return false;
  step->action = value;
  if (!field("reward_after_action") ||
      !GetDouble(*v, at("reward_after_action"), &step->reward_after_action, error)) {
    return false;
  }
  if (!field("done_after_action")) return false;
  if (!v->is_boolean()) {
    *error = at("done_after_action") + ": expected true or false";
    return false;
  }
  step->done_after_action = v->get<bool>();
  return true;
}

}  // namespace

void TraceRecorder::BeginEpisode(const sim::Episode& episode) {
  const sim::GroundTruth& truth = episode.truth();
  header_ = Json::object();
  header_["map"] = truth.name;
  header_["start"] = PointJson(truth.start);
  header_["ground_truth_free_cells"] = truth.free_cells;
  steps_.clear();
}

void TraceRecorder::RecordState(const sim::Episode& episode) {
  const ObservationBuilder& obs = episode.observation();
  Json neighbors = Json::array();
  for (int i = 0; i < obs.node_count(); ++i) neighbors.push_back(IntsJson(obs.neighbors(i)));

  Json step = Json::object();
  step["step"] = episode.steps();
  step["robot"] = PointJson(episode.robot());
  step["node_coords"] = PointsJson(obs.node_coords());
  step["utility"] = IntsJson(obs.utilities());
  step["guidepost"] = IntsJson(obs.guidepost());
  step["neighbors"] = std::move(neighbors);
  step["frontiers"] = PointsJson(obs.frontiers());
  step["known_free_cells"] = episode.known_free_cells();
  step["known_occupied_cells"] = episode.known_occupied_cells();
  step["travel_dist"] = episode.travel_distance();
  steps_.push_back(std::move(step));
}

void TraceRecorder::RecordAction(int action, double reward, bool done) {
  if (steps_.empty()) return;
  Json& step = steps_.back();
  step["action"] = action;
  step["reward_after_action"] = reward;
  step["done_after_action"] = done;
}

nlohmann::ordered_json TraceRecorder::ToJson() const {
  Json out = header_.is_object() ? header_ : Json::object();
  Json steps = Json::array();
  for (const Json& step : steps_) {
    steps.push_back(step);
    // The fixtures close a trace with "action": null on the state no action left.
    if (!step.contains("action")) steps.back()["action"] = nullptr;
  }
  out["steps"] = std::move(steps);
  return out;
}

bool TraceRecorder::WriteFile(const std::string& path, std::string* error) const {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) {
    *error = "cannot open " + path + " for writing";
    return false;
  }
  file << ToJson().dump() << '\n';
  file.close();
  if (!file) {
    *error = "failed writing " + path;
    return false;
  }
  return true;
}

bool ParseTrace(const nlohmann::ordered_json& json, Trace* out, std::string* error) {
  if (!json.is_object()) {
    *error = "trace: expected an object";
    return false;
  }
  Trace trace;
  const Json* v = Member(json, "trace", "map", error);
  if (v == nullptr) return false;
  if (!v->is_string()) {
    *error = "trace.map: expected a string";
    return false;
  }
  trace.map = v->get<std::string>();
  if ((v = Member(json, "trace", "start", error)) == nullptr ||
      !GetPoint(*v, "trace.start", &trace.start, error)) {
    return false;
  }
  if ((v = Member(json, "trace", "ground_truth_free_cells", error)) == nullptr ||
      !GetInt(*v, "trace.ground_truth_free_cells", &trace.ground_truth_free_cells, error)) {
    return false;
  }
  if ((v = Member(json, "trace", "steps", error)) == nullptr) return false;
  if (!v->is_array()) {
    *error = "trace.steps: expected an array";
    return false;
  }
  trace.steps.resize(v->size());
  for (size_t i = 0; i < v->size(); ++i) {
    const std::string where = "steps[" + std::to_string(i) + "]";
    if (!ParseStep((*v)[i], where, &trace.steps[i], error)) return false;
  }
  *out = std::move(trace);
  return true;
}

bool ReadTrace(const std::string& path, Trace* out, std::string* error) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    *error = "cannot open " + path;
    return false;
  }
  Json json;
  try {
    json = Json::parse(file);
  } catch (const std::exception& e) {
    *error = path + ": not valid JSON: " + e.what();
    return false;
  }
  if (!ParseTrace(json, out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace ariadne::tools
