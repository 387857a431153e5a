// libFuzzer target: a model file from anywhere (over the air, say) through
// Model::Load and, when it loads, a Planner's Init on it. Neither may crash,
// read outside the bytes or allocate without bound.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/planner.h"

namespace {

// Planners larger than this are not created: Init would take the memory the
// model asks for, which a valid file may make large.
constexpr size_t kMaxArenaBytes = size_t{64} << 20;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Model::Load wants 4-byte aligned bytes, as a file read into memory is.
  std::vector<uint32_t> aligned((size + 3) / 4);
  if (size > 0) std::memcpy(aligned.data(), data, size);
  ariadne::Model model;
  const ariadne::Status status =
      model.Load({reinterpret_cast<const uint8_t*>(aligned.data()), size});
  if (!status.ok()) return 0;
  const ariadne::PlannerConfig config;
  const size_t need = ariadne::Planner::RequiredArenaBytes(model, config);
  if (need == 0 || need > kMaxArenaBytes) return 0;
  ariadne::Planner planner;
  (void)planner.Init(model, config);
  return 0;
}
