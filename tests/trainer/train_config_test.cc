#include "trainer/train_config.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace ariadne::trainer {
namespace {

TrainConfig Named(const char* name) {
  TrainConfig c;
  EXPECT_TRUE(TrainConfigByName(name, &c)) << name;
  return c;
}

TEST(TrainConfigTest, EveryNamedConfigIsValid) {
  for (const std::string& name : TrainConfigNames()) {
    std::string error;
    EXPECT_TRUE(Named(name.c_str()).Validate(&error)) << name << ": " << error;
  }
}

// Each entry derives from one before it, and changes its base.
TEST(TrainConfigTest, TheTableDerivesEachConfigFromAnEarlierOne) {
  std::vector<std::string> seen;
  for (const NamedTrainConfig& entry : TrainConfigTable()) {
    if (*entry.base != '\0') {
      EXPECT_NE(std::find(seen.begin(), seen.end(), entry.base), seen.end()) << entry.name;
      TrainConfig base = Named(entry.base);
      TrainConfig self = Named(entry.name);
      base.name = self.name;
      EXPECT_NE(base.ToJson(), self.ToJson()) << entry.name << " changes nothing";
    }
    EXPECT_GT(std::string(entry.summary).size(), 10u) << entry.name;
    seen.push_back(entry.name);
  }
  TrainConfig unknown;
  EXPECT_FALSE(TrainConfigByName("huge", &unknown));
}

// trainer/README.md's configuration table is the code's: name, base, summary.
TEST(TrainConfigTest, TheReadmeListsTheTable) {
  std::ifstream in(std::string(ARIADNE_SOURCE_DIR) + "/trainer/README.md");
  ASSERT_TRUE(in) << "trainer/README.md";
  std::vector<std::string> rows;
  bool in_section = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Configurations";
    if (in_section && line.rfind("| `", 0) == 0) rows.push_back(line);
  }
  std::vector<std::string> expected;
  for (const NamedTrainConfig& entry : TrainConfigTable()) {
    expected.push_back(std::string("| `") + entry.name + "` | " +
                       (*entry.base ? std::string("`") + entry.base + "`" : "defaults") + " | " +
                       entry.summary + " |");
  }
  EXPECT_EQ(rows, expected);
}

// Each incoherent combination, refused with a message naming its fields.
TEST(TrainConfigTest, ValidateRefusesIncoherentCombinations) {
  struct Case {
    const char* base;
    std::function<void(TrainConfig&)> change;
    const char* message;
  };
  const std::vector<Case> cases = {
      // DAgger's labels with SAC alone: nothing reads them.
      {"fast-dagger",
       [](TrainConfig& c) {
         c.sac.policy_objective = PolicyObjective::kSac;
         c.sac.label_imitation_temperature = 0;
         c.collect_greedy = false;
       },
       "label_source expert"},
      {"fast", [](TrainConfig& c) { c.sac.label_imitation_temperature = 0; },
       "needs sac.label_imitation_temperature > 0"},
      {"paper", [](TrainConfig& c) { c.sac.label_imitation_temperature = 0.1; },
       "sac.label_imitation_temperature is set"},
      {"fast-dagger", [](TrainConfig& c) { c.label_source = LabelSource::kNone; },
       "imitation_only with label_source none"},
      {"paper",
       [](TrainConfig& c) {
         c.sac.policy_objective = PolicyObjective::kSacAndLabelImitation;
         c.sac.label_imitation_temperature = 0.1;
       },
       "sac_and_label_imitation needs policy targets"},
      {"fast-dagger",
       [](TrainConfig& c) { c.sac.critic_input = CriticInput::kObservationAndPrivileged; },
       "sac.critic_input privileged"},
      {"fast", [](TrainConfig& c) { c.label_fraction = 0; },
       "label_source rollouts needs label_fraction"},
      {"paper", [](TrainConfig& c) { c.label_fraction = 0.5; },
       "label_fraction is set but label_source"},
      {"fast", [](TrainConfig& c) { c.base_planner = "ariadne"; }, "base_planner 'ariadne'"},
      {"fast-dagger", [](TrainConfig& c) { c.label_margin = 0.05; }, "label_margin is set"},
      {"paper", [](TrainConfig& c) { c.collect_greedy = true; }, "collect_greedy"},
      {"paper", [](TrainConfig& c) { c.clone_iterations = 10; }, "clone_iterations > 0"},
      {"fast", [](TrainConfig& c) { c.expert = "oracle"; }, "expert 'oracle'"},
      {"paper", [](TrainConfig& c) { c.warmup_steps = c.replay_capacity + 1; }, "warmup_steps"},
      {"paper", [](TrainConfig& c) { c.network.heads = 3; }, "multiple of network.heads"},
      // A NaN fails every range.
      {"fast", [](TrainConfig& c) { c.label_fraction = std::nan(""); }, "label_fraction is nan"},
      {"paper", [](TrainConfig& c) { c.sac.gamma = std::nan(""); }, "sac.gamma is nan"},
      {"paper", [](TrainConfig& c) { c.generated_fraction = 1.5; }, "generated_fraction is 1.5"},
  };
  for (const Case& test : cases) {
    TrainConfig c = Named(test.base);
    test.change(c);
    std::string error;
    EXPECT_FALSE(c.Validate(&error)) << test.message;
    EXPECT_NE(error.find(test.message), std::string::npos) << error;
  }
}

TEST(TrainConfigTest, JsonRoundTripsAndRefusesUnknownFields) {
  const TrainConfig fast = Named("fast-dagger");
  TrainConfig read;
  std::string error;
  ASSERT_TRUE(TrainConfig::FromJson(fast.ToJson(), &read, &error)) << error;
  EXPECT_EQ(read.ToJson(), fast.ToJson());
  EXPECT_EQ(read.label_source, LabelSource::kExpert);
  EXPECT_EQ(read.sac.policy_objective, PolicyObjective::kImitationOnly);
  std::string extra = fast.ToJson();
  extra.insert(1, "\"dagger\":true,");
  EXPECT_FALSE(TrainConfig::FromJson(extra, &read, &error));
  EXPECT_NE(error.find("dagger"), std::string::npos) << error;
  // A float where an integer belongs is refused before nlohmann converts it.
  nlohmann::json huge = nlohmann::json::parse(fast.ToJson());
  huge["sac"]["batch_size"] = 1e30;
  EXPECT_FALSE(TrainConfig::FromJson(huge.dump(), &read, &error));
  EXPECT_NE(error.find("sac.batch_size: 1e+30"), std::string::npos) << error;
  EXPECT_FALSE(TrainConfig::FromJson("{\"name\":\"fast\"}", &read, &error));
  EXPECT_FALSE(TrainConfig::FromJson("not json", &read, &error));
}

TEST(TrainConfigTest, OverridesSetOneFieldOfItsType) {
  TrainConfig c = Named("fast");
  std::string error;
  ASSERT_TRUE(ApplyOverride("sac.critic_input=privileged", &c, &error)) << error;
  EXPECT_TRUE(c.sac.privileged_critic());
  ASSERT_TRUE(ApplyOverride("sac.policy_learning_rate=2e-5", &c, &error)) << error;
  EXPECT_EQ(c.sac.policy_learning_rate, 2e-5);
  ASSERT_TRUE(ApplyOverride("replay_capacity=30000", &c, &error)) << error;
  EXPECT_EQ(c.replay_capacity, 30000);
  ASSERT_TRUE(ApplyOverride("label_margin=1", &c, &error)) << error;  // An integer for a double.
  EXPECT_EQ(c.label_margin, 1.0);
  ASSERT_TRUE(ApplyOverride("levels=easy,complex", &c, &error)) << error;
  EXPECT_EQ(c.levels, (std::vector<sim::MapLevel>{sim::MapLevel::kEasy, sim::MapLevel::kComplex}));
  ASSERT_TRUE(ApplyOverride("collect_greedy=true", &c, &error)) << error;
  EXPECT_TRUE(c.collect_greedy);
  ASSERT_TRUE(ApplyOverride("base_planner=policy", &c, &error)) << error;
  EXPECT_EQ(c.base_planner, "policy");

  const TrainConfig before = c;
  for (const char* bad : {"dagger=true", "sac=1", "name=paper", "replay_capacity=1.5",
                          "replay_capacity=many", "collect_greedy=1", "sac.critic_input=oracle",
                          "levels=easy,huge", "no_equals", "=3"}) {
    EXPECT_FALSE(ApplyOverride(bad, &c, &error)) << bad;
    EXPECT_FALSE(error.empty()) << bad;
    EXPECT_EQ(c.ToJson(), before.ToJson()) << bad;  // A refused override changes nothing.
  }
}

TEST(TrainConfigTest, DifferencesNameEachChangedField) {
  const TrainConfig a = Named("fast");
  TrainConfig b = a;
  b.sac.batch_size = 32;
  b.label_source = LabelSource::kExpert;
  const std::vector<std::string> diff = ConfigDifferences(a.ToJson(), b.ToJson());
  EXPECT_EQ(diff, (std::vector<std::string>{"label_source: \"rollouts\" -> \"expert\"",
                                            "sac.batch_size: 64 -> 32"}));
  EXPECT_TRUE(ConfigDifferences(a.ToJson(), a.ToJson()).empty());
  EXPECT_EQ(ConfigDifferences("{\"x\":1}", "{}"), (std::vector<std::string>{"x: 1 -> (none)"}));
}

// docs/training.md records the experiments that left the table as overrides
// of a named config: each must still make a valid configuration.
TEST(TrainConfigTest, TheRecordedOverridesInTheDocsAreValid) {
  std::ifstream in(std::string(ARIADNE_SOURCE_DIR) + "/docs/training.md");
  ASSERT_TRUE(in) << "docs/training.md";
  int recorded = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("ariadne-train --config ", 0) != 0) continue;
    std::istringstream words(line);
    std::string word, config_name;
    TrainConfig c;
    std::string error;
    bool ok = true;
    while (words >> word) {
      if (word == "--config" && words >> config_name) ok = TrainConfigByName(config_name, &c);
      if (word == "--set" && words >> word) ok = ok && ApplyOverride(word, &c, &error);
    }
    EXPECT_TRUE(ok) << line << ": " << error;
    EXPECT_TRUE(c.Validate(&error)) << line << ": " << error;
    ++recorded;
  }
  EXPECT_GE(recorded, 4);
}

}  // namespace
}  // namespace ariadne::trainer
