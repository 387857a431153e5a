// Memory budgets of the runtime at the published sizes: the arena
// a Planner takes, and the deepest stack a Plan() call can reach. Each is
// pinned to its measured value; the test fails when it grows by more than 3 %
// (a regression to look at) or shrinks by more than 3 % (a pin to update).
//
// The stack comes from GCC's -fcallgraph-info=su, which runtime/ is built
// with: per function its frame size and its calls. The deepest path from
// Planner::Plan adds the frames along it; an indirect call counts as the
// deepest of its possible callees: a dense kernel of any instruction set
// (called through their table), or the learned policy's Plan() (the rules
// call their GraphPlanner virtually, and a Planner over the model holds the
// policy). Frames of libc and libstdc++ are not in the graph.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/planner.h"
#include "model_io/model_writer.h"

namespace ariadne {
namespace {

// Measured on the portable x86-64 build (GCC 12, Release) on 2026-12-22:
// the arena with the embedding's feature-major input and the decoder's
// per-head vectors, the stack through the chunked neighbour attention (the
// rules' two frames and the policy's virtual Plan() on the way to the
// kernels).
constexpr size_t kPublishedArenaBytes = 7469440;
constexpr int64_t kPlanStackBytes = 4000;
constexpr double kTolerance = 0.03;

void ExpectWithinPin(double value, double pin, const char* what) {
  EXPECT_LE(value, pin * (1.0 + kTolerance))
      << what << " grew by more than 3 %: " << value << " bytes against the pinned " << pin;
  EXPECT_GE(value, pin * (1.0 - kTolerance))
      << what << " shrank by more than 3 %: " << value << " bytes; update the pin from " << pin;
}

TEST(BudgetsTest, PlannerArenaAtThePublishedSizes) {
  const NetworkConfig network;  // The published sizes.
  const ObservationConfig observation;
  std::vector<uint8_t> bytes;
  std::string error;
  ASSERT_TRUE(model_io::BuildModelFile(network, observation, 80,
                                       model_io::InitTensors(network, NetworkRole::kPolicy, 1), {},
                                       model_io::Provenance{}, &bytes, &error))
      << error;
  Model model;
  ASSERT_TRUE(model.Load(bytes).ok());
  const size_t arena = Planner::RequiredArenaBytes(model, {});
  std::printf("Planner arena at the published sizes: %zu bytes (%.2f MiB)\n", arena,
              double(arena) / (1 << 20));
  ExpectWithinPin(double(arena), double(kPublishedArenaBytes), "the Planner's arena");
}

// The arena of a Planner over a classical planner at capacities of 1, 4, 16
// and 64 times the paper's area with a viewpoint every 20 cells
// (ObservationConfig::WithSpacedLattice), as docs/firmware.md lists them:
// what a robot's map of that size costs the observation and the rules.
TEST(BudgetsTest, PlannerArenaAtLargerCapacities) {
  const struct {
    int width, height;
    size_t pinned;
  } sizes[] = {// Measured 2026-12-18, as kPublishedArenaBytes.
               {640, 480, 777856},
               {1280, 960, 3105024},
               {2560, 1920, 12413376},
               {5120, 3840, 49646464}};
  for (const auto& size : sizes) {
    const ObservationConfig capacity =
        ObservationConfig{}.WithSpacedLattice(size.width, size.height, 20);
    ASSERT_TRUE(capacity.Validate().ok()) << capacity.Validate().message();
    const size_t arena = Planner::RequiredArenaBytes(capacity, {});
    std::printf("Planner arena at %d x %d, spacing 20: %zu bytes (%.2f MiB)\n", size.width,
                size.height, arena, double(arena) / (1 << 20));
    ExpectWithinPin(double(arena), double(size.pinned), "the arena at this capacity");
  }
}

struct CallGraph {
  std::map<std::string, int64_t> frame;    // Mangled name -> frame bytes.
  std::map<std::string, std::string> label;  // Mangled name -> readable name.
  std::set<std::string> dynamic;            // Frames of unbounded size (alloca, VLAs).
  std::map<std::string, std::vector<std::string>> calls;
  std::set<std::string> kernels;            // Functions of dense_kernels_target.cc.
};

// An indirect call: from the rules' file a GraphPlanner's, elsewhere a kernel's.
constexpr const char* kIndirect = "__indirect_call";
constexpr const char* kVirtualPlan = "__indirect_call of the rules";

// The policy's GraphPlanner::Plan(), the virtual call a Planner's rules make.
constexpr const char* kPolicyPlan =
    "_ZN7ariadne8planning18PolicyGraphPlanner4PlanERKNS_8GridViewERKNS_18ObservationBuilderEPi";

// Reads every .ci file under `dir` (VCG graphs, one per object file).
CallGraph ReadCallGraphs(const std::filesystem::path& dir) {
  CallGraph g;
  const std::regex node(R"re(node: \{ title: "([^"]+)" label: "([^\\"]*)\\n[^\\]*\\n(\d+) bytes \(([a-z,]+)\)")re");
  const std::regex edge(R"re(edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)")re");
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".ci") continue;
    const bool kernel_file = entry.path().filename().string().find("dense_kernels_target") == 0;
    const bool rules_file = entry.path().filename().string().find("guarded_graph_planner") == 0;
    std::ifstream in(entry.path());
    std::string line;
    std::smatch m;
    while (std::getline(in, line)) {
      if (std::regex_search(line, m, node)) {
        g.frame[m[1]] = std::max<int64_t>(g.frame[m[1]], std::stoll(m[3]));
        g.label[m[1]] = m[2];
        // "dynamic,bounded" (a realigned frame) has a bound; "dynamic" alone has none.
        if (m[4].str() == "dynamic") g.dynamic.insert(m[1]);
        if (kernel_file) g.kernels.insert(m[1]);
      } else if (std::regex_search(line, m, edge)) {
        g.calls[m[1]].push_back(rules_file && m[2] == kIndirect ? kVirtualPlan : m[2].str());
      }
    }
  }
  g.calls[kIndirect].assign(g.kernels.begin(), g.kernels.end());
  g.calls[kVirtualPlan] = {kPolicyPlan};
  return g;
}

// The deepest stack from `fn` down, and the path to it.
int64_t Deepest(const CallGraph& g, const std::string& fn, std::map<std::string, int64_t>& memo,
                std::set<std::string>& on_path, std::map<std::string, std::string>& next) {
  if (auto it = memo.find(fn); it != memo.end()) return it->second;
  if (on_path.count(fn)) {
    ADD_FAILURE() << "recursion through " << fn << ": the stack has no bound";
    return 0;
  }
  on_path.insert(fn);
  int64_t below = 0;
  std::vector<std::string> callees;
  if (auto it = g.calls.find(fn); it != g.calls.end()) callees = it->second;
  for (const std::string& callee : callees) {
    const int64_t d = Deepest(g, callee, memo, on_path, next);
    if (d > below) below = d, next[fn] = callee;
  }
  on_path.erase(fn);
  const auto frame = g.frame.find(fn);
  return memo[fn] = below + (frame != g.frame.end() ? frame->second : 0);
}

TEST(BudgetsTest, DeepestStackOfAPlanCall) {
#if !defined(ARIADNE_STACK_PIN_BUILD)
  GTEST_SKIP() << "the pin is for GCC's portable x86-64 Release build, without sanitizers";
#endif
  const std::filesystem::path dir = ARIADNE_RUNTIME_OBJECT_DIR;
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " is missing";
  const CallGraph g = ReadCallGraphs(dir);
  if (g.frame.empty()) GTEST_SKIP() << "no -fcallgraph-info output (a compiler other than GCC)";
  const std::string plan = "_ZN7ariadne7Planner4PlanEPNS_10PlanResultE";
  ASSERT_TRUE(g.frame.count(plan)) << "Planner::Plan is not in the call graph";
  ASSERT_FALSE(g.kernels.empty()) << "no kernel in the call graph";
  ASSERT_TRUE(g.frame.count(kPolicyPlan)) << "PolicyGraphPlanner::Plan is not in the call graph";
  for (const std::string& fn : g.dynamic) ADD_FAILURE() << g.label.at(fn) << ": frame of unbounded size";
  std::map<std::string, int64_t> memo;
  std::set<std::string> on_path;
  std::map<std::string, std::string> next;
  const int64_t deepest = Deepest(g, plan, memo, on_path, next);
  std::string path;
  for (std::string fn = plan; !fn.empty();) {
    const auto frame = g.frame.find(fn);
    path += "  " + (g.label.count(fn) ? g.label.at(fn) : fn) + ": " +
            std::to_string(frame != g.frame.end() ? frame->second : 0) + " bytes\n";
    const auto it = next.find(fn);
    fn = it != next.end() ? it->second : "";
  }
  std::printf("deepest stack of Planner::Plan: %lld bytes\n%s", (long long)deepest, path.c_str());
  ExpectWithinPin(double(deepest), double(kPlanStackBytes), "the deepest stack of Plan()");
}

}  // namespace
}  // namespace ariadne
