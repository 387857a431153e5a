// BuildModelFile's checks, the weight manifest reader, the published
// initialisation and the size inference.
#include "model_io/model_writer.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ariadne/schema/model_generated.h"
#include "tests/test_paths.h"

namespace ariadne::model_io {
namespace {

NetworkConfig SmallConfig() {
  NetworkConfig c;
  c.embedding_dim = 16;
  c.heads = 2;
  c.encoder_layers = 1;
  c.decoder_layers = 1;
  c.feed_forward_dim = 32;
  return c;
}

// BuildModelFile's message for `policy` (empty when it succeeds).
std::string BuildError(const std::vector<NamedTensor>& policy,
                       const NetworkConfig& config = SmallConfig()) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (BuildModelFile(config, ObservationConfig{}, 80, policy, {}, Provenance{}, &bytes, &error)) {
    return "";
  }
  return error;
}

TEST(ModelWriterTest, BuildsAFileThatLoadsWithTheProvenance) {
  const NetworkConfig config = SmallConfig();
  std::vector<NamedTensor> policy = InitTensors(config, NetworkRole::kPolicy, 1);
  // Any order in, state_dict order out.
  std::swap(policy.front(), policy.back());
  Provenance provenance;
  provenance.trainer_version = "test";
  provenance.config = "{\"lr\": 1e-5}";
  provenance.seed = 5;
  provenance.steps = 1234;
  provenance.created = "2024-01-02T03:04:05Z";
  provenance.data = "maps";
  provenance.evaluation = "none";
  provenance.source = "unit test";
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(BuildModelFile(config, ObservationConfig{}, 80, policy,
                             InitTensors(config, NetworkRole::kCritic, 1), provenance, &bytes,
                             &error))
      << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_EQ(model.network(), config);
  EXPECT_TRUE(model.has_critic());
  const auto* fb = schema::GetModel(bytes.data());  // Verified by Load().
  EXPECT_EQ(fb->policy()->Get(0)->name()->str(), "initial_embedding.weight");
  EXPECT_EQ(fb->provenance()->config()->str(), provenance.config);
  EXPECT_EQ(fb->provenance()->steps(), 1234u);
  EXPECT_EQ(fb->provenance()->created()->str(), provenance.created);
  EXPECT_EQ(fb->provenance()->source()->str(), "unit test");
}

// Every setting of both configs, each away from its default, reads back as
// written (schema/config_fields.h is the one list both sides expand).
TEST(ModelWriterTest, EverySettingSurvivesTheFile) {
  NetworkConfig network;
  network.embedding_dim = 24;
  network.heads = 3;
  network.encoder_layers = 2;
  network.decoder_layers = 2;
  network.feed_forward_dim = 40;
  network.k = 12;
  network.max_nodes = 200;
  network.tanh_clip = 7.5f;
  ObservationConfig observation;
  observation.map_width = 320;
  observation.map_height = 240;
  observation.frontier_downsample = 2;
  observation.frontier_min_unknown = 1;
  observation.frontier_max_unknown = 6;
  observation.lattice_cols = 20;
  observation.lattice_rows = 15;
  observation.k = 12;
  observation.max_nodes = 301;
  observation.utility_range = 50;
  observation.utility_rule = UtilityRule::kExact;
  observation.utility_update_radius = 120;
  observation.utility_update_range = 40;
  observation.utility_zero_threshold = 1;
  observation.coord_scale = 320.0f;
  observation.utility_scale = 25.0f;
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(BuildModelFile(network, observation, 60,
                             InitTensors(network, NetworkRole::kPolicy, 1), {}, Provenance{},
                             &bytes, &error))
      << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_EQ(model.network(), network);
  EXPECT_EQ(model.observation_config(), observation);
  EXPECT_EQ(schema::GetModel(bytes.data())->observation()->sensor_range(), 60);
}

TEST(ModelWriterTest, NamesTheTensorThatIsWrong) {
  const NetworkConfig config = SmallConfig();
  const std::vector<NamedTensor> good = InitTensors(config, NetworkRole::kPolicy, 1);
  EXPECT_EQ(BuildError(good), "");

  std::vector<NamedTensor> bad = good;
  bad.erase(bad.begin() + 5);
  EXPECT_EQ(BuildError(bad),
            "policy tensor 'encoder.layers.0.multiHeadAttention.w_key' is missing");

  bad = good;
  bad.push_back(good[0]);
  EXPECT_EQ(BuildError(bad), "policy tensor 'initial_embedding.weight' appears twice");

  bad = good;
  bad.push_back(good[0]);
  bad.back().name = "value_head.weight";
  EXPECT_EQ(BuildError(bad),
            "policy tensor 'value_head.weight' is not part of the network (it has 30 tensors)");

  bad = good;
  bad[0].shape = {4, 16};
  EXPECT_EQ(
      BuildError(bad),
      "policy tensor 'initial_embedding.weight' has shape [4, 16], the network needs [16, 4]");

  bad = good;
  bad[1].data.pop_back();
  EXPECT_EQ(BuildError(bad),
            "policy tensor 'initial_embedding.bias' has 15 values, its shape needs 16");

  bad = good;
  bad[2].data[3] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(BuildError(bad),
            "policy tensor 'current_embedding.weight' holds a NaN or infinite value");

  NetworkConfig invalid = config;
  invalid.heads = 5;
  EXPECT_EQ(BuildError(good, invalid), "network embedding_dim must be a multiple of heads");
}

TEST(ModelWriterTest, InitIsThePublishedInitialisation) {
  const NetworkConfig config;
  const std::vector<NamedTensor> a = InitTensors(config, NetworkRole::kPolicy, 3);
  const std::vector<NamedTensor> b = InitTensors(config, NetworkRole::kPolicy, 3);
  const std::vector<NamedTensor> other = InitTensors(config, NetworkRole::kPolicy, 4);
  const std::vector<NamedTensor> critic = InitTensors(config, NetworkRole::kCritic, 3);
  ASSERT_EQ(a.size(), 90u);
  EXPECT_EQ(a[0].data, b[0].data);
  EXPECT_NE(a[0].data, other[0].data);
  // The critic's shared layers do not repeat the policy's values.
  EXPECT_EQ(critic[0].name, a[0].name);
  EXPECT_NE(critic[0].data, a[0].data);

  for (const NamedTensor& t : a) {
    float lo = 0.0f;
    float hi = 0.0f;
    double sum = 0.0;
    for (const float v : t.data) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      sum += v;
    }
    if (t.name.ends_with("normalizer.weight")) {
      EXPECT_EQ(lo, 0.0f);
      EXPECT_EQ(hi, 1.0f);
      EXPECT_EQ(sum, double(t.data.size())) << t.name;
      continue;
    }
    if (t.name.ends_with("normalizer.bias")) {
      EXPECT_EQ(sum, 0.0) << t.name;
      continue;
    }
    // Attention: 1/sqrt(last dim); nn.Linear weight and bias: 1/sqrt(in).
    int64_t n = t.shape.back();
    if (t.name.starts_with("initial_embedding.")) n = 4;
    if (t.name.starts_with("current_embedding.")) n = 256;
    if (t.name.find("feedForward.0.") != std::string::npos) n = 128;
    if (t.name.find("feedForward.2.") != std::string::npos) n = 512;
    const float bound = 1.0f / std::sqrt(float(n));
    EXPECT_GE(lo, -bound) << t.name;
    EXPECT_LE(hi, bound) << t.name;
    // Uniform: the extremes come close to the bound for any tensor of 100+ values.
    if (t.data.size() >= 100) {
      EXPECT_LT(lo, -0.9f * bound) << t.name;
      EXPECT_GT(hi, 0.9f * bound) << t.name;
    }
  }
}

TEST(ModelWriterTest, InfersTheSizesFromAStateDict) {
  NetworkConfig config = SmallConfig();
  config.encoder_layers = 3;
  NetworkConfig inferred;
  std::string error;
  ASSERT_TRUE(InferNetworkConfig(InitTensors(config, NetworkRole::kCritic, 1), &inferred, &error))
      << error;
  EXPECT_EQ(inferred, config);
  EXPECT_FALSE(InferNetworkConfig({}, &inferred, &error));
  EXPECT_EQ(error,
            "the state_dict has no 'initial_embedding.weight' (not an ARiADNE PolicyNet or QNet)");
}

TEST(ModelWriterTest, ReadsTheFixtureManifests) {
  const std::filesystem::path dir = testing::ReferenceDir();
  if (!std::filesystem::exists(dir / "policy_weights.json")) {
    GTEST_SKIP() << "no reference fixtures at " << dir;
  }
  std::vector<NamedTensor> policy;
  std::string error;
  ASSERT_TRUE(ReadWeightsManifest((dir / "policy_weights.json").string(), &policy, &error))
      << error;
  ASSERT_EQ(policy.size(), 90u);
  EXPECT_EQ(policy[4].name, "encoder.layers.0.multiHeadAttention.w_query");
  EXPECT_EQ(policy[4].shape, (std::vector<int64_t>{8, 128, 16}));
  EXPECT_EQ(policy[4].data.size(), 8u * 128 * 16);
  NetworkConfig inferred;
  ASSERT_TRUE(InferNetworkConfig(policy, &inferred, &error)) << error;
  EXPECT_EQ(inferred, NetworkConfig{});

  EXPECT_FALSE(ReadWeightsManifest((dir / "network_cases.json").string(), &policy, &error));
  EXPECT_TRUE(policy.empty());
  EXPECT_FALSE(ReadWeightsManifest((dir / "absent.json").string(), &policy, &error));
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / ("model_writer_test_" + name)).string();
}

TEST(ModelWriterTest, ReadFileBytesRefusesWhatIsNotARegularFileOfSaneSize) {
  std::vector<uint8_t> bytes{1, 2, 3};
  std::string error;
  const std::string missing = TempPath("missing.bin");
  EXPECT_FALSE(ReadFileBytes(missing, &bytes, &error));
  EXPECT_EQ(error, "cannot open " + missing + ": no such file");
  EXPECT_TRUE(bytes.empty());

  const std::string folder = TempPath("folder.ariadne");
  std::filesystem::create_directories(folder);
  EXPECT_FALSE(ReadFileBytes(folder, &bytes, &error));
  EXPECT_EQ(error, "cannot read " + folder + ": not a regular file");
  // A device never ends: reading it whole would exhaust memory.
  EXPECT_FALSE(ReadFileBytes("/dev/zero", &bytes, &error));
  EXPECT_EQ(error, "cannot read /dev/zero: not a regular file");

  // A sparse file one byte over the limit takes no disk space.
  const std::string huge = TempPath("huge.ariadne");
  std::ofstream{huge};
  std::filesystem::resize_file(huge, kMaxInputFileBytes + 1);
  EXPECT_FALSE(ReadFileBytes(huge, &bytes, &error));
  EXPECT_EQ(error, "cannot read " + huge + ": 1073741825 bytes, more than the 1073741824 accepted");
  std::filesystem::remove(huge);

  Model model;
  EXPECT_FALSE(LoadModelFile(folder, &bytes, &model, &error));
  EXPECT_EQ(error, "cannot read " + folder + ": not a regular file");
  EXPECT_FALSE(model.loaded());
}

TEST(ModelWriterTest, ManifestReaderRefusesFoldersAndOverflowingShapes) {
  std::vector<NamedTensor> tensors;
  std::string error;
  const std::string folder = TempPath("folder.json");
  std::filesystem::create_directories(folder);
  EXPECT_FALSE(ReadWeightsManifest(folder, &tensors, &error));
  EXPECT_EQ(error, "cannot read " + folder + ": not a regular file");

  // 2^31 * 2^31 * 2^31 * 8 wraps to 0 in 64 bits: a product computed
  // unchecked would take the tensor for an empty one inside the file.
  const std::string json = TempPath("overflow.json");
  std::ofstream(json) << R"({"dtype": "float32", "total_floats": 1, "tensors": [)"
                      << R"({"name": "w", "shape": [2147483648, 2147483648, 2147483648, 8],)"
                      << R"( "offset_floats": 0}]})";
  std::ofstream(TempPath("overflow.bin"), std::ios::binary).write("\0\0\0\0", 4);
  EXPECT_FALSE(ReadWeightsManifest(json, &tensors, &error));
  EXPECT_EQ(error, json + ": tensor 'w' has a shape whose size overflows");
  EXPECT_TRUE(tensors.empty());
}

// total_floats = 2^62 + 2: times 4 it wraps to the .bin's 8 bytes, so an
// unchecked size check passes and the copy of the tensor at offset 2^62
// reads far outside the file.
TEST(ModelWriterTest, ManifestReaderRefusesATotalWhoseByteSizeWraps) {
  const std::string manifest =
      R"({"dtype": "float32", "total_floats": 4611686018427387906, "tensors": [)"
      R"({"name": "w", "shape": [2], "offset_floats": 4611686018427387904}]})";
  const std::vector<uint8_t> json(manifest.begin(), manifest.end());
  const std::vector<uint8_t> bin(8, 0);
  std::vector<NamedTensor> tensors;
  std::string error;
  EXPECT_FALSE(ReadWeightsManifest(json, bin, "w.json", "w.bin", &tensors, &error));
  EXPECT_EQ(error, "w.bin has 8 bytes, the manifest says 4611686018427387906 floats");
  EXPECT_TRUE(tensors.empty());

  // The file version reads the same bytes and says the same.
  const std::string path = TempPath("wrap.json");
  std::ofstream(path) << manifest;
  std::ofstream(TempPath("wrap.bin"), std::ios::binary).write("\0\0\0\0\0\0\0\0", 8);
  EXPECT_FALSE(ReadWeightsManifest(path, &tensors, &error));
  EXPECT_EQ(error,
            TempPath("wrap.bin") + " has 8 bytes, the manifest says 4611686018427387906 floats");
}

// The in-memory reader takes what the file reader does.
TEST(ModelWriterTest, ManifestReaderReadsBytesInMemory) {
  const std::string manifest =
      R"({"dtype": "float32 little-endian", "total_floats": 3, "tensors": [)"
      R"({"name": "a", "shape": [2], "offset_floats": 0},)"
      R"( {"name": "b", "shape": [], "offset_floats": 2}]})";
  const std::vector<uint8_t> json(manifest.begin(), manifest.end());
  const float values[3] = {1.5f, -2.0f, 4.0f};
  const auto* raw = reinterpret_cast<const uint8_t*>(values);
  const std::vector<uint8_t> bin(raw, raw + sizeof values);
  std::vector<NamedTensor> tensors;
  std::string error;
  ASSERT_TRUE(ReadWeightsManifest(json, bin, "m.json", "m.bin", &tensors, &error)) << error;
  ASSERT_EQ(tensors.size(), 2u);
  EXPECT_EQ(tensors[0].data, (std::vector<float>{1.5f, -2.0f}));
  EXPECT_EQ(tensors[1].data, (std::vector<float>{4.0f}));
}

// A tensor with a zero dimension holds no value (the fuzzer's first find:
// an empty copy from a null pointer).
TEST(ModelWriterTest, ManifestReaderTakesAnEmptyTensor) {
  const std::string manifest = R"({"dtype": "float32", "total_floats": 1, "tensors": [)"
                               R"({"name": "w", "shape": [1], "offset_floats": 0},)"
                               R"( {"name": "e", "shape": [0], "offset_floats": 1}]})";
  const std::vector<uint8_t> json(manifest.begin(), manifest.end());
  const float value = 0.25f;
  const auto* raw = reinterpret_cast<const uint8_t*>(&value);
  const std::vector<uint8_t> bin(raw, raw + sizeof value);
  std::vector<NamedTensor> tensors;
  std::string error;
  ASSERT_TRUE(ReadWeightsManifest(json, bin, "m.json", "m.bin", &tensors, &error)) << error;
  ASSERT_EQ(tensors.size(), 2u);
  EXPECT_TRUE(tensors[1].data.empty());
  EXPECT_EQ(tensors[1].shape, (std::vector<int64_t>{0}));
}

// Counts must be non-negative integers: the fuzzer's second find was a
// total of 4.6e27 that nlohmann converted to uint64 with undefined behaviour.
TEST(ModelWriterTest, ManifestReaderRefusesCountsThatAreNotIntegers) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"("total_floats": 4.6e27, "tensors": [{"name": "w", "shape": [1], "offset_floats": 0}])",
       "total_floats"},
      {R"("total_floats": 1, "tensors": [{"name": "w", "shape": [1], "offset_floats": 1e30}])",
       "offset_floats"},
      {R"("total_floats": 1, "tensors": [{"name": "w", "shape": [1.5], "offset_floats": 0}])",
       "a dimension of 'w'"},
      {R"("total_floats": 1, "tensors": [{"name": "w", "shape": [-1], "offset_floats": 0}])",
       "a dimension of 'w'"},
  };
  const std::vector<uint8_t> bin(4, 0);
  for (const auto& [fields, named] : cases) {
    const std::string manifest = R"({"dtype": "float32", )" + fields + "}";
    const std::vector<uint8_t> json(manifest.begin(), manifest.end());
    std::vector<NamedTensor> tensors;
    std::string error;
    EXPECT_FALSE(ReadWeightsManifest(json, bin, "m.json", "m.bin", &tensors, &error)) << fields;
    EXPECT_NE(error.find(named + " must be a non-negative integer"), std::string::npos) << error;
    EXPECT_TRUE(tensors.empty());
  }
}

}  // namespace
}  // namespace ariadne::model_io
