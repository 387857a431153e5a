// `ariadne-model export-c` as a firmware build uses it: the exported C array
// compiled with the build's own C and C++ compilers, linked with the runtime
// library, and loaded in place through the C API (export_c_harness.c); and
// the files it refuses to write.
//
// The compilers, flags and library come from CMake (tests/CMakeLists.txt), so
// the link is the build's; the tests skip where the C compiler is missing at
// test time (a test run on another machine than the build).
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ariadne/model.h"
#include "model_io/model_writer.h"
#include "tests/cli_test_support.h"

namespace ariadne::tools {
namespace {

using testing::CliResult;
using testing::Contains;
using testing::ReadText;

namespace fs = std::filesystem;

// The language a harness build compiles model_data.c and the harness as.
enum class Language { kC99, kC11, kCxx17 };

class ModelToolExportCTest : public testing::CliTest {
 protected:
  ModelToolExportCTest() : CliTest("ariadne-model") {}

  void SetUp() override {
    CliTest::SetUp();
    if (!Shell("command -v '" ARIADNE_C_COMPILER "'")) {
      GTEST_SKIP() << "no C compiler at " ARIADNE_C_COMPILER;
    }
  }

  // Runs `command` in the test's folder; its output goes to shell.txt.
  bool Shell(const std::string& command) const {
    const std::string line =
        "cd '" + dir_.string() + "' && { " + command + "; } >'" + Path("shell.txt") + "' 2>&1";
    return std::system(line.c_str()) == 0;
  }
  std::string ShellOutput() const { return ReadText(Path("shell.txt")); }

  // Compiles model_data.c (with model_data.h beside it) and the harness as
  // `language`, links them with the runtime library and runs the program on
  // `model`, the file that was exported as `symbol`. Its output, or the
  // failing compiler's, lands in *output.
  bool BuildAndRunHarness(Language language, const std::string& symbol, const std::string& model,
                          std::string* output) const {
    const std::string compile =
        language == Language::kCxx17
            ? std::string("'" ARIADNE_CXX_COMPILER "' " ARIADNE_CXX_FLAGS " -x c++ -std=c++17")
            : "'" ARIADNE_C_COMPILER "' " ARIADNE_C_FLAGS +
                  std::string(language == Language::kC99 ? " -std=c99" : " -std=c11");
    // -I. for model_data.h, which the harness includes.
    const std::string flags =
        " -Wall -Wextra -Wpedantic -Werror -I. -I'" ARIADNE_RUNTIME_INCLUDE_DIR
        "' -DARIADNE_MODEL=" +
        symbol + " -DARIADNE_MODEL_SIZE=" + symbol + "_size";
    const fs::path library(ARIADNE_RUNTIME_LIBRARY);
    // The C++ driver links: the runtime needs the C++ standard library.
    const std::string command =
        compile + flags + " -c model_data.c -o model_data.o && " + compile + flags +
        " -c '" ARIADNE_EXPORT_C_HARNESS "' -o harness.o && '" ARIADNE_CXX_COMPILER
        "' " ARIADNE_CXX_FLAGS " model_data.o harness.o '" +
        library.string() + "' -Wl,-rpath,'" + library.parent_path().string() +
        "' -lm -o harness && ./harness '" + model + "'";
    const bool ok = Shell(command);
    *output = ShellOutput();
    return ok;
  }

  // A model of the published init (11.5 MB) with the tool, as a user makes one.
  void InitModel(const std::string& name) {
    const CliResult r = Run("init --seed 3 --out " + name);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  // A small model (a few tens of kilobytes), for compiling several times.
  void WriteSmallModel(const std::string& name, uint64_t seed = 5) {
    NetworkConfig network;
    network.embedding_dim = 16;
    network.heads = 2;
    network.encoder_layers = 2;
    network.feed_forward_dim = 32;
    model_io::Provenance provenance;
    provenance.source = "small */ model /* for export-c";
    std::vector<uint8_t> bytes;
    std::string error;
    ASSERT_TRUE(model_io::BuildModelFile(network, ObservationConfig{}, 80,
                                         model_io::InitTensors(network, NetworkRole::kPolicy, seed),
                                         model_io::InitTensors(network, NetworkRole::kCritic, seed),
                                         provenance, &bytes, &error))
        << error;
    ASSERT_TRUE(model_io::WriteFileBytes(Path(name), bytes, &error)) << error;
  }
};

TEST_F(ModelToolExportCTest, InitModelLoadsInPlaceFromTheCArray) {
  InitModel("m.ariadne");
  const CliResult r = Run("export-c m.ariadne --out model_data.c");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string header = ReadText(Path("model_data.h"));
  const std::string source = ReadText(Path("model_data.c"));
  // The default name: the model's file name made an identifier.
  EXPECT_TRUE(Contains(header, "extern const unsigned char m_ariadne[];"));
  EXPECT_TRUE(Contains(header, "extern const size_t m_ariadne_size;"));
  EXPECT_TRUE(Contains(header, "extern \"C\" {"));
  const std::string size = std::to_string(fs::file_size(Path("m.ariadne")));
  EXPECT_TRUE(Contains(source, "source: m.ariadne, " + size + " bytes"));
  EXPECT_TRUE(Contains(source, "provenance: init seed 3; ariadne-model "));
  EXPECT_TRUE(Contains(source, "#define ARIADNE_MODEL_ALIGN _Alignas(64)"));
  EXPECT_TRUE(Contains(source, "ARIADNE_MODEL_ALIGN const unsigned char m_ariadne[" + size + "]"));
  // 16 bytes to a line: the file's first bytes (a flatbuffer's root offset,
  // then the identifier "ARDN").
  EXPECT_TRUE(Contains(source, "\n  0x24, 0x00, 0x00, 0x00, 0x41, 0x52, 0x44, 0x4e, 0x00,"));

  std::string output;
  EXPECT_TRUE(BuildAndRunHarness(Language::kC11, "m_ariadne", "m.ariadne", &output)) << output;
  EXPECT_TRUE(Contains(output, "loaded in place: " + size + " bytes"));
}

// Each branch of the alignment guard (C++ alignas, C11 _Alignas, C99 with the
// GNU attribute), and a named array.
TEST_F(ModelToolExportCTest, CompilesAsC99C11AndCxx) {
  WriteSmallModel("small.ariadne");
  CliResult r = Run("export-c small.ariadne --out model_data.c --name tiny_model");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "tiny_model["));
  // A provenance that would end or nest the comment is defused.
  EXPECT_TRUE(Contains(ReadText(Path("model_data.c")), "small * / model / * for export-c"));
  for (const Language language : {Language::kC99, Language::kC11, Language::kCxx17}) {
    std::string output;
    EXPECT_TRUE(BuildAndRunHarness(language, "tiny_model", "small.ariadne", &output))
        << "language " << static_cast<int>(language) << ": " << output;
  }
  // The harness fails on an array that is not the file's bytes: another
  // seed's weights, of the same size.
  WriteSmallModel("other.ariadne", /*seed=*/6);
  ASSERT_EQ(fs::file_size(Path("other.ariadne")), fs::file_size(Path("small.ariadne")));
  std::string output;
  EXPECT_FALSE(BuildAndRunHarness(Language::kC11, "tiny_model", "other.ariadne", &output));
  EXPECT_TRUE(Contains(output, "memcmp(ARIADNE_MODEL, file, file_size) == 0")) << output;
}

TEST_F(ModelToolExportCTest, OutputIsDeterministic) {
  WriteSmallModel("small.ariadne");
  fs::create_directories(Path("a"));
  fs::create_directories(Path("b"));
  ASSERT_EQ(Run("export-c small.ariadne --out a/model_data.c").exit_code, 0);
  ASSERT_EQ(Run("export-c small.ariadne --out b/model_data.c").exit_code, 0);
  EXPECT_EQ(ReadText(Path("a/model_data.c")), ReadText(Path("b/model_data.c")));
  EXPECT_EQ(ReadText(Path("a/model_data.h")), ReadText(Path("b/model_data.h")));
  EXPECT_TRUE(Contains(ReadText(Path("a/model_data.h")), "small_ariadne_size;"));
}

// The default name is a C identifier whatever the model's file is called.
TEST_F(ModelToolExportCTest, DefaultNameIsAnIdentifier) {
  WriteSmallModel("2-run.ariadne");
  WriteSmallModel("int");
  ASSERT_EQ(Run("export-c 2-run.ariadne --out a.c").exit_code, 0);
  EXPECT_TRUE(Contains(ReadText(Path("a.h")), "extern const unsigned char model_2_run_ariadne[];"));
  ASSERT_EQ(Run("export-c int --out b.c").exit_code, 0);
  EXPECT_TRUE(Contains(ReadText(Path("b.h")), "extern const unsigned char int_model[];"));
  // A standard name, the C API's namespace and a run of odd characters.
  WriteSmallModel("stdin");
  WriteSmallModel("ariadne.ariadne");
  WriteSmallModel("my--model.ariadne");
  ASSERT_EQ(Run("export-c stdin --out c.c").exit_code, 0);
  EXPECT_TRUE(Contains(ReadText(Path("c.h")), "extern const unsigned char stdin_model[];"));
  ASSERT_EQ(Run("export-c ariadne.ariadne --out d.c").exit_code, 0);
  EXPECT_TRUE(
      Contains(ReadText(Path("d.h")), "extern const unsigned char model_ariadne_ariadne_model[];"));
  ASSERT_EQ(Run("export-c my--model.ariadne --out e.c").exit_code, 0);
  EXPECT_TRUE(Contains(ReadText(Path("e.h")), "extern const unsigned char my_model_ariadne[];"));
}

TEST_F(ModelToolExportCTest, RefusesBadInputs) {
  WriteSmallModel("small.ariadne");
  // A missing file and an invalid one: exit 1 with the loader's message, nothing written.
  CliResult r = Run("export-c absent.ariadne --out model_data.c");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "cannot open absent.ariadne"));
  const std::string bytes = ReadText(Path("small.ariadne"));
  std::string error;
  ASSERT_TRUE(model_io::WriteFileBytes(
      Path("cut.ariadne"), {reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size() / 2},
      &error))
      << error;
  r = Run("export-c cut.ariadne --out model_data.c");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.err, "cut.ariadne: model file is not a valid ariadne model"));
  EXPECT_FALSE(fs::exists(Path("model_data.c")));
  EXPECT_FALSE(fs::exists(Path("model_data.h")));

  // An output folder that does not exist: exit 2, before the model is read.
  r = Run("export-c cut.ariadne --out absent/model_data.c");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out: cannot write absent/model_data.c: no folder absent"))
      << r.err;

  // Bad command lines: exit 2.
  for (const char* name : {"1model", "my-model", "int", "_model", "__model", "''"}) {
    r = Run(std::string("export-c small.ariadne --out model_data.c --name ") + name);
    EXPECT_EQ(r.exit_code, 2) << name;
  }
  r = Run("export-c small.ariadne --out model_data.c --name my-model");
  EXPECT_TRUE(Contains(r.err, "'my-model' is not a C identifier"));
  EXPECT_FALSE(fs::exists(Path("model_data.c")));
}

// A name that would not compile beside the standard headers or ariadne.h is
// refused, each class with its own message, before anything is written.
TEST_F(ModelToolExportCTest, RefusesNamesThatWouldNotCompile) {
  WriteSmallModel("small.ariadne");
  const struct {
    const char* name;
    const char* message;
  } kCases[] = {
      // Keywords of C11, C23 and C++.
      {"for", "'for' is a C or C++ keyword"},
      {"static", "'static' is a C or C++ keyword"},
      {"restrict", "'restrict' is a C or C++ keyword"},
      {"typeof", "'typeof' is a C or C++ keyword"},
      {"nullptr", "'nullptr' is a C or C++ keyword"},
      // Standard macros, types, objects and functions.
      {"NULL", "'NULL' is a name of the C standard library"},
      {"EOF", "'EOF' is a name of the C standard library"},
      {"assert", "'assert' is a name of the C standard library"},
      {"errno", "'errno' is a name of the C standard library"},
      {"stdin", "'stdin' is a name of the C standard library"},
      {"offsetof", "'offsetof' is a name of the C standard library"},
      {"malloc", "'malloc' is a name of the C standard library"},
      {"main", "'main' is a name of the C standard library"},
      // Reserved patterns.
      {"_Model", "'_Model' is reserved: it starts with _"},
      {"__model", "'__model' is reserved: it starts with _"},
      {"my__model", "'my__model' is reserved: it holds __"},
      {"model_t", "'model_t' is reserved: it ends in _t"},
      {"EMODEL", "'EMODEL' is reserved: it is E and a capital"},
      {"strmodel", "'strmodel' is reserved: it is str, mem or wcs"},
      {"SIGMODEL", "'SIGMODEL' is reserved: it is SIG"},
      {"INT_MODEL_MAX", "'INT_MODEL_MAX' is reserved: it is an INT or UINT limit"},
      // The C API's own names and namespace.
      {"ariadne_planner", "'ariadne_planner' is in the ariadne_/ARIADNE_ namespace"},
      {"ariadne_planner_create", "'ariadne_planner_create' is in the ariadne_/ARIADNE_ namespace"},
      {"ARIADNE_OK", "'ARIADNE_OK' is in the ariadne_/ARIADNE_ namespace"},
      {"ARIADNE_MODEL_ALIGN", "'ARIADNE_MODEL_ALIGN' is in the ariadne_/ARIADNE_ namespace"},
  };
  for (const auto& c : kCases) {
    const CliResult r =
        Run(std::string("export-c small.ariadne --out model_data.c --name ") + c.name);
    EXPECT_EQ(r.exit_code, 2) << c.name;
    EXPECT_TRUE(Contains(r.err, c.message)) << c.name << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("model_data.c")));
  // Near misses are names like any other.
  EXPECT_EQ(Run("export-c small.ariadne --out model_data.c --name Null_model").exit_code, 0);
  EXPECT_EQ(Run("export-c small.ariadne --out model_data.c --name ariadne2_model").exit_code, 0);
}

TEST_F(ModelToolExportCTest, RefusesOutputsThatReplaceTheModel) {
  WriteSmallModel("small.ariadne");
  const std::string bytes = ReadText(Path("small.ariadne"));
  std::string error;
  EXPECT_EQ(Run("export-c small.ariadne --out model_data.txt").exit_code, 2);
  EXPECT_EQ(Run("export-c small.ariadne --out .c").exit_code, 2);
  EXPECT_EQ(Run("export-c small.ariadne").exit_code, 2);
  EXPECT_EQ(Run("export-c --out model_data.c").exit_code, 2);
  // The header beside the .c would replace the model.
  ASSERT_TRUE(model_io::WriteFileBytes(
      Path("small.h"), {reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, &error));
  const CliResult r = Run("export-c small.h --out small.c");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.err, "--out's header would replace the input M.ariadne small.h")) << r.err;
  EXPECT_FALSE(fs::exists(Path("model_data.c")));
}

}  // namespace
}  // namespace ariadne::tools
