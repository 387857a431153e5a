// Model::Load on good and bad model files: each kind of damage is rejected
// with its own message, and a good file's weights are read in place.
#include "ariadne/model.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ariadne/schema/model_generated.h"
#include "tests/test_paths.h"
#include "model_io/model_writer.h"

namespace ariadne {
namespace {

using model_io::NamedTensor;

// Small sizes keep the files a few tens of kilobytes; the rules are the same.
NetworkConfig SmallConfig() {
  NetworkConfig c;
  c.embedding_dim = 16;
  c.heads = 2;
  c.encoder_layers = 2;
  c.decoder_layers = 1;
  c.feed_forward_dim = 32;
  return c;
}

std::vector<uint8_t> BuildModel(const NetworkConfig& config, bool with_critic = true) {
  model_io::Provenance provenance;
  provenance.source = "init seed 7";
  provenance.seed = 7;
  std::vector<uint8_t> bytes;
  std::string error;
  const std::vector<NamedTensor> critic =
      with_critic ? model_io::InitTensors(config, NetworkRole::kCritic, 7)
                  : std::vector<NamedTensor>{};
  EXPECT_TRUE(model_io::BuildModelFile(config, ObservationConfig{}, 80,
                                    model_io::InitTensors(config, NetworkRole::kPolicy, 7), critic,
                                    provenance, &bytes, &error))
      << error;
  return bytes;
}

// The checksum of `model`'s tensors as Load() computes it.
uint64_t Checksum(const schema::ModelT& model) {
  uint64_t checksum = WeightsChecksum({});
  for (const auto& t : model.policy) checksum = WeightsChecksum(t->data, checksum);
  for (const auto& t : model.critic) checksum = WeightsChecksum(t->data, checksum);
  return checksum;
}

// Unpacks `bytes`, applies `edit`, fixes the checksum unless `keep_checksum`,
// and packs the result again.
std::vector<uint8_t> Edit(const std::vector<uint8_t>& bytes,
                          const std::function<void(schema::ModelT*)>& edit,
                          bool keep_checksum = false) {
  std::unique_ptr<schema::ModelT> model(schema::GetModel(bytes.data())->UnPack());
  edit(model.get());
  if (!keep_checksum) model->checksum = Checksum(*model);
  flatbuffers::FlatBufferBuilder builder;
  builder.ForceDefaults(true);
  schema::FinishModelBuffer(builder, schema::Model::Pack(builder, model.get()));
  return {builder.GetBufferPointer(), builder.GetBufferPointer() + builder.GetSize()};
}

// Byte offset in `bytes` of the data of policy tensor `index`.
size_t PolicyDataOffset(const std::vector<uint8_t>& bytes, int index) {
  const schema::Model* model = schema::GetModel(bytes.data());
  return static_cast<size_t>(model->policy()->Get(index)->data()->data() - bytes.data());
}

// Expects Load() to fail with exactly `message`, leaving the model unloaded.
void ExpectRejected(std::span<const uint8_t> bytes, const std::string& message,
                    const std::string& tensor = "") {
  Model model;
  const Status s = model.Load(bytes);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(std::string(s.message()), message);
  EXPECT_EQ(std::string(model.failed_tensor()), tensor);
  EXPECT_FALSE(model.loaded());
}

// The name of tensor `index` of `role` in a SmallConfig() model.
std::string TensorName(NetworkRole role, int index) {
  TensorSpec spec;
  EXPECT_TRUE(ExpectedTensor(SmallConfig(), role, index, &spec).ok());
  return spec.name;
}

TEST(ModelTest, LoadsThePublishedSizesAndReadsWeightsInPlace) {
  const NetworkConfig config;
  const std::vector<uint8_t> bytes = BuildModel(config);
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_TRUE(model.loaded());
  EXPECT_EQ(model.network(), config);
  EXPECT_EQ(model.observation_config(), ObservationConfig{});
  EXPECT_EQ(model.sensor_range(), 80);
  EXPECT_TRUE(model.has_critic());
  const schema::Model* fb = schema::GetModel(bytes.data());  // Verified by Load().
  // The published setting needs nothing of version 2: the file says 1.
  EXPECT_EQ(fb->schema_version(), 1u);
  EXPECT_EQ(fb->observation()->sensor_range(), 80);
  EXPECT_EQ(fb->provenance()->source()->str(), "init seed 7");

  const TensorView w =
      model.tensor(NetworkRole::kPolicy, "encoder.layers.5.multiHeadAttention.w_out");
  ASSERT_NE(w.data, nullptr);
  EXPECT_EQ(w.rank, 3);
  EXPECT_EQ(w.shape[0], 8);
  EXPECT_EQ(w.shape[1], 16);
  EXPECT_EQ(w.shape[2], 128);
  EXPECT_EQ(w.size(), size_t{8 * 16 * 128});
  // In place: the view points into the caller's bytes, at the schema's
  // 16-byte alignment from the buffer's start (the buffer itself is as
  // aligned as operator new makes it: 16 bytes on x86-64, 8 on armhf).
  const auto* w_bytes = reinterpret_cast<const uint8_t*>(w.data);
  EXPECT_EQ((w_bytes - bytes.data()) % 16, 0);
  EXPECT_GE(reinterpret_cast<const uint8_t*>(w.data), bytes.data());
  EXPECT_LT(reinterpret_cast<const uint8_t*>(w.data), bytes.data() + bytes.size());

  const std::vector<NamedTensor> init = model_io::InitTensors(config, NetworkRole::kCritic, 7);
  const TensorView q = model.tensor(NetworkRole::kCritic, "q_values_layer.weight");
  ASSERT_EQ(q.size(), init[init.size() - 2].data.size());
  EXPECT_EQ(std::memcmp(q.data, init[init.size() - 2].data.data(), q.size() * sizeof(float)), 0);

  const TensorView absent = model.tensor(NetworkRole::kPolicy, "q_values_layer.weight");
  EXPECT_EQ(absent.data, nullptr);
  EXPECT_EQ(absent.size(), 0u);
}

TEST(ModelTest, ExpectedTensorsAreThePublishedStateDicts) {
  const std::filesystem::path dir = testing::ReferenceDir();
  if (!std::filesystem::exists(dir / "policy_weights.json")) {
    GTEST_SKIP() << "no reference fixtures at " << dir;
  }
  for (const auto& [role, file] : {std::pair{NetworkRole::kPolicy, "policy_weights.json"},
                                   std::pair{NetworkRole::kCritic, "critic_weights.json"}}) {
    std::ifstream in(dir / file);
    const nlohmann::json manifest = nlohmann::json::parse(in);
    const nlohmann::json& tensors = manifest.at("tensors");
    const NetworkConfig config;
    ASSERT_EQ(ExpectedTensorCount(config, role), static_cast<int>(tensors.size())) << file;
    for (int i = 0; i < static_cast<int>(tensors.size()); ++i) {
      TensorSpec spec;
      ASSERT_TRUE(ExpectedTensor(config, role, i, &spec).ok());
      EXPECT_EQ(std::string(spec.name), tensors[i].at("name").get<std::string>())
          << file << " " << i;
      EXPECT_EQ(std::vector<int32_t>(spec.shape, spec.shape + spec.rank),
                tensors[i].at("shape").get<std::vector<int32_t>>())
          << spec.name;
    }
  }
}

TEST(ModelTest, ExpectedTensorChecksItsArguments) {
  TensorSpec spec;
  const NetworkConfig config;
  const int count = ExpectedTensorCount(config, NetworkRole::kPolicy);
  EXPECT_EQ(count, 90);
  EXPECT_EQ(ExpectedTensor(config, NetworkRole::kPolicy, count, &spec).code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ExpectedTensor(config, NetworkRole::kPolicy, -1, &spec).code(),
            StatusCode::kOutOfRange);
  NetworkConfig bad;
  bad.heads = 3;
  EXPECT_EQ(ExpectedTensorCount(bad, NetworkRole::kPolicy), 0);
  EXPECT_STREQ(ExpectedTensor(bad, NetworkRole::kPolicy, 0, &spec).message(),
               "network embedding_dim must be a multiple of heads");
}

TEST(ModelTest, NetworkConfigValidateNamesTheField) {
  EXPECT_TRUE(NetworkConfig{}.Validate().ok());
  const auto message = [](const std::function<void(NetworkConfig*)>& edit) {
    NetworkConfig c;
    edit(&c);
    return std::string(c.Validate().message());
  };
  EXPECT_EQ(message([](NetworkConfig* c) { c->embedding_dim = 0; }),
            "network embedding_dim must be in [1, 4096]");
  EXPECT_EQ(message([](NetworkConfig* c) { c->heads = 0; }),
            "network heads must be in [1, embedding_dim]");
  EXPECT_EQ(message([](NetworkConfig* c) { c->decoder_layers = 0; }),
            "network decoder_layers must be in [1, 64]");
  EXPECT_EQ(message([](NetworkConfig* c) { c->k = 1; }), "network k must be in [2, 255]");
  EXPECT_EQ(message([](NetworkConfig* c) { c->tanh_clip = std::nanf(""); }),
            "network tanh_clip must be in (0, 1e6]");
}

TEST(ModelTest, WeightsChecksumIsChainedFnv1a) {
  const uint8_t a[] = {'a'};
  const uint8_t ab[] = {'a', 'b'};
  EXPECT_EQ(WeightsChecksum({}), 0xcbf29ce484222325ull);
  EXPECT_EQ(WeightsChecksum(a), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(WeightsChecksum(ab), WeightsChecksum(std::span(ab).subspan(1), WeightsChecksum(a)));
}

TEST(ModelTest, OlderOrEqualSchemaVersionIsAccepted) {
  std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  for (uint32_t version = 0; version <= kModelSchemaVersion; ++version) {
    ASSERT_TRUE(schema::GetMutableModel(bytes.data())->mutate_schema_version(version));
    Model model;
    EXPECT_TRUE(model.Load(bytes).ok()) << version;
  }
}

TEST(ModelTest, RejectsNewerSchemaVersion) {
  std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  ASSERT_TRUE(
      schema::GetMutableModel(bytes.data())->mutate_schema_version(kModelSchemaVersion + 1));
  ExpectRejected(bytes, "model schema_version is newer than this runtime supports");
}

TEST(ModelTest, RejectsEmptyBuffer) { ExpectRejected({}, "model buffer is empty"); }

TEST(ModelTest, RejectsMisalignedBufferAndAcceptsFourByteAlignment) {
  const std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  std::vector<uint8_t> shifted(bytes.size() + 4);
  std::memcpy(shifted.data() + 1, bytes.data(), bytes.size());
  ExpectRejected({shifted.data() + 1, bytes.size()}, "model buffer is not 4-byte aligned");
  std::memcpy(shifted.data() + 4, bytes.data(), bytes.size());
  Model model;
  EXPECT_TRUE(model.Load({shifted.data() + 4, bytes.size()}).ok());
}

TEST(ModelTest, RejectsTruncatedFiles) {
  const std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  for (const size_t size : {size_t{1}, size_t{4}, size_t{7}}) {
    ExpectRejected({bytes.data(), size}, "model buffer is too short to be a model file");
  }
  for (const size_t size :
       {size_t{8}, size_t{64}, bytes.size() / 2, bytes.size() - 100, bytes.size() - 1}) {
    SCOPED_TRACE(size);
    ExpectRejected({bytes.data(), size},
                   "model file is not a valid ariadne model (flatbuffers verification failed)");
  }
  // Every cut rejects, whatever it cuts through.
  for (size_t size = 1; size < bytes.size(); size += 97) {
    Model model;
    EXPECT_FALSE(model.Load({bytes.data(), size}).ok()) << size;
  }
}

TEST(ModelTest, RejectsTrailingBytesAndLoadsThePlainFile) {
  const std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  Model model;
  EXPECT_TRUE(model.Load(bytes).ok());
  // One byte, a word, and a second model file joined to the first.
  for (const size_t extra : {size_t{1}, size_t{4}, bytes.size()}) {
    SCOPED_TRACE(extra);
    std::vector<uint8_t> longer = bytes;
    longer.insert(longer.end(), bytes.begin(), bytes.begin() + extra);
    ExpectRejected(longer, "model file has trailing bytes after the end of its flatbuffer");
  }
}

TEST(ModelTest, RejectsAFlippedWeightByteByChecksum) {
  std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  // The lowest mantissa byte of a float: the value stays finite.
  bytes[PolicyDataOffset(bytes, 6) + 8] ^= 0x01;
  ExpectRejected(bytes, "model weights checksum mismatch");
}

TEST(ModelTest, RejectsFlippedHeaderBytes) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig());
  std::vector<uint8_t> bytes = good;
  bytes[1] ^= 0x40;  // The root table offset.
  ExpectRejected(bytes,
                 "model file is not a valid ariadne model (flatbuffers verification failed)");
  bytes = good;
  bytes[5] ^= 0x20;  // The file identifier "ARDN".
  ExpectRejected(bytes, "model file identifier is not \"ARDN\" (not an ariadne model)");
}

TEST(ModelTest, RejectsWrongShapes) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig());
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->policy[4]->shape[2] = 4; }),
                 "model tensor has the wrong shape", TensorName(NetworkRole::kPolicy, 4));
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->policy[4]->shape.push_back(1); }),
                 "model tensor has the wrong shape", TensorName(NetworkRole::kPolicy, 4));
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->critic[1]->data.resize(4); }),
                 "model tensor data size does not match its shape and dtype",
                 TensorName(NetworkRole::kCritic, 1));
}

TEST(ModelTest, RejectsNaNAndInfiniteWeights) {
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::infinity()}) {
    std::vector<uint8_t> bytes = BuildModel(SmallConfig());
    schema::Model* model = schema::GetMutableModel(bytes.data());
    std::memcpy(bytes.data() + PolicyDataOffset(bytes, 10) + 12, &bad, sizeof(bad));
    // A consistent checksum, so that the finite check is what rejects it.
    uint64_t checksum = WeightsChecksum({});
    for (const schema::Tensor* t : *model->policy()) {
      checksum = WeightsChecksum({t->data()->data(), t->data()->size()}, checksum);
    }
    for (const schema::Tensor* t : *model->critic()) {
      checksum = WeightsChecksum({t->data()->data(), t->data()->size()}, checksum);
    }
    ASSERT_TRUE(model->mutate_checksum(checksum));
    ExpectRejected(bytes, "model tensor holds a NaN or infinite value",
                   TensorName(NetworkRole::kPolicy, 10));
  }
}

TEST(ModelTest, RejectsMissingAndUnknownTensors) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig());
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->policy.erase(m->policy.begin() + 7); }),
                 "model is missing a policy tensor", TensorName(NetworkRole::kPolicy, 7));
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->policy[3]->name = "pointer.w_value"; }),
                 "model is missing a policy tensor", TensorName(NetworkRole::kPolicy, 3));
  ExpectRejected(Edit(good,
                      [](schema::ModelT* m) {
                        auto extra = std::make_unique<schema::TensorT>(*m->policy.back());
                        extra->name = "pointer.w_value";
                        m->policy.push_back(std::move(extra));
                      }),
                 "model has an unexpected or duplicate policy tensor", "pointer.w_value");
  ExpectRejected(Edit(good,
                      [](schema::ModelT* m) {
                        m->critic.push_back(std::make_unique<schema::TensorT>(*m->critic[0]));
                      }),
                 "model has an unexpected or duplicate critic tensor",
                 TensorName(NetworkRole::kCritic, 0));
}

TEST(ModelTest, CriticIsCompleteOrAbsent) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig());
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->critic.pop_back(); }),
                 "model is missing a critic tensor (a critic must be complete or absent)",
                 TensorName(NetworkRole::kCritic,
                            ExpectedTensorCount(SmallConfig(), NetworkRole::kCritic) - 1));
  // The Model reads its bytes in place: they must outlive it (model.h).
  const std::vector<uint8_t> no_critic = Edit(good, [](schema::ModelT* m) { m->critic.clear(); });
  Model model;
  ASSERT_TRUE(model.Load(no_critic).ok());
  EXPECT_FALSE(model.has_critic());
  EXPECT_EQ(model.tensor(NetworkRole::kCritic, "initial_embedding.weight").data, nullptr);
  const std::vector<uint8_t> policy_only = BuildModel(SmallConfig(), /*with_critic=*/false);
  ASSERT_TRUE(model.Load(policy_only).ok());
  EXPECT_FALSE(model.has_critic());
}

TEST(ModelTest, RejectsOtherDtypes) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig());
  ExpectRejected(
      Edit(good, [](schema::ModelT* m) { m->policy[0]->dtype = schema::DType::Float16; }),
      "model tensor dtype is not Float32, Int8 or BFloat16", TensorName(NetworkRole::kPolicy, 0));
  // Float32 data read as int8 has four times the bytes its shape needs
  // (quantised files: quantised_model_test.cc).
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->policy[0]->dtype = schema::DType::Int8; }),
                 "model tensor data size does not match its shape and dtype",
                 TensorName(NetworkRole::kPolicy, 0));
}

TEST(ModelTest, RejectsInconsistentSettings) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig());
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->architecture->heads = 3; }),
                 "network embedding_dim must be a multiple of heads");
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->architecture->input_dim = 5; }),
                 "model input_dim differs from the node features the observation builder makes");
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->observation->lattice_cols = 1; }),
                 "lattice_cols must be in [2, map_width]");
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->observation->k = 16; }),
                 "model observation k differs from the architecture's k");
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->observation->sensor_range = 0; }),
                 "model sensor_range must be in [1, 32767]");
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->observation->cell_unknown = 0; }),
                 "model cell encoding differs from the runtime's (cell_values.h)");
  // 0, which a field missing from a file reads as, fails the range checks.
  ExpectRejected(Edit(good, [](schema::ModelT* m) { m->architecture->feed_forward_dim = 0; }),
                 "network feed_forward_dim must be in [1, 65536]");
}

// Every setting of the file is checked, not only the tensors: one bad value
// at a time, each rejected with a message that names its field.
TEST(ModelTest, RejectsEveryOutOfRangeSettingByName) {
  const std::vector<uint8_t> good = BuildModel(SmallConfig(), /*with_critic=*/false);
  ASSERT_TRUE(Model().Load(good).ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  using Change = std::function<void(schema::ModelT*)>;
  const std::vector<std::pair<Change, std::string>> cases = {
      {[](schema::ModelT* m) { m->architecture->input_dim = 0; },
       "network input_dim must be in [1, 64]"},
      {[](schema::ModelT* m) { m->architecture->embedding_dim = 8192; },
       "network embedding_dim must be in [1, 4096]"},
      {[](schema::ModelT* m) { m->architecture->heads = 0; },
       "network heads must be in [1, embedding_dim]"},
      {[](schema::ModelT* m) { m->architecture->encoder_layers = -1; },
       "network encoder_layers must be in [0, 64]"},
      {[](schema::ModelT* m) { m->architecture->encoder_layers = 65; },
       "network encoder_layers must be in [0, 64]"},
      {[](schema::ModelT* m) { m->architecture->decoder_layers = 0; },
       "network decoder_layers must be in [1, 64]"},
      {[](schema::ModelT* m) { m->architecture->feed_forward_dim = 1 << 20; },
       "network feed_forward_dim must be in [1, 65536]"},
      {[](schema::ModelT* m) { m->architecture->k = 1; }, "network k must be in [2, 255]"},
      {[](schema::ModelT* m) { m->architecture->k = 256; }, "network k must be in [2, 255]"},
      {[](schema::ModelT* m) { m->architecture->max_nodes = 0; },
       "network max_nodes must be in [1, 2^20]"},
      {[](schema::ModelT* m) { m->architecture->max_nodes = (1 << 20) + 1; },
       "network max_nodes must be in [1, 2^20]"},
      {[](schema::ModelT* m) { m->architecture->tanh_clip = 0.0f; },
       "network tanh_clip must be in (0, 1e6]"},
      {[nan](schema::ModelT* m) { m->architecture->tanh_clip = nan; },
       "network tanh_clip must be in (0, 1e6]"},
      {[inf](schema::ModelT* m) { m->architecture->tanh_clip = inf; },
       "network tanh_clip must be in (0, 1e6]"},
      {[](schema::ModelT* m) { m->observation->map_width = 1; }, "map_width must be in [2, 32767]"},
      {[](schema::ModelT* m) { m->observation->map_height = 40000; },
       "map_height must be in [2, 32767]"},
      {[](schema::ModelT* m) { m->observation->frontier_downsample = 0; },
       "frontier_downsample must be in [1, 64]"},
      {[](schema::ModelT* m) { m->observation->frontier_min_unknown = -1; },
       "frontier unknown-neighbour bounds must satisfy 0 <= min <= max <= 8"},
      {[](schema::ModelT* m) { m->observation->frontier_max_unknown = 9; },
       "frontier unknown-neighbour bounds must satisfy 0 <= min <= max <= 8"},
      {[](schema::ModelT* m) { m->observation->lattice_rows = 481; },
       "lattice_rows must be in [2, map_height]"},
      {[](schema::ModelT* m) { m->observation->lattice_spacing = -1; },
       "lattice_spacing must be in [0, 32767]"},
      {[](schema::ModelT* m) { m->observation->lattice_spacing = 22; },
       "lattice_cols and lattice_rows must be (map side - 1) / lattice_spacing + 1 with "
       "lattice_spacing > 0"},
      {[](schema::ModelT* m) { m->observation->k = 0; }, "k must be in [1, 255]"},
      {[](schema::ModelT* m) { m->observation->max_nodes = 0; },
       "max_nodes must be in [1, 2^20] (a spaced lattice has room for every point: a larger "
       "lattice_spacing or a smaller map)"},
      // A capacity past the lattice would make Init() take memory no graph uses.
      {[](schema::ModelT* m) { m->observation->max_nodes = 30 * 30 + 2; },
       "max_nodes must be at most lattice_cols * lattice_rows + 1 (every lattice point and the "
       "start)"},
      {[](schema::ModelT* m) { m->observation->utility_range = 0; },
       "utility_range must be in [1, 1024]"},
      {[](schema::ModelT* m) { m->observation->utility_update_range = -1; },
       "utility_update_range must be in [0, utility_range]"},
      {[](schema::ModelT* m) { m->observation->utility_update_radius = -1; },
       "utility_update_radius must be in [0, 65536]"},
      {[](schema::ModelT* m) { m->observation->utility_update_radius = 1 << 30; },
       "utility_update_radius must be in [0, 65536]"},
      {[](schema::ModelT* m) { m->observation->utility_zero_threshold = 1 << 30; },
       "utility_zero_threshold must be in [0, 65536]"},
      {[](schema::ModelT* m) {
         m->observation->utility_rule = static_cast<schema::UtilityRule>(7);
       },
       "utility_rule is not a known rule"},
      {[](schema::ModelT* m) { m->observation->coord_scale = 0.0f; },
       "coord_scale must be in (0, 1e9]"},
      {[nan](schema::ModelT* m) { m->observation->coord_scale = nan; },
       "coord_scale must be in (0, 1e9]"},
      {[inf](schema::ModelT* m) { m->observation->coord_scale = inf; },
       "coord_scale must be in (0, 1e9]"},
      {[inf](schema::ModelT* m) { m->observation->utility_scale = inf; },
       "utility_scale must be in (0, 1e9]"},
      {[](schema::ModelT* m) { m->observation->utility_scale = -1.0f; },
       "utility_scale must be in (0, 1e9]"},
      {[](schema::ModelT* m) { m->observation->sensor_range = 1 << 30; },
       "model sensor_range must be in [1, 32767]"},
      {[](schema::ModelT* m) { m->observation->cell_free = 0; },
       "model cell encoding differs from the runtime's (cell_values.h)"},
      {[](schema::ModelT* m) { m->observation->cell_occupied = 0; },
       "model cell encoding differs from the runtime's (cell_values.h)"},
  };
  for (const auto& [change, message] : cases) {
    SCOPED_TRACE(message);
    ExpectRejected(Edit(good, change), message);
  }
}

// The scale-free fields need schema_version 2 to be read as written, and say so.
TEST(ModelTest, TheScaleFreeSettingRoundTripsAsVersionTwo) {
  const NetworkConfig network = SmallConfig();
  ObservationConfig spaced = ObservationConfig{}.WithSpacedLattice(1280, 960, 22);
  spaced.robot_relative_coords = true;
  ASSERT_TRUE(spaced.Validate().ok()) << spaced.Validate().message();
  EXPECT_EQ(spaced.lattice_cols, 59);  // 0, 22, ..., 1276.
  EXPECT_EQ(spaced.lattice_rows, 44);  // 0, 22, ..., 946.
  EXPECT_EQ(spaced.max_nodes, 59 * 44 + 1);
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(model_io::BuildModelFile(network, spaced, 80,
                                       model_io::InitTensors(network, NetworkRole::kPolicy, 7), {},
                                       model_io::Provenance{}, &bytes, &error))
      << error;
  EXPECT_EQ(schema::GetModel(bytes.data())->schema_version(), kScaleFreeSchemaVersion);
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_EQ(model.observation_config(), spaced);
}

TEST(ModelTest, AFailedLoadUnloadsThePreviousModel) {
  const std::vector<uint8_t> bytes = BuildModel(SmallConfig());
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_FALSE(model.Load({bytes.data(), bytes.size() / 2}).ok());
  EXPECT_FALSE(model.loaded());
  EXPECT_EQ(model.tensor(NetworkRole::kPolicy, "initial_embedding.weight").data, nullptr);
}

}  // namespace
}  // namespace ariadne
