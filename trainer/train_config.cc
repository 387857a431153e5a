#include "trainer/train_config.h"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ariadne/baselines/planner_registry.h"
#include "ariadne/sim/episode.h"

// The JSON field lists, written once: ToJson, FromJson, ApplyOverride and the
// resume check all go through them. (The macros must sit in each type's own
// namespace.)
namespace ariadne {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(NetworkConfig, input_dim, embedding_dim, heads, encoder_layers,
                                   decoder_layers, feed_forward_dim, k, max_nodes, tanh_clip)
namespace sim {
NLOHMANN_JSON_SERIALIZE_ENUM(MapLevel, {{MapLevel::kEasy, "easy"},
                                        {MapLevel::kMedium, "medium"},
                                        {MapLevel::kComplex, "complex"}})
}  // namespace sim
namespace trainer {
NLOHMANN_JSON_SERIALIZE_ENUM(PolicyObjective,
                             {{PolicyObjective::kSac, "sac"},
                              {PolicyObjective::kSacAndLabelImitation, "sac_and_label_imitation"},
                              {PolicyObjective::kImitationOnly, "imitation_only"}})
NLOHMANN_JSON_SERIALIZE_ENUM(CriticInput, {{CriticInput::kObservation, "observation"},
                                           {CriticInput::kObservationAndPrivileged, "privileged"},
                                           {CriticInput::kGroundTruth, "ground_truth"}})
NLOHMANN_JSON_SERIALIZE_ENUM(ObservationSetting, {{ObservationSetting::kPublished, "published"},
                                                  {ObservationSetting::kScaleFree, "scale_free"}})
NLOHMANN_JSON_SERIALIZE_ENUM(LabelSource, {{LabelSource::kNone, "none"},
                                           {LabelSource::kRollouts, "rollouts"},
                                           {LabelSource::kExpert, "expert"}})
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SacConfig, batch_size, policy_learning_rate,
                                   critic_learning_rate, alpha_learning_rate, initial_log_alpha,
                                   target_entropy_scale, gamma, target_update_interval,
                                   policy_clip_norm, critic_clip_norm, clone_learning_rate,
                                   policy_objective, label_imitation_temperature, critic_input)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TrainConfig, name, network, sac, replay_capacity, warmup_steps,
                                   updates_per_episode, levels, generated_fraction, expert,
                                   large_map_expert, clone_episodes, clone_iterations, label_source,
                                   label_fraction, base_planner, label_margin, collect_greedy,
                                   monte_carlo_critic, observation, eval_interval_episodes,
                                   eval_maps, critic_probe_maps, checkpoint_interval_seconds,
                                   default_hours, max_episodes)
}  // namespace trainer
}  // namespace ariadne

namespace ariadne::trainer {
namespace {

using nlohmann::json;

void SetSizes(int embedding_dim, int heads, int encoder_layers, int feed_forward_dim,
              NetworkConfig* network) {
  network->embedding_dim = embedding_dim;
  network->heads = heads;
  network->encoder_layers = encoder_layers;
  network->feed_forward_dim = feed_forward_dim;
}

// The configurations. Each entry's changes apply on top of its base's.
const std::vector<NamedTrainConfig> kTable = {
    {"paper", "", "everything as published; levers off", [](TrainConfig&) {}},
    {"fast", "paper",
     "d 64, 4 heads, 3 encoder layers, ff 256; batch 64, learning rates 1e-4, warm-up 500; 30 % "
     "generated maps; warm start from tare_local (300 episodes, 1,200 iterations); rollout labels "
     "on 50 % of decisions with utility10 as the base planner, imitated at temperature 0.1; dev "
     "evaluation on 20 maps every 25 episodes",
     [](TrainConfig& c) {
       SetSizes(64, 4, 3, 256, &c.network);  // Head dim 16, the runtime's fast attention path.
       c.sac.batch_size = 64;
       c.sac.policy_learning_rate = 1e-4;
       c.sac.critic_learning_rate = 1e-4;
       c.sac.clone_learning_rate = 3e-4;
       c.sac.policy_objective = PolicyObjective::kSacAndLabelImitation;
       c.sac.label_imitation_temperature = 0.1;
       c.warmup_steps = 500;
       c.generated_fraction = 0.3;
       c.clone_episodes = 300;
       c.clone_iterations = 1200;
       c.label_source = LabelSource::kRollouts;
       c.label_fraction = 0.5;
       c.eval_interval_episodes = 25;
       c.eval_maps = 20;
       c.default_hours = 4.0;
     }},
    {"fast-dagger", "fast",
     "replay 30,000; warm start of 500 tare_local episodes and 4,000 cloning iterations; then "
     "DAgger with tare_local, imitation only, greedy collection, 32 iterations per episode; dev "
     "evaluation every 40 episodes",
     [](TrainConfig& c) {
       c.replay_capacity = 30000;
       c.clone_episodes = 500;
       c.clone_iterations = 4000;
       c.sac.policy_objective = PolicyObjective::kImitationOnly;
       c.label_source = LabelSource::kExpert;
       c.label_fraction = 0.0;
       c.collect_greedy = true;
       // The expert's labels are cheap, so the learner sets the pace.
       c.updates_per_episode = 32;
       c.eval_interval_episodes = 40;
     }},
    {"fast-dagger-ft", "fast-dagger",
     "fine-tuning a fast-dagger model given with --init: 500 tare_local episodes fill the replay "
     "but no cloning iteration runs; policy learning rate 1e-5, replay 60,000, learning from "
     "2,000 transitions, dev evaluation on all 100 dev maps every 50 episodes",
     [](TrainConfig& c) {
       // DAgger aggregates the expert's states and the policy's: the
       // expert's episodes stay in the replay as an anchor.
       c.clone_iterations = 0;
       c.sac.policy_learning_rate = 1e-5;
       c.replay_capacity = 60000;
       c.warmup_steps = 2000;
       c.eval_maps = 100;
       c.eval_interval_episodes = 50;
     }},
    {"scale-free-dagger", "fast-dagger",
     "fast-dagger in the scale-free observation (sim::ScaleFreeObservation(): a viewpoint every "
     "20 cells, coordinates from the robot, key nodes outside 240 cells)",
     [](TrainConfig& c) { c.observation = ObservationSetting::kScaleFree; }},
    {"smoke", "paper",
     "d 16, 2 heads, 1 encoder layer, ff 32; 24 episodes with the warm start, rollout labels as "
     "critic targets and the privileged critic, 3 dev maps: everything in minutes",
     [](TrainConfig& c) {
       SetSizes(16, 2, 1, 32, &c.network);
       c.sac.batch_size = 16;
       c.sac.policy_learning_rate = 1e-4;
       c.sac.critic_learning_rate = 1e-4;
       c.sac.critic_input = CriticInput::kObservationAndPrivileged;
       c.replay_capacity = 2000;
       c.warmup_steps = 64;
       c.updates_per_episode = 2;
       c.levels = {sim::MapLevel::kEasy, sim::MapLevel::kMedium};
       c.generated_fraction = 0.5;
       c.clone_episodes = 4;
       c.clone_iterations = 20;
       c.label_source = LabelSource::kRollouts;
       c.label_fraction = 0.05;
       c.eval_interval_episodes = 10;
       c.eval_maps = 3;
       c.checkpoint_interval_seconds = 20;
       c.default_hours = 4.0 / 60.0;
       c.max_episodes = 24;
     }},
};

const NamedTrainConfig* Find(const std::string& name) {
  for (const NamedTrainConfig& entry : kTable) {
    if (name == entry.name) return &entry;
  }
  return nullptr;
}

bool IsPlannerName(const std::string& name) {
  for (const std::string& known : baselines::AllPlannerNames()) {
    if (known == name && known != "ariadne") return true;
  }
  return false;
}

// Collects the first failed check's message.
class Checks {
 public:
  // A NaN fails every range: the comparisons are written so that it does.
  Checks& Range(const char* field, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi)) {
      Fail(std::string(field) + " is " + Text(value) + ", must be in [" + Text(lo) + ", " +
           Text(hi) + "]");
    }
    return *this;
  }
  Checks& Require(bool ok, const std::string& message) {
    if (!ok) Fail(message);
    return *this;
  }
  bool Result(std::string* error) const {
    if (message_.empty()) return true;
    *error = "config: " + message_;
    return false;
  }

 private:
  static std::string Text(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
  }
  void Fail(const std::string& message) {
    if (message_.empty()) message_ = message;
  }
  std::string message_;
};

// Lists the differing leaves of two JSON values under `path`.
void Differences(const std::string& path, const json& a, const json& b,
                 std::vector<std::string>* out) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string key = path.empty() ? it.key() : path + "." + it.key();
      Differences(key, it.value(), b.contains(it.key()) ? b[it.key()] : json(), out);
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key())) {
        Differences(path.empty() ? it.key() : path + "." + it.key(), json(), it.value(), out);
      }
    }
    return;
  }
  if (a != b) {
    out->push_back(path + ": " + (a.is_null() ? "(none)" : a.dump()) + " -> " +
                   (b.is_null() ? "(none)" : b.dump()));
  }
}

// Whether `value` may stand where `field` stands: the same JSON kind, with an
// integer also accepted for a float. Checked before nlohmann converts, which
// would turn a float such as 1e30 into an int with undefined behaviour.
bool SameKind(const json& field, const json& value) {
  return (field.is_boolean() && value.is_boolean()) ||
         (field.is_number_integer() && value.is_number_integer()) ||
         (field.is_number_float() && value.is_number()) ||
         (field.is_string() && value.is_string()) || (field.is_array() && value.is_array()) ||
         (field.is_object() && value.is_object());
}

// The first field of `candidate` whose kind differs from the same field of
// `reference`, as "path: value"; empty when none does. Fields one side lacks
// are left to Differences.
std::string FirstKindMismatch(const std::string& path, const json& reference,
                              const json& candidate) {
  if (!SameKind(reference, candidate)) return path + ": " + candidate.dump();
  if (!reference.is_object()) return "";
  for (auto it = reference.begin(); it != reference.end(); ++it) {
    if (!candidate.contains(it.key())) continue;
    const std::string mismatch = FirstKindMismatch(path.empty() ? it.key() : path + "." + it.key(),
                                                   it.value(), candidate[it.key()]);
    if (!mismatch.empty()) return mismatch;
  }
  return "";
}

}  // namespace

bool TrainConfig::Validate(std::string* error) const {
  const bool imitates = sac.policy_objective != PolicyObjective::kSac;
  const bool rollouts = label_source == LabelSource::kRollouts;
  const bool dagger = label_source == LabelSource::kExpert;
  Checks c;
  c.Range("network.embedding_dim", network.embedding_dim, 1, 4096)
      .Range("network.heads", network.heads, 1, network.embedding_dim)
      .Require(network.heads > 0 && network.embedding_dim % network.heads == 0,
               "network.embedding_dim must be a multiple of network.heads")
      .Range("network.encoder_layers", network.encoder_layers, 0, 64)
      .Range("network.feed_forward_dim", network.feed_forward_dim, 1, 65536)
      .Range("sac.batch_size", sac.batch_size, 1, 1 << 16)
      .Range("sac.policy_learning_rate", sac.policy_learning_rate, 0, 1)
      .Range("sac.critic_learning_rate", sac.critic_learning_rate, 0, 1)
      .Range("sac.alpha_learning_rate", sac.alpha_learning_rate, 0, 1)
      .Range("sac.clone_learning_rate", sac.clone_learning_rate, 0, 1)
      .Range("sac.initial_log_alpha", sac.initial_log_alpha, -50, 10)
      .Range("sac.target_entropy_scale", sac.target_entropy_scale, 0, 1)
      .Range("sac.gamma", sac.gamma, 0, 1)
      .Range("sac.target_update_interval", sac.target_update_interval, 1, 1 << 30)
      .Range("sac.policy_clip_norm", sac.policy_clip_norm, 1e-12, 1e30)
      .Range("sac.critic_clip_norm", sac.critic_clip_norm, 1e-12, 1e30)
      .Range("replay_capacity", replay_capacity, sac.batch_size, 1 << 24)
      .Range("warmup_steps", warmup_steps, 1, replay_capacity)
      .Range("updates_per_episode", updates_per_episode, 0, 1 << 16)
      .Range("generated_fraction", generated_fraction, 0, 1)
      .Require(generated_fraction == 0 || !levels.empty(),
               "generated_fraction > 0 needs at least one of levels")
      .Range("clone_episodes", clone_episodes, 0, 1 << 24)
      .Range("clone_iterations", clone_iterations, 0, 1 << 30)
      .Require(clone_iterations == 0 || clone_episodes > 0,
               "clone_iterations > 0 needs clone_episodes > 0 (the expert's transitions)")
      .Require((clone_episodes == 0 && !dagger) || IsPlannerName(expert),
               "expert '" + expert + "' is not a classical planner's name")
      .Require(large_map_expert.empty() || IsPlannerName(large_map_expert),
               "large_map_expert '" + large_map_expert + "' is not a classical planner's name")
      // What the policy learns from against where the labels come from.
      .Require(!dagger || imitates,
               "label_source expert gives policy targets only: sac.policy_objective sac never "
               "reads them")
      .Range("sac.label_imitation_temperature", sac.label_imitation_temperature, 0, 1e6)
      .Require(imitates == (sac.label_imitation_temperature > 0),
               imitates ? "sac.policy_objective " +
                              std::string(sac.policy_objective == PolicyObjective::kImitationOnly
                                              ? "imitation_only"
                                              : "sac_and_label_imitation") +
                              " needs sac.label_imitation_temperature > 0"
                        : "sac.label_imitation_temperature is set but sac.policy_objective sac "
                          "does not imitate")
      .Require(sac.policy_objective != PolicyObjective::kImitationOnly ||
                   label_source != LabelSource::kNone,
               "sac.policy_objective imitation_only with label_source none has nothing to learn "
               "from after the warm start")
      .Require(sac.policy_objective != PolicyObjective::kSacAndLabelImitation ||
                   label_source != LabelSource::kNone || clone_episodes > 0,
               "sac.policy_objective sac_and_label_imitation needs policy targets: label_source "
               "rollouts or expert, or clone_episodes > 0")
      // What the critics see: nothing when no critic is trained.
      .Require(sac.policy_objective != PolicyObjective::kImitationOnly ||
                   sac.critic_input == CriticInput::kObservation,
               "sac.critic_input privileged or ground_truth with sac.policy_objective "
               "imitation_only: no critic is trained")
      // Rollouts and their settings.
      .Range("label_fraction", label_fraction, 0, 1)
      .Require(rollouts == (label_fraction > 0),
               rollouts ? "label_source rollouts needs label_fraction > 0"
                        : "label_fraction is set but label_source is not rollouts")
      .Require(!rollouts || base_planner == "policy" || IsPlannerName(base_planner),
               "base_planner '" + base_planner + "' is neither 'policy' nor a classical planner")
      .Range("label_margin", label_margin, 0, 1e6)
      .Require(label_margin == 0 || rollouts,
               "label_margin is set but label_source is not rollouts")
      .Require(!collect_greedy || imitates,
               "collect_greedy with sac.policy_objective sac: SAC explores by sampling its policy")
      .Range("eval_interval_episodes", eval_interval_episodes, 0, 1 << 30)
      .Range("eval_maps", eval_maps, 0, 1 << 20)
      .Range("critic_probe_maps", critic_probe_maps, 0, eval_maps)
      .Require(!monte_carlo_critic || sac.policy_objective != PolicyObjective::kImitationOnly,
               "monte_carlo_critic with sac.policy_objective imitation_only: no critic is trained")
      .Require(critic_probe_maps == 0 || sac.policy_objective != PolicyObjective::kImitationOnly,
               "critic_probe_maps with sac.policy_objective imitation_only: no critic is trained")
      .Require(critic_probe_maps == 0 || IsPlannerName(base_planner),
               "critic_probe_maps needs a classical base_planner for its rollouts")
      .Range("checkpoint_interval_seconds", checkpoint_interval_seconds, 1, 1 << 30)
      .Range("default_hours", default_hours, 1e-9, 1e5)
      .Range("max_episodes", max_episodes, 0, 1 << 30);
  return c.Result(error);
}

ObservationConfig TrainConfig::Observation() const {
  return observation == ObservationSetting::kScaleFree ? sim::ScaleFreeObservation()
                                                       : ObservationConfig{};
}

std::string TrainConfig::ToJson() const { return json(*this).dump(); }

bool TrainConfig::FromJson(const std::string& text, TrainConfig* out, std::string* error) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    *error = "config is not a JSON object";
    return false;
  }
  if (const std::string mismatch = FirstKindMismatch("", json(TrainConfig()), j);
      !mismatch.empty()) {
    *error = "config field of the wrong type: " + mismatch;
    return false;
  }
  try {
    TrainConfig config = j.get<TrainConfig>();
    // Unknown fields (another version's) are refused, not dropped.
    if (const std::vector<std::string> diff = ConfigDifferences(json(config).dump(), text);
        !diff.empty()) {
      *error = "config field not understood: " + diff.front();
      return false;
    }
    *out = config;
    return true;
  } catch (const json::exception& e) {
    *error = std::string("config: ") + e.what();
    return false;
  }
}

const std::vector<NamedTrainConfig>& TrainConfigTable() { return kTable; }

std::vector<std::string> TrainConfigNames() {
  std::vector<std::string> names;
  for (const NamedTrainConfig& entry : kTable) names.push_back(entry.name);
  return names;
}

bool TrainConfigByName(const std::string& name, TrainConfig* out) {
  const NamedTrainConfig* entry = Find(name);
  if (entry == nullptr) return false;
  TrainConfig c;
  if (*entry->base != '\0' && !TrainConfigByName(entry->base, &c)) return false;
  entry->changes(c);
  c.name = name;
  *out = c;
  return true;
}

bool ApplyOverride(const std::string& assignment, TrainConfig* config, std::string* error) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) {
    *error = "--set '" + assignment + "': expected FIELD=VALUE";
    return false;
  }
  const std::string path = assignment.substr(0, equals);
  const std::string value = assignment.substr(equals + 1);
  json j = *config;
  const json::json_pointer pointer("/" + [&] {
    std::string p = path;
    for (char& ch : p) ch = ch == '.' ? '/' : ch;
    return p;
  }());
  if (path == "name" || !j.contains(pointer) || j[pointer].is_object()) {
    *error = "--set " + path +
             ": no such config field (the fields are ariadne-train "
             "--show-config's)";
    return false;
  }
  json& field = j[pointer];
  json parsed;
  if (field.is_string()) {
    parsed = value;
  } else if (field.is_array()) {
    parsed = json::array();
    std::istringstream items(value);
    for (std::string item; std::getline(items, item, ',');) parsed.push_back(item);
  } else {
    parsed = json::parse(value, nullptr, /*allow_exceptions=*/false);
  }
  if (parsed.is_discarded() || !SameKind(field, parsed)) {
    *error = "--set " + path + ": '" + value + "' is not a value of the field's type (now " +
             field.dump() + ")";
    return false;
  }
  field = parsed;
  try {
    TrainConfig changed = j.get<TrainConfig>();
    // An enum name nlohmann does not know maps to the first value: refuse it.
    if (json(changed) != j) {
      *error = "--set " + path + ": '" + value + "' is not one of the field's values";
      return false;
    }
    *config = changed;
    return true;
  } catch (const json::exception& e) {
    *error = "--set " + path + ": " + e.what();
    return false;
  }
}

std::vector<std::string> ConfigDifferences(const std::string& json_a, const std::string& json_b) {
  const json a = json::parse(json_a, nullptr, false);
  const json b = json::parse(json_b, nullptr, false);
  std::vector<std::string> out;
  Differences("", a.is_discarded() ? json() : a, b.is_discarded() ? json() : b, &out);
  return out;
}

}  // namespace ariadne::trainer
