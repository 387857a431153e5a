// Quantised model files (schema_version 3): int8 weights with one scale per
// output channel and bfloat16 weights, written by model_io::QuantiseModelFile
// (ariadne-model quantize), checked by Model::Load and run by the network on
// their widened float32 values, or, for int8 feed-forward weights, on the
// int8 products.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/planning/attention_network.h"
#include "ariadne/schema/model_generated.h"
#include "dense_kernels.h"
#include "model_io/model_writer.h"
#include "tests/test_graph.h"

namespace ariadne {
namespace {

NetworkConfig SmallConfig() {
  NetworkConfig c;
  c.embedding_dim = 32;
  c.heads = 2;
  c.encoder_layers = 2;
  c.feed_forward_dim = 64;
  return c;
}

std::vector<uint8_t> Float32Model(const std::vector<model_io::NamedTensor>& policy,
                                  const std::vector<model_io::NamedTensor>& critic) {
  std::vector<uint8_t> bytes;
  std::string error;
  model_io::Provenance provenance;
  provenance.source = "test";
  EXPECT_TRUE(model_io::BuildModelFile(SmallConfig(), ObservationConfig{}, 80, policy, critic,
                                       provenance, &bytes, &error))
      << error;
  return bytes;
}

std::vector<uint8_t> InitModel(uint64_t seed) {
  return Float32Model(model_io::InitTensors(SmallConfig(), NetworkRole::kPolicy, seed),
                      model_io::InitTensors(SmallConfig(), NetworkRole::kCritic, seed));
}

std::vector<uint8_t> Quantised(const std::vector<uint8_t>& bytes, TensorType type) {
  std::vector<uint8_t> out;
  std::string error;
  EXPECT_TRUE(model_io::QuantiseModelFile(bytes, type, {}, &out, &error)) << error;
  return out;
}

// Every tensor of `role` as the float32 values the model holds (widened).
std::vector<model_io::NamedTensor> Widened(const Model& model, NetworkRole role) {
  std::vector<model_io::NamedTensor> tensors;
  for (int i = 0; i < ExpectedTensorCount(model.network(), role); ++i) {
    TensorSpec spec;
    EXPECT_TRUE(ExpectedTensor(model.network(), role, i, &spec).ok());
    const TensorView view = model.tensor(role, spec.name);
    model_io::NamedTensor t{spec.name, {spec.shape, spec.shape + spec.rank}, {}};
    t.data.resize(view.size());
    DequantiseTensor(view, spec, t.data.data());
    tensors.push_back(std::move(t));
  }
  return tensors;
}

std::vector<float> Outputs(const Model& model, NetworkRole role, const testing::Graph& graph,
                           size_t arena_bytes = 0) {
  planning::AttentionNetwork network;
  std::vector<std::byte> arena(arena_bytes);
  EXPECT_TRUE(network.Init(model, role, 64, arena).ok());
  EXPECT_TRUE(network.Forward(graph.input()).ok());
  const std::span<const float> out =
      role == NetworkRole::kPolicy ? network.log_probs() : network.q_values();
  return {out.begin(), out.end()};
}

TEST(QuantisedModelTest, WeightsAreStoredAsTheirTypeWithinItsRounding) {
  const std::vector<uint8_t> original = InitModel(5);
  Model fp32;
  ASSERT_TRUE(fp32.Load(original).ok());
  for (TensorType type : {TensorType::kInt8, TensorType::kBFloat16}) {
    const std::vector<uint8_t> bytes = Quantised(original, type);
    Model model;
    ASSERT_TRUE(model.Load(bytes).ok());
    EXPECT_EQ(schema::GetModel(bytes.data())->schema_version(), kQuantisedSchemaVersion);
    EXPECT_LT(bytes.size(), original.size() * (type == TensorType::kInt8 ? 0.35 : 0.6));
    for (NetworkRole role : {NetworkRole::kPolicy, NetworkRole::kCritic}) {
      const auto widened = Widened(model, role);
      for (int i = 0; i < ExpectedTensorCount(model.network(), role); ++i) {
        TensorSpec spec;
        ASSERT_TRUE(ExpectedTensor(model.network(), role, i, &spec).ok());
        const TensorView view = model.tensor(role, spec.name);
        const TensorView before = fp32.tensor(role, spec.name);
        if (spec.layout == ChannelLayout::kNone) {
          // Biases and LayerNorm stay float32, bit for bit.
          ASSERT_EQ(view.type, TensorType::kFloat32) << spec.name;
          EXPECT_EQ(std::memcmp(view.data, before.data, before.size() * sizeof(float)), 0);
          continue;
        }
        ASSERT_EQ(view.type, type) << spec.name;
        EXPECT_EQ(view.data, nullptr) << spec.name;
        // Half a step of the channel's scale (int8), or of bfloat16's 8-bit mantissa.
        for (size_t e = 0; e < before.size(); ++e) {
          const float w = before.data[e], q = widened[size_t(i)].data[e];
          const float bound = type == TensorType::kInt8
                                  ? 0.5f * view.channel_scales[OutputChannel(spec, e)] * 1.0001f
                                  : std::abs(w) * 0x1p-8f;
          ASSERT_LE(std::abs(q - w), bound) << spec.name << " element " << e;
        }
      }
    }
  }
}

TEST(QuantisedModelTest, ScalesFollowEachWeightsOutputChannels) {
  TensorSpec spec;
  const NetworkConfig c = SmallConfig();
  // w_query [heads][in][head_dim]: channel h * head_dim + t.
  ASSERT_TRUE(
      ExpectedTensor(c, NetworkRole::kPolicy, LayerTensorIndex(c, false, 0, kLayerWQuery), &spec)
          .ok());
  EXPECT_EQ(OutputChannelCount(spec), 32);
  EXPECT_EQ(OutputChannel(spec, 0), 0);
  EXPECT_EQ(OutputChannel(spec, 15), 15);
  EXPECT_EQ(OutputChannel(spec, 16), 0);                // head 0, input 1
  EXPECT_EQ(OutputChannel(spec, 32 * 16 + 3), 16 + 3);  // head 1, input 0, t 3
  // feedForward.0 [ff][d], nn.Linear: the row.
  ASSERT_TRUE(ExpectedTensor(c, NetworkRole::kPolicy,
                             LayerTensorIndex(c, false, 0, kLayerFeedForward0Weight), &spec)
                  .ok());
  EXPECT_EQ(OutputChannelCount(spec), 64);
  EXPECT_EQ(OutputChannel(spec, 2 * 32 + 5), 2);
  // w_out [heads][head_dim][d] and the pointer, used as x W: the column.
  ASSERT_TRUE(
      ExpectedTensor(c, NetworkRole::kPolicy, LayerTensorIndex(c, false, 0, kLayerWOut), &spec)
          .ok());
  EXPECT_EQ(OutputChannelCount(spec), 32);
  EXPECT_EQ(OutputChannel(spec, 3 * 32 + 7), 7);
  ASSERT_TRUE(ExpectedTensor(c, NetworkRole::kPolicy, TailTensorIndex(c, 0), &spec).ok());
  EXPECT_EQ(spec.layout, ChannelLayout::kColumns);
  // Biases and LayerNorm have none.
  ASSERT_TRUE(ExpectedTensor(c, NetworkRole::kPolicy, kEmbeddingBias, &spec).ok());
  EXPECT_EQ(OutputChannelCount(spec), 0);
}

// A quantised model runs on its widened weights, bit for bit, but for the
// encoder's weights: int8 on the int8 products, bfloat16 on the bfloat16
// ones where the CPU has bfloat16 instructions.
TEST(QuantisedModelTest, NetworksRunOnTheWidenedWeightsOrTheInt8Products) {
  const std::vector<uint8_t> original = InitModel(7);
  std::mt19937_64 rng(3);
  const testing::Graph graph = testing::RandomGraph(40, 20, 5, rng);
  for (TensorType type : {TensorType::kInt8, TensorType::kBFloat16}) {
    const std::vector<uint8_t> bytes = Quantised(original, type);
    Model model;
    ASSERT_TRUE(model.Load(bytes).ok());
    // The same values as float32 weights in place: the same outputs, bit for bit.
    const std::vector<uint8_t> widened_bytes =
        Float32Model(Widened(model, NetworkRole::kPolicy), Widened(model, NetworkRole::kCritic));
    Model widened;
    ASSERT_TRUE(widened.Load(widened_bytes).ok());
    for (NetworkRole role : {NetworkRole::kPolicy, NetworkRole::kCritic}) {
      const std::vector<float> a = Outputs(model, role, graph);
      const std::vector<float> b = Outputs(widened, role, graph);
      ASSERT_EQ(a.size(), b.size());
      if (type == TensorType::kInt8 || internal::BestDenseKernels().bf16_native) {
        // The encoder's products run in int8 on activations quantised per
        // node, or in bfloat16 on activations rounded to it: other outputs,
        // within that rounding.
        EXPECT_NE(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
        double worst = 0.0;
        for (size_t i = 0; i < a.size(); ++i)
          worst = std::max(worst, double(std::abs(a[i] - b[i])));
        EXPECT_LT(worst, 0.05) << "role " << int(role);
        std::printf("%s products against the widened weights, role %d: max |diff| %.4g\n",
                    type == TensorType::kInt8 ? "int8" : "bfloat16", int(role), worst);
      } else {
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
      }
      // In a caller's arena of the model's size too.
      const size_t need = planning::AttentionNetwork::RequiredArenaBytes(model, role, 64);
      EXPECT_GT(need, planning::AttentionNetwork::RequiredArenaBytes(model.network(), 64));
      const std::vector<float> c = Outputs(model, role, graph, need);
      EXPECT_EQ(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)), 0);
    }
    // An arena sized for float32 weights is refused with the arena's message.
    planning::AttentionNetwork network;
    std::vector<std::byte> small(
        planning::AttentionNetwork::RequiredArenaBytes(model.network(), 64));
    const Status s = network.Init(model, NetworkRole::kPolicy, 64, small);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("arena smaller"), std::string::npos) << s.message();
  }
  Model fp32, int8, bf16;
  ASSERT_TRUE(fp32.Load(original).ok());
  EXPECT_EQ(planning::AttentionNetwork::RequiredArenaBytes(fp32, NetworkRole::kPolicy, 64),
            planning::AttentionNetwork::RequiredArenaBytes(fp32.network(), 64));
  // The int8 feed-forward weights are not widened: a smaller arena than bfloat16's.
  const std::vector<uint8_t> int8_bytes = Quantised(original, TensorType::kInt8);
  const std::vector<uint8_t> bf16_bytes = Quantised(original, TensorType::kBFloat16);
  ASSERT_TRUE(int8.Load(int8_bytes).ok());
  ASSERT_TRUE(bf16.Load(bf16_bytes).ok());
  EXPECT_LT(planning::AttentionNetwork::RequiredArenaBytes(int8, NetworkRole::kPolicy, 64),
            planning::AttentionNetwork::RequiredArenaBytes(bf16, NetworkRole::kPolicy, 64));
}

// The int8 file with one edit, which Load() must refuse naming the tensor.
void ExpectRefused(const std::vector<uint8_t>& bytes,
                   const std::function<void(schema::ModelT*)>& edit, const std::string& message,
                   const std::string& tensor) {
  std::unique_ptr<schema::ModelT> m = schema::UnPackModel(bytes.data());
  edit(m.get());
  flatbuffers::FlatBufferBuilder builder;
  builder.ForceDefaults(true);
  schema::FinishModelBuffer(builder, schema::Model::Pack(builder, m.get()));
  const std::vector<uint8_t> edited(builder.GetBufferPointer(),
                                    builder.GetBufferPointer() + builder.GetSize());
  Model model;
  const Status s = model.Load(edited);
  EXPECT_FALSE(s.ok()) << message;
  EXPECT_EQ(std::string(s.message()), message);
  EXPECT_EQ(std::string(model.failed_tensor()), tensor) << message;
  EXPECT_FALSE(model.loaded());
}

TEST(QuantisedModelTest, BadQuantisedTensorsAreRefusedByName) {
  const std::vector<uint8_t> int8 = Quantised(InitModel(9), TensorType::kInt8);
  const std::vector<uint8_t> bf16 = Quantised(InitModel(9), TensorType::kBFloat16);
  // Policy tensor 0 is initial_embedding.weight (int8 here), 1 its bias.
  const std::string weight = "initial_embedding.weight", bias = "initial_embedding.bias";
  const std::string scales =
      "model int8 tensor has a zero, negative, NaN or infinite channel scale";
  for (const float bad : {0.0f, -0.5f, std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity()}) {
    ExpectRefused(
        int8, [&](schema::ModelT* m) { m->policy[0]->channel_scales[3] = bad; }, scales, weight);
  }
  ExpectRefused(
      int8, [](schema::ModelT* m) { m->policy[0]->zero_point = 1; },
      "model int8 tensor zero_point must be 0 (the weights are symmetric)", weight);
  ExpectRefused(
      int8, [](schema::ModelT* m) { m->policy[0]->scale = 0.1f; },
      "model int8 tensor has a per-tensor scale; its scales are channel_scales", weight);
  ExpectRefused(
      int8, [](schema::ModelT* m) { m->policy[0]->channel_scales.pop_back(); },
      "model int8 tensor has not one channel scale per output channel", weight);
  ExpectRefused(
      int8, [](schema::ModelT* m) { m->policy[0]->channel_scales.clear(); },
      "model int8 tensor has not one channel scale per output channel", weight);
  ExpectRefused(
      int8, [](schema::ModelT* m) { m->policy[0]->data.pop_back(); },
      "model tensor data size does not match its shape and dtype", weight);
  ExpectRefused(
      bf16, [](schema::ModelT* m) { m->policy[0]->data.resize(m->policy[0]->data.size() - 2); },
      "model tensor data size does not match its shape and dtype", weight);
  ExpectRefused(
      bf16,
      [](schema::ModelT* m) {
        m->policy[0]->data[0] = 0x80;  // Exponent all ones: 0x7f80 is infinity.
        m->policy[0]->data[1] = 0x7f;
      },
      "model bfloat16 tensor holds a NaN or infinite value", weight);
  ExpectRefused(
      bf16, [](schema::ModelT* m) { m->policy[0]->channel_scales = {1.0f}; },
      "model tensor that is not int8 has quantisation scales or a zero point", weight);
  // A bias quantised: biases and LayerNorm stay float32.
  ExpectRefused(
      int8,
      [](schema::ModelT* m) {
        m->policy[1]->dtype = schema::DType::Int8;
        m->policy[1]->data.resize(m->policy[1]->data.size() / 4);
      },
      "model tensor is quantised but is a bias or LayerNorm parameter (float32 only)", bias);
  ExpectRefused(
      int8, [](schema::ModelT* m) { m->policy[0]->dtype = schema::DType::Float16; },
      "model tensor dtype is not Float32, Int8 or BFloat16", weight);
}

TEST(QuantisedModelTest, WeightsNamedToKeepStayFloat32) {
  const std::vector<uint8_t> original = InitModel(4);
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(model_io::QuantiseModelFile(original, TensorType::kInt8,
                                          {"pointer.", "initial_embedding."}, &bytes, &error))
      << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  EXPECT_EQ(model.tensor(NetworkRole::kPolicy, "pointer.w_query").type, TensorType::kFloat32);
  EXPECT_EQ(model.tensor(NetworkRole::kPolicy, "pointer.w_key").type, TensorType::kFloat32);
  EXPECT_EQ(model.tensor(NetworkRole::kCritic, "initial_embedding.weight").type,
            TensorType::kFloat32);
  EXPECT_EQ(model.tensor(NetworkRole::kPolicy, "current_embedding.weight").type, TensorType::kInt8);
  EXPECT_EQ(model.tensor(NetworkRole::kCritic, "q_values_layer.weight").type, TensorType::kInt8);
}

TEST(QuantisedModelTest, AQuantisedFileIsNotQuantisedAgain) {
  const std::vector<uint8_t> int8 = Quantised(InitModel(2), TensorType::kInt8);
  std::vector<uint8_t> out;
  std::string error;
  EXPECT_FALSE(model_io::QuantiseModelFile(int8, TensorType::kBFloat16, {}, &out, &error));
  EXPECT_EQ(error, "tensor 'initial_embedding.weight' is quantised already");
}

}  // namespace
}  // namespace ariadne
