#include "trainer/checkpoint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "model_io/model_writer.h"

namespace ariadne::trainer {
namespace {

NetworkConfig Small() {
  NetworkConfig c;
  c.embedding_dim = 16;
  c.heads = 2;
  c.encoder_layers = 1;
  c.feed_forward_dim = 32;
  return c;
}

std::string TempPath(const char* name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

// The smoke config with Small()'s network: what the checkpoints here record.
TrainConfig SmokeConfig() {
  TrainConfig c;
  EXPECT_TRUE(TrainConfigByName("smoke", &c));
  c.network = Small();
  return c;
}

Checkpoint SmokeCheckpoint() {
  Checkpoint c;
  c.config_name = "smoke";
  c.config_json = SmokeConfig().ToJson();
  std::ostringstream rng;
  rng << std::mt19937_64(5);
  c.rng = rng.str();
  return c;
}

TEST(CheckpointTest, RoundTripsTheWholeLearntState) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  sac.state().policy[5] = 0.25f;
  sac.state().critic2_adam.first_moment()[7] = -1.5f;
  sac.state().critic2_adam.set_steps(41);
  sac.state().log_alpha[0] = -1.25f;
  sac.set_iterations(1060);  // SAC's 960 and the warm start's 100 critic fits.
  Checkpoint written = SmokeCheckpoint();
  written.seed = 17;
  written.progress = {120, 4000, 960, 33.5, true, 1234.5};
  const std::string path = TempPath("round_trip.ckpt");
  std::string error;
  ASSERT_TRUE(WriteCheckpoint(path, written, sac, &error)) << error;
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  DiscreteSac restored(Small(), SacConfig{}, 99);  // Other weights until read.
  Checkpoint read;
  ASSERT_TRUE(ReadCheckpoint(path, SmokeConfig(), &read, &restored, &error)) << error;
  EXPECT_EQ(read.config_name, "smoke");
  EXPECT_EQ(read.seed, 17u);
  EXPECT_EQ(read.progress.episodes, 120);
  EXPECT_EQ(read.progress.iterations, 960);
  EXPECT_TRUE(read.progress.clone_done);
  EXPECT_EQ(read.progress.best_eval_length, 1234.5);
  EXPECT_EQ(read.rng, written.rng);
  EXPECT_EQ(restored.state().policy, sac.state().policy);
  EXPECT_EQ(restored.state().critic1, sac.state().critic1);
  EXPECT_EQ(restored.state().target2, sac.state().target2);
  EXPECT_EQ(restored.state().critic2_adam.first_moment(), sac.state().critic2_adam.first_moment());
  EXPECT_EQ(restored.state().critic2_adam.steps(), 41);
  EXPECT_EQ(restored.state().log_alpha[0], -1.25f);
  EXPECT_EQ(restored.iterations(), 1060);
}

TEST(CheckpointTest, RefusesAFileThatIsNotWhole) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  const std::string path = TempPath("bad.ckpt");
  std::string error;
  ASSERT_TRUE(WriteCheckpoint(path, SmokeCheckpoint(), sac, &error)) << error;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(model_io::ReadFileBytes(path, &bytes, &error));
  Checkpoint read;
  ASSERT_TRUE(ReadCheckpoint(path, SmokeConfig(), &read, &sac, &error)) << error;
  // Truncated anywhere.
  for (const size_t keep : {size_t(10), size_t(25), bytes.size() / 2, bytes.size() - 1}) {
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + keep);
    ASSERT_TRUE(model_io::WriteFileBytes(path, cut, &error));
    EXPECT_FALSE(ReadCheckpoint(path, SmokeConfig(), &read, &sac, &error)) << keep;
  }
  // One byte changed anywhere: in a length field, a counter, a weight.
  for (const size_t at : {size_t(21), size_t(200), bytes.size() / 2, bytes.size() - 9}) {
    std::vector<uint8_t> flipped = bytes;
    flipped[at] ^= 0x40;
    ASSERT_TRUE(model_io::WriteFileBytes(path, flipped, &error));
    EXPECT_FALSE(ReadCheckpoint(path, SmokeConfig(), &read, &sac, &error)) << at;
    EXPECT_NE(error.find("checksum"), std::string::npos) << error;
  }
  // An older format (no checksum), and a file that is no checkpoint.
  std::vector<uint8_t> older = bytes;
  older[19] = '2';
  ASSERT_TRUE(model_io::WriteFileBytes(path, older, &error));
  EXPECT_FALSE(ReadCheckpoint(path, SmokeConfig(), &read, &sac, &error));
  EXPECT_NE(error.find("another format"), std::string::npos) << error;
  ASSERT_TRUE(model_io::WriteFileBytes(path, std::vector<uint8_t>(200, 'x'), &error));
  EXPECT_FALSE(ReadCheckpoint(path, SmokeConfig(), &read, &sac, &error));
  EXPECT_NE(error.find("not an ariadne-train checkpoint"), std::string::npos) << error;
  EXPECT_FALSE(ReadCheckpoint(TempPath("missing.ckpt"), SmokeConfig(), &read, &sac, &error));
  // A directory where the checkpoint belongs is refused by name, not read.
  const std::string folder = TempPath("folder.ckpt");
  std::filesystem::create_directories(folder);
  EXPECT_FALSE(ReadCheckpoint(folder, SmokeConfig(), &read, &sac, &error));
  EXPECT_EQ(error, "cannot read " + folder + ": not a regular file");
}

TEST(CheckpointTest, RefusesAnotherConfigurationNamingTheFields) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  const std::string path = TempPath("config.ckpt");
  std::string error;
  ASSERT_TRUE(WriteCheckpoint(path, SmokeCheckpoint(), sac, &error)) << error;
  Checkpoint read;
  TrainConfig fast;
  ASSERT_TRUE(TrainConfigByName("fast", &fast));
  EXPECT_FALSE(ReadCheckpoint(path, fast, &read, &sac, &error));
  EXPECT_NE(error.find("was made with config 'smoke'"), std::string::npos) << error;
  TrainConfig changed = SmokeConfig();
  changed.sac.batch_size = 17;
  changed.label_fraction = 0.5;
  EXPECT_FALSE(ReadCheckpoint(path, changed, &read, &sac, &error));
  EXPECT_NE(error.find("sac.batch_size: 16 -> 17"), std::string::npos) << error;
  EXPECT_NE(error.find("label_fraction: 0.05 -> 0.5"), std::string::npos) << error;
  EXPECT_EQ(error.find("replay_capacity"), std::string::npos) << error;
  // Another network's sizes.
  NetworkConfig other = Small();
  other.feed_forward_dim = 48;
  DiscreteSac different(other, SacConfig{}, 3);
  EXPECT_FALSE(ReadCheckpoint(path, SmokeConfig(), &read, &different, &error));
  EXPECT_NE(error.find("network sizes"), std::string::npos) << error;
}

// A whole file whose writer was not sane: every counter is range-checked and
// the generator's state must parse.
TEST(CheckpointTest, RefusesCountersOutOfRange) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  const std::string path = TempPath("range.ckpt");
  const auto refused = [&](const Checkpoint& c, const DiscreteSac& s, const char* what) {
    std::string error;
    EXPECT_TRUE(WriteCheckpoint(path, c, s, &error)) << error;
    Checkpoint read;
    DiscreteSac into(Small(), SacConfig{}, 3);
    EXPECT_FALSE(ReadCheckpoint(path, SmokeConfig(), &read, &into, &error)) << what;
    EXPECT_NE(error.find(what), std::string::npos) << error;
  };
  Checkpoint c = SmokeCheckpoint();
  c.progress.episodes = -3;
  refused(c, sac, "episodes is out of range");
  c = SmokeCheckpoint();
  c.progress.iterations = int64_t(1) << 62;
  refused(c, sac, "iterations is out of range");
  c = SmokeCheckpoint();
  c.progress.seconds = std::nan("");
  refused(c, sac, "training time");
  c = SmokeCheckpoint();
  c.progress.best_eval_length = std::nan("");
  refused(c, sac, "best evaluation length");
  c = SmokeCheckpoint();
  c.rng = "12 not a generator";
  refused(c, sac, "random generator");
  DiscreteSac hot(Small(), SacConfig{}, 3);
  hot.state().log_alpha[0] = INFINITY;
  refused(SmokeCheckpoint(), hot, "temperature");
  hot.state().log_alpha[0] = 0.0f;
  hot.state().policy_adam.set_steps(-1);
  refused(SmokeCheckpoint(), hot, "step count");
}

}  // namespace
}  // namespace ariadne::trainer
