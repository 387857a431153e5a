#include "trainer/checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

TEST(CheckpointTest, RoundTripsTheWholeLearntState) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  sac.state().policy[5] = 0.25f;
  sac.state().critic2_adam.first_moment()[7] = -1.5f;
  sac.state().critic2_adam.set_steps(41);
  sac.state().log_alpha[0] = -1.25f;
  sac.set_iterations(1060);  // SAC's 960 and the warm start's 100 critic fits.
  Checkpoint written;
  written.config_name = "smoke";
  written.config_json = "{}";
  written.seed = 17;
  written.progress = {120, 4000, 960, 33.5, true, 1234.5};
  written.rng = "123 456";
  const std::string path = TempPath("round_trip.ckpt");
  std::string error;
  ASSERT_TRUE(WriteCheckpoint(path, written, sac, &error)) << error;
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  DiscreteSac restored(Small(), SacConfig{}, 99);  // Other weights until read.
  Checkpoint read;
  ASSERT_TRUE(ReadCheckpoint(path, "smoke", &read, &restored, &error)) << error;
  EXPECT_EQ(read.config_name, "smoke");
  EXPECT_EQ(read.seed, 17u);
  EXPECT_EQ(read.progress.episodes, 120);
  EXPECT_EQ(read.progress.iterations, 960);
  EXPECT_TRUE(read.progress.clone_done);
  EXPECT_EQ(read.progress.best_eval_length, 1234.5);
  EXPECT_EQ(read.rng, "123 456");
  EXPECT_EQ(restored.state().policy, sac.state().policy);
  EXPECT_EQ(restored.state().critic1, sac.state().critic1);
  EXPECT_EQ(restored.state().target2, sac.state().target2);
  EXPECT_EQ(restored.state().critic2_adam.first_moment(), sac.state().critic2_adam.first_moment());
  EXPECT_EQ(restored.state().critic2_adam.steps(), 41);
  EXPECT_EQ(restored.state().log_alpha[0], -1.25f);
  EXPECT_EQ(restored.iterations(), 1060);
}

TEST(CheckpointTest, ReadsTheOlderFormat) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  Checkpoint c;
  c.config_name = "smoke";
  c.config_json = "{}";
  c.progress.episodes = 7;
  c.progress.best_eval_length = 900.0;
  const std::string path = TempPath("v1.ckpt");
  std::string error;
  ASSERT_TRUE(WriteCheckpoint(path, c, sac, &error)) << error;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(model_io::ReadFileBytes(path, &bytes, &error));
  // Format 1: its own magic line, no best_eval_length (after the name, the
  // JSON, the seed, four counters, clone_done and SAC's iteration count).
  bytes[19] = '1';
  const size_t best_at = 21 + (8 + 5) + (8 + 2) + 8 * 7;
  bytes.erase(bytes.begin() + best_at, bytes.begin() + best_at + 8);
  ASSERT_TRUE(model_io::WriteFileBytes(path, bytes, &error));
  Checkpoint read;
  ASSERT_TRUE(ReadCheckpoint(path, "smoke", &read, &sac, &error)) << error;
  EXPECT_EQ(read.progress.episodes, 7);
  EXPECT_EQ(read.progress.best_eval_length, 1e300);  // Unknown: the default.
  bytes[19] = '3';  // A newer format than this trainer knows.
  ASSERT_TRUE(model_io::WriteFileBytes(path, bytes, &error));
  EXPECT_FALSE(ReadCheckpoint(path, "smoke", &read, &sac, &error));
}

TEST(CheckpointTest, RejectsForeignTruncatedAndMismatchedFiles) {
  DiscreteSac sac(Small(), SacConfig{}, 3);
  const std::string path = TempPath("bad.ckpt");
  std::string error;
  Checkpoint c;
  c.config_name = "smoke";
  ASSERT_TRUE(WriteCheckpoint(path, c, sac, &error)) << error;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(model_io::ReadFileBytes(path, &bytes, &error));

  Checkpoint read;
  // Truncated anywhere.
  for (const size_t keep : {size_t(10), bytes.size() / 2, bytes.size() - 1}) {
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + keep);
    ASSERT_TRUE(model_io::WriteFileBytes(path, cut, &error));
    EXPECT_FALSE(ReadCheckpoint(path, "smoke", &read, &sac, &error)) << keep;
  }
  // Not a checkpoint.
  ASSERT_TRUE(model_io::WriteFileBytes(path, std::vector<uint8_t>(200, 'x'), &error));
  EXPECT_FALSE(ReadCheckpoint(path, "smoke", &read, &sac, &error));
  EXPECT_NE(error.find("not an ariadne-train checkpoint"), std::string::npos) << error;
  // Another network's sizes.
  ASSERT_TRUE(model_io::WriteFileBytes(path, bytes, &error));
  NetworkConfig other = Small();
  other.feed_forward_dim = 48;
  DiscreteSac different(other, SacConfig{}, 3);
  EXPECT_FALSE(ReadCheckpoint(path, "smoke", &read, &different, &error));
  EXPECT_NE(error.find("network sizes"), std::string::npos) << error;
  EXPECT_FALSE(ReadCheckpoint(path, "fast", &read, &sac, &error));
  EXPECT_NE(error.find("was made with config 'smoke'"), std::string::npos) << error;
  // A length field that claims more than the file holds.
  std::vector<uint8_t> huge = bytes;
  const size_t length_at = 21;  // Right after the magic line: the config name's length.
  for (int i = 0; i < 8; ++i) huge[length_at + i] = 0xff;
  ASSERT_TRUE(model_io::WriteFileBytes(path, huge, &error));
  EXPECT_FALSE(ReadCheckpoint(path, "smoke", &read, &sac, &error));
  EXPECT_FALSE(ReadCheckpoint(TempPath("missing.ckpt"), "smoke", &read, &sac, &error));
  // A directory where the checkpoint belongs is refused by name, not read.
  const std::string folder = TempPath("folder.ckpt");
  std::filesystem::create_directories(folder);
  EXPECT_FALSE(ReadCheckpoint(folder, "smoke", &read, &sac, &error));
  EXPECT_EQ(error, "cannot read " + folder + ": not a regular file");
}

}  // namespace
}  // namespace ariadne::trainer
