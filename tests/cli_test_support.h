// Running the project's executables from tests: a per-test scratch folder,
// the exit code and both output streams, and a substring matcher.
#ifndef ARIADNE_TESTS_CLI_TEST_SUPPORT_H_
#define ARIADNE_TESTS_CLI_TEST_SUPPORT_H_

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/test_paths.h"

namespace ariadne::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

inline ::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// A fixture with a fresh folder per test (kept when the test fails) in which
// Run() starts build/bin/<tool>.
class CliTest : public ::testing::Test {
 protected:
  explicit CliTest(std::string tool) : tool_(std::move(tool)) {}

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id too: two suites (a plain and a sanitizer build) may run at once.
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (tool_ + "_" + info->test_suite_name() + "_" + info->name() + "_" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Runs the tool with `args` (already shell-quoted where needed) in the
  // test's folder, so that default outputs land there too.
  CliResult Run(const std::string& args) const {
    const std::string binary = (BinDir() / tool_).string();
    const std::string command = "cd '" + dir_.string() + "' && '" + binary + "' " + args + " >'" +
                                Path("stdout.txt") + "' 2>'" + Path("stderr.txt") + "'";
    const int status = std::system(command.c_str());
    CliResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = ReadText(Path("stdout.txt"));
    result.err = ReadText(Path("stderr.txt"));
    return result;
  }

  std::string tool_;
  std::filesystem::path dir_;
};

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_CLI_TEST_SUPPORT_H_
