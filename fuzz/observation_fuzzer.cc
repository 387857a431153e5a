// libFuzzer target: the grid-view and observation path of the Planner a
// robot runs. The input is a grid (any size up to 80 x 24 against the
// model's 64 x 16, any stride, either encoding, any cell bytes), robot
// positions anywhere, and further grids for the updates; every call must
// return a status and leave a defined result.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/model.h"
#include "ariadne/observation_config.h"
#include "ariadne/planner.h"
#include "model_io/model_writer.h"
#include "tests/runtime/corridor_setting.h"

namespace {

// A tiny untrained model, made once.
const ariadne::Model& TinyModel() {
  static std::vector<uint8_t> bytes;
  static ariadne::Model model;
  if (!model.loaded()) {
    const ariadne::NetworkConfig n = ariadne::testing::CorridorNetwork();
    std::string error;
    if (!ariadne::model_io::BuildModelFile(
            n, ariadne::testing::CorridorConfig(), 20, ariadne::model_io::InitTensors(n, ariadne::NetworkRole::kPolicy, 1),
            {}, ariadne::model_io::Provenance{}, &bytes, &error) ||
        !model.Load(bytes).ok()) {
      __builtin_trap();  // A bug of this harness, not of the input.
    }
  }
  return model;
}

// Reads the input front to back; zeros once it runs out.
class Input {
 public:
  Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  bool empty() const { return pos_ >= size_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

// A grid of the input's choosing, backed by `storage`.
ariadne::GridView NextGrid(Input& in, std::vector<uint8_t>& storage) {
  ariadne::GridView view;
  // Mostly the model's size, sometimes another.
  const uint8_t shape = in.Byte();
  view.width = shape & 1 ? 64 : int(in.Byte() % 81);
  view.height = shape & 2 ? 16 : int(in.Byte() % 25);
  view.stride = view.width + (shape & 4 ? int(in.Byte() % 8) : 0);
  view.encoding = shape & 8 ? ariadne::CellEncoding::kRosOccupancy : ariadne::CellEncoding::kPublished;
  view.occupied_threshold = int(in.Byte() % 128);
  storage.assign(size_t(view.stride) * size_t(view.height), 0);
  // Runs of one byte: maps are mostly long runs of one value.
  for (size_t i = 0; i < storage.size();) {
    const uint8_t value = in.Byte();
    const size_t run = 1 + in.Byte() % 64;
    for (size_t j = 0; j < run && i < storage.size(); ++j) storage[i++] = value;
  }
  view.cells = view.height > 0 ? storage.data() : nullptr;
  return view;
}

ariadne::Point NextPoint(Input& in) {
  return {int(in.Byte() % 80) - 8, int(in.Byte() % 32) - 8};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static ariadne::Planner* planner = [] {
    auto* p = new ariadne::Planner;
    if (!p->Init(TinyModel(), {}).ok()) __builtin_trap();
    return p;
  }();
  Input in(data, size);
  std::vector<uint8_t> storage;
  const ariadne::GridView grid = NextGrid(in, storage);
  if (!planner->Reset(grid, NextPoint(in)).ok()) return 0;
  for (int step = 0; step < 8 && !in.empty(); ++step) {
    ariadne::PlanResult plan;
    const ariadne::Status status = planner->Plan(&plan);
    if (!status.ok() || plan.node < 0) {
      if (plan.node >= 0 || !plan.log_probs.empty()) __builtin_trap();  // Not the defined result.
      return 0;
    }
    std::vector<uint8_t> next_storage;
    const ariadne::GridView next = NextGrid(in, next_storage);
    // The plan's target, or a position of the input's choosing.
    const ariadne::Point robot = in.Byte() & 1 ? plan.target : NextPoint(in);
    const ariadne::Window changed{int(in.Byte() % 80) - 8, int(in.Byte() % 32) - 8,
                                  int(in.Byte() % 80) - 8, int(in.Byte() % 32) - 8};
    (void)planner->Update(next, robot, changed);
  }
  return 0;
}
