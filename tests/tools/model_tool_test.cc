// Runs the ariadne-model binary as a user would: init, inspect, validate,
// import of the shared fixture weights and the parity run on the published
// network's cases.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ariadne/model.h"
#include "ariadne/schema/model_generated.h"
#include "tests/cli_test_support.h"
#include "model_io/model_writer.h"

namespace ariadne::tools {
using namespace model_io;  // The model file reader, writer and initialisation.
namespace {

using testing::CliResult;
using testing::Contains;
using testing::ReadText;

namespace fs = std::filesystem;

// The last non-empty line of `text`.
std::string LastLine(const std::string& text) {
  std::string last;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) last = line;
  }
  return last;
}

// The checksum a model file records (of its tensor data only).
uint64_t FileChecksum(const std::string& path) {
  std::vector<uint8_t> bytes;
  std::string error;
  EXPECT_TRUE(ReadFileBytes(path, &bytes, &error)) << error;
  Model model;
  EXPECT_TRUE(model.Load(bytes).ok());
  return model.loaded() ? schema::GetModel(bytes.data())->checksum() : 0;
}

class ModelToolTest : public testing::CliTest {
 protected:
  ModelToolTest() : CliTest("ariadne-model") {}
};

TEST_F(ModelToolTest, InitInspectValidate) {
  CliResult r = Run("init --seed 3 --out m.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  r = Run("inspect m.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "embedding_dim 128, heads 8, encoder_layers 6"));
  EXPECT_TRUE(Contains(r.out, "sensor_range 80, cells free 255 unknown 127 occupied 1"));
  EXPECT_TRUE(Contains(r.out, "encoder.layers.0.multiHeadAttention.w_query"));
  EXPECT_TRUE(Contains(r.out, "policy: 90 tensors, 1450624 parameters"));
  EXPECT_TRUE(Contains(r.out, "critic: 90 tensors, 1434369 parameters"));
  EXPECT_TRUE(Contains(r.out, "source: init seed 3"));
  EXPECT_TRUE(Contains(r.out, "planner (builder, policy, features): "));

  r = Run("validate m.ariadne");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "critic: forward pass"));
  EXPECT_EQ(LastLine(r.out), "valid");
}

TEST_F(ModelToolTest, QuantizeWritesAValidSmallerFileThatInspectDescribes) {
  ASSERT_EQ(Run("init --seed 3 --out m.ariadne").exit_code, 0);
  CliResult r = Run("quantize m.ariadne --dtype int8 --out q.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "wrote q.ariadne")) << r.out;
  EXPECT_LT(std::filesystem::file_size(Path("q.ariadne")),
            std::filesystem::file_size(Path("m.ariadne")) * 3 / 10);
  r = Run("inspect q.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "schema_version: 3"));
  EXPECT_TRUE(Contains(r.out, "Int8"));
  // The parameter count is the elements', whatever their type.
  EXPECT_TRUE(Contains(r.out, "policy: 90 tensors, 1450624 parameters"));
  EXPECT_TRUE(Contains(r.out, "weights quantised to int8"));
  r = Run("validate q.ariadne");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastLine(r.out), "valid");
  ASSERT_EQ(Run("quantize m.ariadne --dtype bf16 --out b.ariadne").exit_code, 0);
  r = Run("inspect b.ariadne");
  EXPECT_TRUE(Contains(r.out, "BFloat16"));
  EXPECT_EQ(Run("validate b.ariadne").exit_code, 0);
  // Refused: another type, an already quantised input.
  EXPECT_EQ(Run("quantize m.ariadne --dtype int4 --out x.ariadne").exit_code, 2);
  r = Run("quantize q.ariadne --dtype bf16 --out x.ariadne");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "is quantised already")) << r.err;
}

TEST_F(ModelToolTest, InitIsDeterministicPerSeed) {
  ASSERT_EQ(Run("init --seed 3 --out a.ariadne").exit_code, 0);
  ASSERT_EQ(Run("init --seed 3 --out b.ariadne").exit_code, 0);
  ASSERT_EQ(Run("init --seed 4 --out c.ariadne").exit_code, 0);
  EXPECT_EQ(FileChecksum(Path("a.ariadne")), FileChecksum(Path("b.ariadne")));
  EXPECT_NE(FileChecksum(Path("a.ariadne")), FileChecksum(Path("c.ariadne")));
}

TEST_F(ModelToolTest, ValidateFailsOnACorruptedFile) {
  ASSERT_EQ(Run("init --seed 1 --out m.ariadne").exit_code, 0);
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(ReadFileBytes(Path("m.ariadne"), &bytes, &error)) << error;

  std::vector<uint8_t> flipped = bytes;
  const schema::Model* model = schema::GetModel(flipped.data());
  flipped[model->critic()->Get(20)->data()->data() - flipped.data()] ^= 0x01;
  ASSERT_TRUE(WriteFileBytes(Path("flipped.ariadne"), flipped, &error)) << error;
  CliResult r = Run("validate flipped.ariadne");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "model weights checksum mismatch"));

  ASSERT_TRUE(WriteFileBytes(Path("cut.ariadne"), {bytes.data(), bytes.size() / 3}, &error));
  r = Run("validate cut.ariadne");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "flatbuffers verification failed"));

  r = Run("validate absent.ariadne");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "cannot open"));
}

TEST_F(ModelToolTest, BadCommandLinesExitWith2) {
  EXPECT_EQ(Run("").exit_code, 2);
  EXPECT_EQ(Run("frobnicate").exit_code, 2);
  EXPECT_EQ(Run("init --out m.ariadne").exit_code, 2);
  EXPECT_EQ(Run("init --seed x --out m.ariadne").exit_code, 2);
  EXPECT_EQ(Run("inspect").exit_code, 2);
  EXPECT_EQ(Run("run --model m.ariadne").exit_code, 2);
  EXPECT_EQ(Run("import --pth a.pth --policy-weights b.json --out m.ariadne").exit_code, 2);
  const CliResult r = Run("validate --fast m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "The following argument was not expected: --fast"));
  // Range- and type-checked values.
  EXPECT_EQ(Run("init --seed -1 --out m.ariadne").exit_code, 2);
  EXPECT_EQ(Run("init --seed 3 --out ''").exit_code, 2);
  EXPECT_EQ(Run("init --seed 3 --seed 4 --out m.ariadne").exit_code, 2);
  EXPECT_EQ(Run("inspect a.ariadne b.ariadne").exit_code, 2);
  EXPECT_EQ(Run("init --help").exit_code, 0);
  EXPECT_EQ(Run("help").exit_code, 0);
  EXPECT_EQ(Run("--help").exit_code, 0);
}

// Outputs are checked before the work: an unwritable --out, and an --out
// that is one of the inputs, are usage errors that leave every file as it was.
TEST_F(ModelToolTest, OutputPathsAreCheckedBeforeTheWork) {
  CliResult r = Run("init --seed 3 --out absent/m.ariadne");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out: cannot write absent/m.ariadne: no folder absent")) << r.err;

  std::ofstream(Path("p.json")) << R"({"dtype": "float32", "total_floats": 0, "tensors": []})";
  std::ofstream(Path("p.bin")) << "";
  r = Run("import --policy-weights p.json --out p.bin");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out would replace the input --policy-weights' .bin p.bin"))
      << r.err;
  r = Run("import --policy-weights p.json --out ./p.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out would replace the input --policy-weights p.json")) << r.err;
  EXPECT_EQ(ReadText(Path("p.bin")), "");
}

// A cases file of one case on a 3-node graph for a k = 20 network: node 1 is
// current, its neighbour list [1, 2, 0, ...] leaves one action (node 2)
// unmasked; `first_node` is node 0's input row.
std::string OneCase(const std::string& first_node) {
  std::string zeros = "0";
  std::string neighbor_list = "1, 2";
  for (int j = 1; j < 20; ++j) zeros += ", 0";
  for (int j = 2; j < 20; ++j) neighbor_list += ", 0";
  return R"({"cases": [{"map": "synthetic", "step": 0, "padded_to": null,
    "node_inputs": [[)" + first_node + R"(], [0.1, 0.2, 0.3, 0], [0.2, 0.1, 0.5, 1]],
    "node_neighbors": [[0, 1], [1, 2, 0], [2, 1]], "current_index": 1,
    "neighbor_list": [)" + neighbor_list + R"(],
    "expected_policy_logp": [)" + zeros + R"(], "expected_q": [)" + zeros + "]}]}";
}

// Each field that disagrees with the others is refused before any forward
// pass, by name: exit 1, no case line printed.
TEST_F(ModelToolTest, RunRefusesInconsistentCases) {
  ASSERT_EQ(Run("init --seed 3 --out m.ariadne").exit_code, 0);
  const nlohmann::json good = nlohmann::json::parse(OneCase("1, 1, 0, 0"));
  const struct {
    const char* what;
    void (*edit)(nlohmann::json* c);
    const char* message;
  } kCases[] = {
      {"n_nodes", [](nlohmann::json* c) { (*c)["n_nodes"] = 4; },
       "n_nodes is 4, node_inputs has 3 nodes"},
      {"padded_to", [](nlohmann::json* c) { (*c)["padded_to"] = 2; },
       "padded_to 2 is below the 3 nodes"},
      {"current_index", [](nlohmann::json* c) { (*c)["current_index"] = 3; },
       "current_index names no node"},
      {"node_neighbors past the graph", [](nlohmann::json* c) { (*c)["node_neighbors"][1][1] = 7; },
       "a neighbour names no node"},
      {"node_neighbors self", [](nlohmann::json* c) { (*c)["node_neighbors"][2][0] = 1; },
       "node_neighbors[2] does not start with node 2 itself"},
      {"node_neighbors length", [](nlohmann::json* c) { (*c)["node_neighbors"].erase(2); },
       "node_neighbors and node_inputs differ in length"},
      {"neighbor_list past the graph", [](nlohmann::json* c) { (*c)["neighbor_list"][5] = 9; },
       "neighbor_list[5] is node 9, past the 3 nodes"},
      {"neighbor_list vs node_neighbors", [](nlohmann::json* c) { (*c)["neighbor_list"][1] = 0; },
       "neighbor_list is not node_neighbors[current_index] padded with 0"},
      {"expected_q length", [](nlohmann::json* c) { (*c)["expected_q"].erase(0); },
       "neighbor_list, expected_policy_logp and expected_q must have k entries"},
  };
  for (const auto& c : kCases) {
    nlohmann::json doc = good;
    c.edit(&doc["cases"][0]);
    std::ofstream(Path("bad.json")) << doc.dump();
    const CliResult r = Run("run --model m.ariadne --cases bad.json");
    EXPECT_EQ(r.exit_code, 1) << c.what;
    EXPECT_TRUE(Contains(r.err, c.message)) << c.what << ": " << r.err;
    EXPECT_FALSE(Contains(r.out, "max_abs_error")) << c.what;
  }
  // The case as written, with the recorded count and a padding, still runs.
  nlohmann::json doc = good;
  doc["cases"][0]["n_nodes"] = 3;
  doc["cases"][0]["padded_to"] = 360;
  std::ofstream(Path("good.json")) << doc.dump();
  EXPECT_EQ(Run("run --model m.ariadne --cases good.json").exit_code, 0);
}

// A NaN output is a failure: std::max(error, NaN) would have reported it as 0,
// a perfect match.
TEST_F(ModelToolTest, RunTreatsNaNAsAFailure) {
  ASSERT_EQ(Run("init --seed 3 --out m.ariadne").exit_code, 0);
  std::ofstream(Path("case.json")) << OneCase("1, 1, 0, 0");
  CliResult r = Run("run --model m.ariadne --cases case.json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_TRUE(Contains(LastLine(r.out), "max_abs_error_policy=")) << r.out;

  // Finite weights whose embedding of node 0 is +inf in even and -inf in odd
  // dimensions: the layer norm's mean, and so every output, is NaN.
  const NetworkConfig config;
  std::vector<NamedTensor> policy = InitTensors(config, NetworkRole::kPolicy, 3);
  ASSERT_EQ(policy[0].name, "initial_embedding.weight");
  for (size_t i = 0; i < policy[0].data.size(); ++i) {
    policy[0].data[i] = (i / config.input_dim) % 2 == 0 ? 3e38f : -3e38f;
  }
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(BuildModelFile(config, ObservationConfig{}, 80, policy, {}, Provenance{}, &bytes,
                             &error))
      << error;
  ASSERT_TRUE(WriteFileBytes(Path("nan.ariadne"), bytes, &error)) << error;
  r = Run("run --model nan.ariadne --cases case.json");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.err, "case.json: 1 cases with a NaN or infinite output or error"))
      << r.err;
  EXPECT_TRUE(Contains(r.out, "[an output or its error is NaN or infinite]")) << r.out;
  EXPECT_TRUE(Contains(LastLine(r.out), "max_abs_error_policy=nan")) << r.out;

  // A directory where the cases file belongs is named as such.
  fs::create_directories(Path("cases_dir.json"));
  r = Run("run --model m.ariadne --cases cases_dir.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "cases_dir.json: not a regular file")) << r.err;
}

// The parity test: the fixture weights imported, the published
// network's cases reproduced within 1e-4 (log-probabilities) and 1e-5 of the
// case's largest |Q| (Q values), padded and unpadded cases alike.
TEST_F(ModelToolTest, ImportedFixtureReproducesThePublishedNetwork) {
  const fs::path ref = testing::ReferenceDir();
  if (!fs::exists(ref / "network_cases.json")) GTEST_SKIP() << "no reference fixtures at " << ref;
  CliResult r =
      Run("import --policy-weights '" + (ref / "policy_weights.json").string() +
          "' --critic-weights '" + (ref / "critic_weights.json").string() + "' --out ref.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run("run --model ref.ariadne --cases '" + (ref / "network_cases.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  double policy = -1.0;
  double q = -1.0;
  double rel_q = -1.0;
  const std::string last = LastLine(r.out);
  ASSERT_EQ(
      std::sscanf(last.c_str(), "max_abs_error_policy=%lf max_abs_error_q=%lf max_rel_error_q=%lf",
                  &policy, &q, &rel_q),
      3)
      << last;
  EXPECT_LE(policy, 1e-4) << r.out;
  EXPECT_LE(rel_q, 1e-5) << r.out;
  EXPECT_GE(policy, 0.0);
  EXPECT_GE(q, 0.0);

  r = Run("validate ref.ariadne");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// The PyTorch checkpoint of the same policy gives the same weights, bit for bit.
TEST_F(ModelToolTest, ImportedCheckpointMatchesTheManifest) {
  const fs::path ref = testing::ReferenceDir();
  if (!fs::exists(ref / "policy_state_dict.pth")) {
    GTEST_SKIP() << "no reference fixtures at " << ref;
  }
  CliResult r =
      Run("import --pth '" + (ref / "policy_state_dict.pth").string() + "' --out pth.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run("import --policy-weights '" + (ref / "policy_weights.json").string() +
          "' --out json.ariadne");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(FileChecksum(Path("pth.ariadne")), FileChecksum(Path("json.ariadne")));

  r = Run("run --model pth.ariadne --cases '" + (ref / "network_cases.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  double policy = -1.0;
  const std::string last = LastLine(r.out);
  ASSERT_EQ(std::sscanf(last.c_str(), "max_abs_error_policy=%lf", &policy), 1) << last;
  EXPECT_LE(policy, 1e-4) << r.out;
  EXPECT_TRUE(Contains(last, "max_abs_error_q=n/a"));
}

}  // namespace
}  // namespace ariadne::tools
