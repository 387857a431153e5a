#include "ariadne/ariadne.h"

#include <cstdint>
#include <cstring>
#include <new>
#include <span>
#include <type_traits>

#include "ariadne/cell_values.h"
#include "ariadne/checked_size.h"
#include "ariadne/grid_view.h"
#include "ariadne/model.h"
#include "ariadne/planner.h"
#include "ariadne/planning/arena.h"
#include "ariadne/status.h"

namespace ariadne::internal {

// What a live handle holds: destroyed by ariadne_planner_destroy().
struct PlannerCore {
  Model model;
  Planner planner;
};

// Written at create and at destroy, checked by every call: a destroyed
// handle keeps kDeadHandle in memory that is still the caller's arena.
inline constexpr uint64_t kLiveHandle = 0x41524944'4e45'4c56ull;  // "ARIDNELV"
inline constexpr uint64_t kDeadHandle = 0x41524944'4e45'4444ull;  // "ARIDNEDD"

}  // namespace ariadne::internal

// The handle, at the caller's arena's first 64-byte aligned byte; the
// Planner's own arena follows it (the picture in ariadne.h). Trivially
// destructible, so that its `magic` outlives the core it guards: destroy ends
// only the core's lifetime, and later calls read a live object.
struct ariadne_planner {
  uint64_t magic = ariadne::internal::kLiveHandle;
  const char* last_error = "ok";
  ariadne::internal::PlannerCore* core = nullptr;
  alignas(ariadne::internal::PlannerCore) std::byte
      core_storage[sizeof(ariadne::internal::PlannerCore)];
};

namespace ariadne {
namespace {

static_assert(ARIADNE_OK == int(StatusCode::kOk));
static_assert(ARIADNE_INVALID_ARGUMENT == int(StatusCode::kInvalidArgument));
static_assert(ARIADNE_CAPACITY_EXCEEDED == int(StatusCode::kCapacityExceeded));
static_assert(ARIADNE_FAILED_PRECONDITION == int(StatusCode::kFailedPrecondition));
static_assert(ARIADNE_OUT_OF_RANGE == int(StatusCode::kOutOfRange));
static_assert(ARIADNE_DATA_LOSS == int(StatusCode::kDataLoss));
static_assert(ARIADNE_CELL_OCCUPIED == kCellOccupied && ARIADNE_CELL_UNKNOWN == kCellUnknown &&
              ARIADNE_CELL_FREE == kCellFree);
static_assert(ARIADNE_CELLS_PUBLISHED == int(CellEncoding::kPublished) &&
              ARIADNE_CELLS_ROS_OCCUPANCY == int(CellEncoding::kRosOccupancy));
static_assert(ARIADNE_EXPLORING == int(ExplorationState::kExploring) &&
              ARIADNE_DONE_NO_FRONTIERS == int(ExplorationState::kDoneNoFrontiers) &&
              ARIADNE_DONE_NO_REACHABLE_FRONTIER ==
                  int(ExplorationState::kDoneNoReachableFrontier) &&
              ARIADNE_STUCK == int(ExplorationState::kStuck));
static_assert(alignof(ariadne_planner) <= planning::kArenaAlign);
static_assert(std::is_trivially_destructible_v<ariadne_planner>);

constexpr const char* kNullPlanner = "planner is null";
constexpr const char* kDestroyedPlanner = "planner was destroyed";
constexpr const char* kNotPlanner = "planner is not a handle from ariadne_planner_create()";

// Whether `planner` may be used: not null, and live rather than destroyed
// (ariadne.h states how far a destroyed handle can be told).
Status CheckHandle(const ariadne_planner* planner) {
  ARIADNE_ENSURE(planner != nullptr, kInvalidArgument, kNullPlanner);
  ARIADNE_ENSURE(planner->magic != internal::kDeadHandle, kFailedPrecondition, kDestroyedPlanner);
  ARIADNE_ENSURE(planner->magic == internal::kLiveHandle && planner->core != nullptr,
                 kInvalidArgument, kNotPlanner);
  return Status::Ok();
}
constexpr const char* kArenaTooSmall = "arena smaller than ariadne_planner_arena_size()";

ariadne_status Code(const Status& status) { return static_cast<ariadne_status>(status.code()); }

ariadne_status Report(const Status& status, const char** error) {
  if (error != nullptr) *error = status.message();
  return Code(status);
}

ariadne_status Record(ariadne_planner* planner, const Status& status) {
  planner->last_error = status.message();
  return Code(status);
}

Status ToConfig(const ariadne_config* config, PlannerConfig* out) {
  ARIADNE_ENSURE(config != nullptr, kInvalidArgument,
                 "config is null (start from ariadne_default_config())");
  ARIADNE_ENSURE(config->max_nodes >= 0, kInvalidArgument, "max_nodes must be >= 0");
  *out = {.max_nodes = config->max_nodes,
          .greedy = config->greedy != 0,
          .seed = config->seed,
          .oscillation_guard = config->oscillation_guard != 0,
          .deployment_guards = config->deployment_guards != 0};
  return Status::Ok();
}

Status ToGridView(const ariadne_grid* grid, GridView* out) {
  ARIADNE_ENSURE(grid != nullptr, kInvalidArgument, "grid is null");
  // A C caller may store any int in the enum field, which C++ may not load
  // as the enum (UBSan: invalid enum load): it is read as its integer, and
  // checked before the cast, as CellEncoding is 8 bits wide and would wrap.
  std::underlying_type_t<ariadne_cell_encoding> encoding;
  static_assert(sizeof encoding == sizeof grid->encoding);
  std::memcpy(&encoding, &grid->encoding, sizeof encoding);
  ARIADNE_ENSURE(encoding == ARIADNE_CELLS_PUBLISHED || encoding == ARIADNE_CELLS_ROS_OCCUPANCY,
                 kInvalidArgument, "grid cell encoding is not a known encoding");
  ARIADNE_ENSURE(grid->width >= 1 && grid->height >= 1, kInvalidArgument,
                 "grid width and height must be >= 1");
  ARIADNE_ENSURE(grid->stride >= grid->width, kInvalidArgument, "grid stride is below its width");
  // The last row needs only `width` bytes; the sizes are the caller's, so the
  // arithmetic must not wrap into a small length.
  size_t rows = 0;
  size_t reach = 0;
  ARIADNE_ENSURE(CheckedMul(grid->height - 1, grid->stride, &rows) &&
                     CheckedAdd(rows, grid->width, &reach) && reach <= grid->cells_bytes,
                 kInvalidArgument,
                 "grid cells_bytes is below (height - 1) * stride + width: the rows reach past "
                 "the cells");
  *out = {grid->cells,
          grid->width,
          grid->height,
          grid->stride,
          CellEncoding(encoding),
          grid->occupied_threshold};
  return Status::Ok();
}

Status LoadModel(const void* bytes, size_t size, Model* model) {
  ARIADNE_ENSURE(bytes != nullptr, kInvalidArgument, "model bytes are null");
  return model->Load({static_cast<const uint8_t*>(bytes), size});
}

// The arena the layout of ariadne.h needs: the handle, then the planner's;
// 0 for an invalid model or config.
size_t ArenaBytes(const Model& model, const PlannerConfig& config) {
  return planning::ArenaBytesForParts(
      {planning::PlacedBytes<ariadne_planner>(), Planner::RequiredArenaBytes(model, config)});
}

// Loads the model into the handle and initialises its planner on the rest
// of `arena`, from `cursor` (just past the handle) on.
Status Init(const void* model_bytes, size_t model_size, const PlannerConfig& config,
            std::span<std::byte> arena, planning::ArenaCursor& cursor, ariadne_planner* handle) {
  internal::PlannerCore& core = *handle->core;
  ARIADNE_RETURN_IF_ERROR(LoadModel(model_bytes, model_size, &core.model));
  const size_t need = ArenaBytes(core.model, config);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "model or planner config is invalid");
  ARIADNE_ENSURE(arena.size() >= need, kCapacityExceeded, kArenaTooSmall);
  const size_t rest = arena.size() - size_t(cursor.base() - arena.data()) - cursor.used();
  return core.planner.Init(core.model, config, {cursor.Take(rest), rest});
}

// Ends the core's lifetime and marks the handle, which stays readable.
void Kill(ariadne_planner* handle) {
  handle->core->~PlannerCore();
  handle->core = nullptr;
  handle->magic = internal::kDeadHandle;
}

Status ArenaSize(const void* model_bytes, size_t model_size, const ariadne_config* config,
                 size_t* out_bytes) {
  ARIADNE_ENSURE(out_bytes != nullptr, kInvalidArgument, "out_bytes is null");
  PlannerConfig planner_config;
  ARIADNE_RETURN_IF_ERROR(ToConfig(config, &planner_config));
  Model model;
  ARIADNE_RETURN_IF_ERROR(LoadModel(model_bytes, model_size, &model));
  const size_t bytes = ArenaBytes(model, planner_config);
  ARIADNE_ENSURE(bytes > 0, kInvalidArgument, "model or planner config is invalid");
  *out_bytes = bytes;
  return Status::Ok();
}

Status Create(const void* model_bytes, size_t model_size, const ariadne_config* config, void* arena,
              size_t arena_bytes, ariadne_planner** out) {
  ARIADNE_ENSURE(out != nullptr, kInvalidArgument, "out is null");
  *out = nullptr;
  ARIADNE_ENSURE(arena != nullptr, kInvalidArgument, "arena is null");
  PlannerConfig planner_config;
  ARIADNE_RETURN_IF_ERROR(ToConfig(config, &planner_config));
  // The handle must fit before the model can be loaded into it.
  const std::span<std::byte> block(static_cast<std::byte*>(arena), arena_bytes);
  planning::ArenaCursor cursor;
  std::unique_ptr<std::byte[]> unused;  // `block` is never empty here.
  ARIADNE_RETURN_IF_ERROR(
      planning::AcquireArena(planning::ArenaBytesFor(planning::PlacedBytes<ariadne_planner>()),
                             block, &unused, kArenaTooSmall, &cursor));
  auto* handle = planning::Place<ariadne_planner>(cursor);
  handle->core = new (handle->core_storage) internal::PlannerCore();
  const Status status = Init(model_bytes, model_size, planner_config, block, cursor, handle);
  if (!status.ok()) {
    Kill(handle);
    return status;
  }
  *out = handle;
  return Status::Ok();
}

}  // namespace
}  // namespace ariadne

extern "C" {

ariadne_config ariadne_default_config(void) {
  const ariadne::PlannerConfig defaults;
  return {.max_nodes = defaults.max_nodes,
          .greedy = defaults.greedy ? 1 : 0,
          .seed = defaults.seed,
          .oscillation_guard = defaults.oscillation_guard ? 1 : 0,
          .deployment_guards = defaults.deployment_guards ? 1 : 0};
}

const char* ariadne_status_name(ariadne_status status) {
  return ariadne::StatusCodeName(static_cast<ariadne::StatusCode>(status));
}

const char* ariadne_exploration_state_message(ariadne_exploration_state state) {
  // Checked before the cast: ExplorationState is 8 bits wide and would wrap.
  if (state < ARIADNE_EXPLORING || state > ARIADNE_STUCK) return "unknown exploration state";
  return ariadne::ExplorationStateMessage(static_cast<ariadne::ExplorationState>(state));
}

ariadne_status ariadne_planner_arena_size(const void* model_bytes, size_t model_size,
                                          const ariadne_config* config, size_t* out_bytes,
                                          const char** error) {
  return ariadne::Report(ariadne::ArenaSize(model_bytes, model_size, config, out_bytes), error);
}

ariadne_status ariadne_planner_create(const void* model_bytes, size_t model_size,
                                      const ariadne_config* config, void* arena, size_t arena_bytes,
                                      ariadne_planner** out, const char** error) {
  return ariadne::Report(ariadne::Create(model_bytes, model_size, config, arena, arena_bytes, out),
                         error);
}

ariadne_status ariadne_planner_destroy(ariadne_planner* planner) {
  if (planner == nullptr) return ARIADNE_OK;
  if (const ariadne::Status s = ariadne::CheckHandle(planner); !s.ok()) return ariadne::Code(s);
  ariadne::Kill(planner);
  return ARIADNE_OK;
}

ariadne_status ariadne_planner_map_size(const ariadne_planner* planner, int* width, int* height) {
  if (const ariadne::Status s = ariadne::CheckHandle(planner); !s.ok()) return ariadne::Code(s);
  if (width == nullptr || height == nullptr) return ARIADNE_INVALID_ARGUMENT;
  *width = planner->core->model.observation_config().map_width;
  *height = planner->core->model.observation_config().map_height;
  return ARIADNE_OK;
}

ariadne_status ariadne_planner_reset(ariadne_planner* planner, const ariadne_grid* grid,
                                     ariadne_point start) {
  using namespace ariadne;
  if (const Status s = CheckHandle(planner); !s.ok()) return Code(s);
  GridView view;
  Status status = ToGridView(grid, &view);
  if (status.ok()) status = planner->core->planner.Reset(view, {start.x, start.y});
  return Record(planner, status);
}

ariadne_status ariadne_planner_update(ariadne_planner* planner, const ariadne_grid* grid,
                                      ariadne_point robot, ariadne_window changed) {
  using namespace ariadne;
  if (const Status s = CheckHandle(planner); !s.ok()) return Code(s);
  GridView view;
  Status status = ToGridView(grid, &view);
  if (status.ok()) {
    status = planner->core->planner.Update(view, {robot.x, robot.y},
                                           {changed.x0, changed.y0, changed.x1, changed.y1});
  }
  return Record(planner, status);
}

ariadne_status ariadne_planner_plan(ariadne_planner* planner, ariadne_plan* out) {
  using namespace ariadne;
  if (const Status s = CheckHandle(planner); !s.ok()) return Code(s);
  if (out == nullptr) return Record(planner, Status(StatusCode::kInvalidArgument, "out is null"));
  PlanResult result;
  const Status status = planner->core->planner.Plan(&result);
  *out = {.target = {result.target.x, result.target.y},
          .node = result.node,
          .action = result.action,
          .log_probs = result.log_probs.empty() ? nullptr : result.log_probs.data(),
          .action_count = int(result.log_probs.size()),
          .fallback = result.fallback ? 1 : 0,
          .done = result.done() ? 1 : 0,
          .exploration = static_cast<ariadne_exploration_state>(result.exploration)};
  return Record(planner, status);
}

const char* ariadne_planner_last_error(const ariadne_planner* planner) {
  if (const ariadne::Status s = ariadne::CheckHandle(planner); !s.ok()) return s.message();
  return planner->last_error;
}

}  // extern "C"
