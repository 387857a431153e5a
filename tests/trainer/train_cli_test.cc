// ariadne-train end to end: the smoke configuration on generated maps, a run
// killed with SIGKILL and resumed from its checkpoint, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/schema/model_generated.h"
#include "model_io/model_writer.h"
#include "tests/cli_test_support.h"
#include "trainer/parameters.h"
#include "trainer/train_config.h"

namespace ariadne::trainer {
namespace {

using ariadne::testing::Contains;

// Rows of a training CSV log after its header.
std::vector<std::vector<std::string>> CsvRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream fields(line);
    std::string cell;
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

class TrainCliTest : public ariadne::testing::CliTest {
 protected:
  TrainCliTest() : CliTest("ariadne-train") {}
  // Generated maps only, no evaluation: the test needs nothing from ../shared.
  static constexpr const char* kQuick = "--config smoke --train-maps '' --eval-maps '' ";
};

// The ground-truth critic end to end: collection records the truth's graphs,
// the replay keeps them, SAC's critics learn on them, and the model file has
// no critic (its inputs need the true map).
TEST_F(TrainCliTest, AGroundTruthCriticTrainsAndStaysOutOfTheModelFile) {
  const auto r = Run(std::string(kQuick) +
                     "--set sac.critic_input=ground_truth --max-episodes 4 --out m.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "] ep 4 |"));
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(model_io::ReadFileBytes(Path("m.ariadne"), &bytes, &error)) << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_FALSE(model.has_critic());
  const auto* provenance = schema::GetModel(bytes.data())->provenance();
  ASSERT_NE(provenance, nullptr);
  EXPECT_TRUE(Contains(provenance->config()->str(), "\"critic_input\":\"ground_truth\""));
}

// Monte-Carlo critic targets and the critic probe, which needs dev maps.
TEST_F(TrainCliTest, TheCriticProbeLogsEveryEvaluationAndNeedsDevMaps) {
  auto r = Run(std::string(kQuick) + "--set critic_probe_maps=1 --max-episodes 2 --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "critic_probe_maps needs dev maps")) << r.err;
  const std::string mapgen = (ariadne::testing::BinDir() / "ariadne-mapgen").string();
  ASSERT_EQ(std::system(("'" + mapgen + "' --level easy --seed 1000000700 --count 1 --out '" +
                         Path("dev") + "' > /dev/null")
                            .c_str()),
            0);
  r =
      Run("--config smoke --train-maps '' --eval-maps dev --set critic_probe_maps=1 "
          "--set monte_carlo_critic=true --max-episodes 2 --out m.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "critic probe: "));
  const auto rows = CsvRows(Path("m.probe.csv"));
  ASSERT_GE(rows.size(), 2u);  // The start's and the end's evaluations.
  EXPECT_GT(std::stoi(rows.front()[3]), 0) << "labelled states";
}

TEST_F(TrainCliTest, SmokeRunWritesAModelTheRuntimeAccepts) {
  const auto r = Run(std::string(kQuick) + "--max-episodes 6 --out m.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "warm start: 4 tare_local episodes"));
  EXPECT_TRUE(Contains(r.out, "] ep 6 |"));
  EXPECT_TRUE(Contains(r.out, "dec/s"));
  for (const char* file : {"m.ariadne", "m.ariadne.ckpt", "m.csv", "m.png"}) {
    EXPECT_TRUE(std::filesystem::exists(Path(file))) << file;
  }
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(model_io::ReadFileBytes(Path("m.ariadne"), &bytes, &error)) << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  // smoke trains a privileged critic, whose ground-truth inputs no model file holds.
  EXPECT_FALSE(model.has_critic());
  EXPECT_EQ(model.network().embedding_dim, 16);
  const auto* provenance = schema::GetModel(bytes.data())->provenance();
  ASSERT_NE(provenance, nullptr);
  EXPECT_TRUE(Contains(provenance->source()->str(), "--config smoke"));
  EXPECT_TRUE(Contains(provenance->config()->str(), "\"name\":\"smoke\""));
  EXPECT_TRUE(Contains(provenance->config()->str(), "\"critic_input\":\"privileged\""));
  EXPECT_EQ(provenance->seed(), 1u);
  const auto validate = std::system(("'" + (ariadne::testing::BinDir() / "ariadne-model").string() +
                                     "' validate '" + Path("m.ariadne") + "' > /dev/null")
                                        .c_str());
  EXPECT_EQ(validate, 0);
  const auto rows = CsvRows(Path("m.csv"));
  int train_rows = 0;
  for (const auto& row : rows) train_rows += row[0] == "train";
  EXPECT_EQ(train_rows, 6);
}

TEST_F(TrainCliTest, AKilledRunResumesFromItsLastCheckpoint) {
  // Kill the run some seconds in, longer each try until a checkpoint exists
  // (the warm start ends with one; then one every second).
  const std::string args =
      std::string(kQuick) + "--max-episodes 400 --checkpoint-every 1 --out k.ariadne";
  int seconds = 6;
  while (!std::filesystem::exists(Path("k.ariadne.ckpt")) && seconds <= 96) {
    const auto killed = Run("--quiet " + args + " & pid=$!; sleep " + std::to_string(seconds) +
                            "; kill -9 $pid; wait $pid");
    (void)killed;
    seconds *= 2;
  }
  ASSERT_TRUE(std::filesystem::exists(Path("k.ariadne.ckpt")));
  EXPECT_FALSE(std::filesystem::exists(Path("k.ariadne")));  // Killed before the end.
  const auto before = CsvRows(Path("k.csv"));
  const auto r = Run(args + " --resume k.ariadne.ckpt --max-episodes 0 --hours 0.002");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "resumed"));
  EXPECT_TRUE(std::filesystem::exists(Path("k.ariadne")));
  const auto after = CsvRows(Path("k.csv"));
  // The resumed log keeps the rows up to the checkpoint and goes on from
  // there: training episodes count up without a repeat, past the kill.
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(after.front(), before.front());
  long last = -1;
  for (const auto& row : after) {
    if (row[0] != "train") continue;
    EXPECT_GT(std::stol(row[1]), last);
    last = std::stol(row[1]);
  }
  EXPECT_GT(last, 0);
}

// The largest difference between the policy weights of two model files.
float PolicyDistance(const std::string& a, const std::string& b) {
  TrainConfig smoke;
  TrainConfigByName("smoke", &smoke);
  std::vector<float> pa, pb;
  std::string error;
  EXPECT_TRUE(ReadModelParameters(a, smoke.network, NetworkRole::kPolicy, &pa, &error)) << error;
  EXPECT_TRUE(ReadModelParameters(b, smoke.network, NetworkRole::kPolicy, &pb, &error)) << error;
  float most = 0.0f;
  for (size_t i = 0; i < pa.size() && i < pb.size(); ++i)
    most = std::max(most, std::abs(pa[i] - pb[i]));
  return most;
}

// Determinism: with one thread a run is a function of its seed and config,
// so the same seed gives the same weights and another seed others.
TEST_F(TrainCliTest, TheSameSeedGivesTheSameWeights) {
  std::vector<uint64_t> checksums;
  for (const char* run :
       {"--seed 5 --out a.ariadne", "--seed 5 --out b.ariadne", "--seed 6 --out c.ariadne"}) {
    const auto r = Run(std::string(kQuick) + "--max-episodes 2 --threads 1 " + run);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (const char* file : {"a.ariadne", "b.ariadne", "c.ariadne"}) {
    std::vector<uint8_t> bytes;
    std::string error;
    ASSERT_TRUE(model_io::ReadFileBytes(Path(file), &bytes, &error)) << error;
    Model model;
    ASSERT_TRUE(model.Load(bytes).ok()) << file;
    checksums.push_back(schema::GetModel(bytes.data())->checksum());
  }
  EXPECT_EQ(checksums[0], checksums[1]);
  EXPECT_NE(checksums[0], checksums[2]);
}

TEST_F(TrainCliTest, InitStartsFromAModelsWeights) {
  auto r = Run(std::string(kQuick) + "--max-episodes 1 --out a.ariadne --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // No time for an episode: only the warm start's 20 cloning steps move the
  // weights from where they started, a.ariadne's with --init.
  r = Run(std::string(kQuick) + "--init a.ariadne --hours 1e-9 --seed 2 --out b.ariadne --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run(std::string(kQuick) + "--hours 1e-9 --seed 2 --out c.ariadne --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const float from_a = PolicyDistance(Path("a.ariadne"), Path("b.ariadne"));
  const float fresh = PolicyDistance(Path("a.ariadne"), Path("c.ariadne"));
  EXPECT_LT(from_a, 0.05f);
  EXPECT_GT(fresh, 10 * from_a);

  // A model of another network, and a file that is no model.
  r = Run("--config fast --train-maps '' --eval-maps '' --init a.ariadne --out f.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--init: ")) << r.err;
  EXPECT_TRUE(Contains(r.err, "another network")) << r.err;
  std::ofstream(Path("junk.ariadne")) << "not a model";
  r = Run(std::string(kQuick) + "--init junk.ariadne --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--init: ")) << r.err;
}

// --set changes a field, --show-config prints the result; an incoherent
// combination is refused before any work, naming its fields; a resumed run
// with another field names it.
TEST_F(TrainCliTest, SetChangesAFieldAndResumeNamesTheFieldsThatDiffer) {
  auto r = Run(std::string(kQuick) +
               "--set sac.batch_size=8 --set label_fraction=0.2 "
               "--show-config");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  TrainConfig shown;
  std::string error;
  ASSERT_TRUE(TrainConfig::FromJson(r.out, &shown, &error)) << error << r.out;
  EXPECT_EQ(shown.sac.batch_size, 8);
  EXPECT_EQ(shown.label_fraction, 0.2);
  r = Run(std::string(kQuick) + "--set label_source=none --out n.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "label_fraction is set but label_source")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("n.ariadne.ckpt")));
  r = Run(std::string(kQuick) + "--hours nan --out n.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  r = Run(std::string(kQuick) + "--set sac.gamma=nan --out n.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  r = Run(std::string(kQuick) + "--set nothing=1 --out n.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "no such config field")) << r.err;

  r = Run(std::string(kQuick) + "--max-episodes 1 --out s.ariadne --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run(std::string(kQuick) + "--set sac.batch_size=8 --out s.ariadne --resume s.ariadne.ckpt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "sac.batch_size: 16 -> 8")) << r.err;
}

// The usage names every configuration the command takes.
TEST_F(TrainCliTest, HelpNamesEveryConfig) {
  const auto r = Run("--help");
  EXPECT_EQ(r.exit_code, 0);
  std::vector<std::string> words;
  std::string word;
  for (const char c : r.out + r.err + " ") {
    if (std::islower(static_cast<unsigned char>(c)) || c == '-') {
      word += c;
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  for (const std::string& name : TrainConfigNames()) {
    EXPECT_NE(std::find(words.begin(), words.end(), name), words.end()) << name;
  }
}

// A map of another size than the paper's: refused by the published
// observation with a message naming the way out, trained on (collection, the
// warm start and the dev evaluation) by the scale-free one.
TEST_F(TrainCliTest, AMapOfAnotherSizeTrainsInTheScaleFreeSettingOnly) {
  const std::string mapgen = (ariadne::testing::BinDir() / "ariadne-mapgen").string();
  ASSERT_EQ(std::system(("'" + mapgen + "' --level medium --seed 1000000000 --width 720 " +
                         "--height 520 --out '" + Path("wide") + "' > /dev/null")
                            .c_str()),
            0);
  const std::string wide = "--config smoke --train-maps wide --set generated_fraction=0 ";
  auto r = Run(wide + "--eval-maps '' --out p.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "lattice_spacing")) << r.err;
  EXPECT_TRUE(Contains(r.err, "--set observation=scale_free")) << r.err;
  r = Run(wide +
          "--set observation=scale_free --eval-maps wide --set eval_maps=1 "
          "--set eval_interval_episodes=2 --max-episodes 2 --out s.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int evals = 0;
  for (const auto& row : CsvRows(Path("s.csv"))) evals += row[0] == "eval";
  EXPECT_GE(evals, 1);
  // large_map_expert takes over on maps of another size: another planner's
  // warm-start episodes, another mean length.
  const auto warm_start = [](const std::string& out) {
    const size_t at = out.find("warm start:");
    return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
  };
  const std::string scale_free = wide + "--set observation=scale_free --eval-maps '' ";
  const auto own = Run(scale_free + "--hours 1e-9 --out a.ariadne");
  const auto nearest =
      Run(scale_free + "--set large_map_expert=nearest --hours 1e-9 --out b.ariadne");
  ASSERT_EQ(own.exit_code, 0) << own.err;
  ASSERT_EQ(nearest.exit_code, 0) << nearest.err;
  EXPECT_NE(warm_start(own.out), "");
  EXPECT_NE(warm_start(own.out), warm_start(nearest.out));
  r = Run(scale_free + "--set large_map_expert=bogus --out c.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "large_map_expert 'bogus'")) << r.err;
}

TEST_F(TrainCliTest, BadInputGetsAMessageAndExitTwo) {
  auto r = Run("--config huge --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--config"));
  r = Run(std::string(kQuick) + "--out m.ariadne --threads 0");
  EXPECT_EQ(r.exit_code, 2);
  std::filesystem::create_directories(Path("empty"));
  r = Run("--config smoke --train-maps empty --eval-maps '' --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "has no .png maps")) << r.err;
  r = Run("--config smoke --train-maps missing --out m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "not a directory")) << r.err;
  std::ofstream(Path("junk.ckpt")) << "not a checkpoint";
  r = Run(std::string(kQuick) + "--out m.ariadne --resume junk.ckpt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "not an ariadne-train checkpoint")) << r.err;
  r = Run(std::string(kQuick) + "--out m.ariadne --resume nowhere.ckpt");
  EXPECT_EQ(r.exit_code, 2);
  // A checkpoint of another configuration.
  r = Run(std::string(kQuick) + "--max-episodes 1 --out s.ariadne --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run("--config fast --train-maps '' --eval-maps '' --out f.ariadne --resume s.ariadne.ckpt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "was made with config 'smoke'")) << r.err;

  // Outputs are checked before any work: an unwritable folder, two outputs
  // that are one file, an output that is an input.
  r = Run(std::string(kQuick) + "--out u.ariadne --log " + Path("missing/dir/u.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--log")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("u.ariadne.ckpt")));
  r = Run(std::string(kQuick) + "--out u.ariadne --log same.txt --curve same.txt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--curve")) << r.err;
  r = Run(std::string(kQuick) + "--init s.ariadne --out s.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--init")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("u.ariadne.ckpt")));
}

}  // namespace
}  // namespace ariadne::trainer
