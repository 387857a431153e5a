/* The C API (ariadne.h), compiled as C99: the whole cycle on a hand-made map
 * and every error path a firmware caller can hit.
 *
 * Usage: c_api_test MODEL.ariadne (any valid model; ctest passes one written
 * by `ariadne-model init`). Exits 0 when every check passed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../c_check.h"
#include "ariadne/ariadne.h"

#define CHECK_STATUS(expr, expected)                                                         \
  do {                                                                                       \
    const ariadne_status got_ = (expr);                                                      \
    if (got_ != (expected)) {                                                                \
      fprintf(stderr, "%s:%d: %s gave \"%s\", expected \"%s\"\n", __FILE__, __LINE__, #expr, \
              ariadne_status_name(got_), ariadne_status_name(expected));                     \
      ++g_failures;                                                                          \
    }                                                                                        \
  } while (0)

/* The model file, read whole into a malloc'd (so suitably aligned) buffer. */
typedef struct {
  unsigned char* bytes;
  size_t size;
} Buffer;

static int ReadFile(const char* path, Buffer* out) {
  FILE* f = fopen(path, "rb");
  long size;
  if (f == NULL) return 0;
  if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) != 0) {
    fclose(f);
    return 0;
  }
  out->size = (size_t)size;
  out->bytes = (unsigned char*)malloc(out->size);
  if (out->bytes == NULL || fread(out->bytes, 1, out->size, f) != out->size) {
    fclose(f);
    return 0;
  }
  fclose(f);
  return 1;
}

/* The model's map, all unknown but for a free room; the robot stands in it. */
enum { kRoomX0 = 240, kRoomY0 = 160, kRoomX1 = 400, kRoomY1 = 320 };
static const ariadne_point kStart = {320, 240};

typedef struct {
  unsigned char* cells;
  ariadne_grid grid;
} Map;

static Map MakeMap(int width, int height) {
  Map map;
  int x, y;
  map.cells = (unsigned char*)malloc((size_t)width * height);
  memset(map.cells, ARIADNE_CELL_UNKNOWN, (size_t)width * height);
  for (y = kRoomY0; y <= kRoomY1; ++y) {
    for (x = kRoomX0; x <= kRoomX1; ++x) map.cells[(size_t)y * width + x] = ARIADNE_CELL_FREE;
  }
  map.grid.cells = map.cells;
  map.grid.width = width;
  map.grid.height = height;
  map.grid.stride = width;
  map.grid.encoding = ARIADNE_CELLS_PUBLISHED;
  map.grid.occupied_threshold = 65;
  map.grid.cells_bytes = (size_t)width * height;
  return map;
}

static unsigned char CellAt(const Map* map, ariadne_point p) {
  return map->cells[(size_t)p.y * map->grid.stride + p.x];
}

/* A plan must name a neighbour of the robot (never the robot's own node,
 * which the policy masks) in free space, with a normalised distribution
 * whose greedy choice is its most likely action unless the guard overrode it. */
static void CheckPlan(const ariadne_plan* plan, const Map* map, ariadne_point robot) {
  int i;
  double sum = 0.0;
  CHECK(plan->action_count == 20); /* k of the published network. */
  CHECK(plan->log_probs != NULL);
  CHECK(plan->action >= 0 && plan->action < plan->action_count);
  CHECK(plan->node > 0);
  CHECK(plan->target.x != robot.x || plan->target.y != robot.y);
  CHECK(plan->target.x >= kRoomX0 && plan->target.x <= kRoomX1);
  CHECK(plan->target.y >= kRoomY0 && plan->target.y <= kRoomY1);
  CHECK(CellAt(map, plan->target) == ARIADNE_CELL_FREE);
  if (plan->log_probs == NULL || plan->action < 0 || plan->action >= plan->action_count) return;
  for (i = 0; i < plan->action_count; ++i) {
    sum += exp(plan->log_probs[i]);
    if (!plan->fallback) CHECK(plan->log_probs[i] <= plan->log_probs[plan->action]);
  }
  CHECK(fabs(sum - 1.0) < 1e-4);
}

static void TestStatusAndConfig(void) {
  const ariadne_config config = ariadne_default_config();
  CHECK(config.max_nodes == 0);
  CHECK(config.greedy == 1);
  CHECK(config.seed == 1);
  CHECK(config.oscillation_guard == 1);
  CHECK(config.deployment_guards == 1);
  CHECK(strcmp(ariadne_status_name(ARIADNE_OK), "ok") == 0);
  CHECK(strcmp(ariadne_status_name(ARIADNE_CAPACITY_EXCEEDED), "capacity exceeded") == 0);
  CHECK(strcmp(ariadne_status_name(ARIADNE_DATA_LOSS), "data loss") == 0);
  CHECK(strcmp(ariadne_exploration_state_message(ARIADNE_EXPLORING), "exploring") == 0);
  CHECK(strstr(ariadne_exploration_state_message(ARIADNE_DONE_NO_FRONTIERS), "done") != NULL);
  CHECK(strstr(ariadne_exploration_state_message(ARIADNE_DONE_NO_REACHABLE_FRONTIER),
               "reachable") != NULL);
  CHECK(strstr(ariadne_exploration_state_message(ARIADNE_STUCK), "stuck") != NULL);
  CHECK(strcmp(ariadne_exploration_state_message((ariadne_exploration_state)259),
               "unknown exploration state") == 0);
}

/* A plan without a target: node and action -1, no distribution. */
static void CheckNoTarget(const ariadne_plan* plan, ariadne_exploration_state expected) {
  CHECK(plan->node == -1);
  CHECK(plan->action == -1);
  CHECK(plan->target.x == -1 && plan->target.y == -1);
  CHECK(plan->log_probs == NULL);
  CHECK(plan->action_count == 0);
  CHECK(plan->fallback == 0);
  CHECK(plan->exploration == expected);
  CHECK(plan->done == (expected == ARIADNE_DONE_NO_FRONTIERS ||
                       expected == ARIADNE_DONE_NO_REACHABLE_FRONTIER));
}

/* A plan that was written over `stale` values. */
static ariadne_plan StalePlan(void) {
  ariadne_plan plan;
  memset(&plan, 0x5a, sizeof plan);
  return plan;
}

static void TestArenaSizeErrors(const Buffer* model) {
  const ariadne_config config = ariadne_default_config();
  ariadne_config negative = config;
  size_t bytes = 0;
  const char* error = NULL;
  CHECK_STATUS(ariadne_planner_arena_size(NULL, model->size, &config, &bytes, &error),
               ARIADNE_INVALID_ARGUMENT);
  CHECK(error != NULL && strstr(error, "model") != NULL);
  CHECK_STATUS(ariadne_planner_arena_size(model->bytes, model->size, NULL, &bytes, &error),
               ARIADNE_INVALID_ARGUMENT);
  CHECK(error != NULL && strstr(error, "config") != NULL);
  CHECK_STATUS(ariadne_planner_arena_size(model->bytes, model->size, &config, NULL, &error),
               ARIADNE_INVALID_ARGUMENT);
  negative.max_nodes = -1;
  CHECK_STATUS(ariadne_planner_arena_size(model->bytes, model->size, &negative, &bytes, &error),
               ARIADNE_INVALID_ARGUMENT);
  CHECK(error != NULL && strstr(error, "max_nodes") != NULL);
  /* A truncated file fails verification. */
  CHECK_STATUS(ariadne_planner_arena_size(model->bytes, model->size / 2, &config, &bytes, &error),
               ARIADNE_DATA_LOSS);
  CHECK(bytes == 0);
  /* The error message is optional. */
  CHECK_STATUS(ariadne_planner_arena_size(model->bytes, model->size / 2, &config, &bytes, NULL),
               ARIADNE_DATA_LOSS);
}

static void TestCreateErrors(const Buffer* model, size_t need) {
  const ariadne_config config = ariadne_default_config();
  static int sentinel;
  ariadne_planner* planner = (ariadne_planner*)&sentinel; /* Must come back NULL. */
  const char* error = NULL;
  unsigned char* arena = (unsigned char*)malloc(need);
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size, &config, arena, need - 1, &planner, &error),
      ARIADNE_CAPACITY_EXCEEDED);
  CHECK(planner == NULL);
  CHECK(error != NULL && strstr(error, "arena") != NULL);
  /* Too small even for the handle. */
  planner = (ariadne_planner*)&sentinel;
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size, &config, arena, 16, &planner, &error),
      ARIADNE_CAPACITY_EXCEEDED);
  CHECK(planner == NULL);
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size, &config, NULL, need, &planner, &error),
      ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size, &config, arena, need, NULL, &error),
      ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size, NULL, arena, need, &planner, &error),
      ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(ariadne_planner_create(NULL, model->size, &config, arena, need, &planner, &error),
               ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size / 2, &config, arena, need, &planner, &error),
      ARIADNE_DATA_LOSS);
  CHECK(planner == NULL);
  free(arena);
}

static void TestNullPlanner(const Map* map) {
  ariadne_plan plan;
  ariadne_window all = {0, 0, 0, 0};
  int width = 0;
  int height = 0;
  CHECK_STATUS(ariadne_planner_reset(NULL, &map->grid, kStart), ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(ariadne_planner_update(NULL, &map->grid, kStart, all), ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(ariadne_planner_plan(NULL, &plan), ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(ariadne_planner_map_size(NULL, &width, &height), ARIADNE_INVALID_ARGUMENT);
  CHECK(strcmp(ariadne_planner_last_error(NULL), "planner is null") == 0);
  CHECK_STATUS(ariadne_planner_destroy(NULL), ARIADNE_OK);
}

/* A grid whose rows reach past cells_bytes is refused before a cell is read. */
static void TestGridBytes(ariadne_planner* planner, const Map* map) {
  ariadne_grid grid = map->grid;
  grid.cells_bytes = 0;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "cells_bytes") != NULL);
  /* The last row needs only `width` bytes: one fewer reaches past the end. */
  grid.cells_bytes = map->grid.cells_bytes - 1;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  /* A stride past the buffer: the same bytes, read as longer rows. */
  grid = map->grid;
  grid.stride = grid.width + 1;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "cells_bytes") != NULL);
  grid.stride = 0x7fffffff;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  /* Exactly enough is enough. */
  grid = map->grid;
  grid.cells_bytes = (size_t)(grid.height - 1) * grid.stride + grid.width;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_OK);
}

/* Reset's checks of the grid and the start; none may start an episode. */
static void TestResetErrors(ariadne_planner* planner, Map* map) {
  ariadne_grid grid = map->grid;
  ariadne_point outside = {-1, 10};
  ariadne_point right_of_map = {0, 10};
  ariadne_point unknown = {10, 10};
  ariadne_point obstacle = {kStart.x + 5, kStart.y};
  ariadne_plan plan;
  right_of_map.x = map->grid.width;

  plan = StalePlan();
  CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_FAILED_PRECONDITION);
  CheckNoTarget(&plan, ARIADNE_STUCK);
  CHECK_STATUS(ariadne_planner_reset(planner, NULL, kStart), ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "grid") != NULL);
  grid.cells = NULL;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  grid = map->grid;
  grid.width -= 1;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "size") != NULL);
  grid = map->grid;
  grid.stride = grid.width - 1;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  grid = map->grid;
  grid.encoding = (ariadne_cell_encoding)7;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "encoding") != NULL);
  /* 256 would read as the published encoding if it were cast to 8 bits unchecked. */
  grid.encoding = (ariadne_cell_encoding)256;
  CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_INVALID_ARGUMENT);

  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, outside), ARIADNE_OUT_OF_RANGE);
  CHECK(strstr(ariadne_planner_last_error(planner), "outside") != NULL);
  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, right_of_map), ARIADNE_OUT_OF_RANGE);
  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, unknown), ARIADNE_INVALID_ARGUMENT);
  map->cells[(size_t)obstacle.y * map->grid.stride + obstacle.x] = ARIADNE_CELL_OCCUPIED;
  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, obstacle), ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "free") != NULL);
  map->cells[(size_t)obstacle.y * map->grid.stride + obstacle.x] = ARIADNE_CELL_FREE;
  CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_FAILED_PRECONDITION);

  /* A failed reset ends the exploration before it. */
  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_OK);
  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, unknown), ARIADNE_INVALID_ARGUMENT);
  plan = StalePlan();
  CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_FAILED_PRECONDITION);
  CheckNoTarget(&plan, ARIADNE_STUCK);
}

/* Update's checks of the robot's position; none may change the observation. */
static void TestUpdateErrors(ariadne_planner* planner, Map* map, const ariadne_plan* planned) {
  const ariadne_window room = {kRoomX0, kRoomY0, kRoomX1, kRoomY1};
  const size_t at = (size_t)planned->target.y * map->grid.stride + planned->target.x;
  ariadne_point outside = {-1, 10};
  ariadne_point below_map = {10, 0};
  ariadne_plan plan;
  below_map.y = map->grid.height;

  CHECK_STATUS(ariadne_planner_update(planner, &map->grid, outside, room), ARIADNE_OUT_OF_RANGE);
  CHECK(strstr(ariadne_planner_last_error(planner), "outside") != NULL);
  CHECK_STATUS(ariadne_planner_update(planner, &map->grid, below_map, room), ARIADNE_OUT_OF_RANGE);
  map->cells[at] = ARIADNE_CELL_OCCUPIED;
  CHECK_STATUS(ariadne_planner_update(planner, &map->grid, planned->target, room),
               ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "free") != NULL);
  map->cells[at] = ARIADNE_CELL_UNKNOWN;
  CHECK_STATUS(ariadne_planner_update(planner, &map->grid, planned->target, room),
               ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "free") != NULL);
  map->cells[at] = ARIADNE_CELL_FREE;
  /* Still planning from the start, as before. */
  CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_OK);
  CHECK(plan.node == planned->node && plan.done == 0 && plan.exploration == ARIADNE_EXPLORING);
}

/* Reset, plan, drive, update, plan: the firmware cycle. Writes the first plan. */
static void TestCycle(ariadne_planner* planner, Map* map, ariadne_plan* first) {
  ariadne_plan plan;
  ariadne_point off_graph = {kStart.x + 1, kStart.y + 1};
  const ariadne_window room = {kRoomX0, kRoomY0, kRoomX1, kRoomY1};

  CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_OK);
  CHECK(strcmp(ariadne_planner_last_error(planner), "ok") == 0);
  CHECK_STATUS(ariadne_planner_plan(planner, NULL), ARIADNE_INVALID_ARGUMENT);
  CHECK(strcmp(ariadne_planner_last_error(planner), "ok") != 0);
  CHECK_STATUS(ariadne_planner_plan(planner, first), ARIADNE_OK);
  CHECK(strcmp(ariadne_planner_last_error(planner), "ok") == 0);
  CheckPlan(first, map, kStart);
  CHECK(!first->fallback); /* No route yet, so no cycle for the guard to break. */
  CHECK(first->done == 0 && first->exploration == ARIADNE_EXPLORING);
  TestUpdateErrors(planner, map, first);

  /* Only a node of the graph is a place the robot can report reaching. */
  CHECK_STATUS(ariadne_planner_update(planner, &map->grid, off_graph, room),
               ARIADNE_INVALID_ARGUMENT);
  CHECK(strstr(ariadne_planner_last_error(planner), "node") != NULL);
  CHECK_STATUS(ariadne_planner_update(planner, NULL, first->target, room),
               ARIADNE_INVALID_ARGUMENT);
  CHECK_STATUS(ariadne_planner_update(planner, &map->grid, first->target, room), ARIADNE_OK);
  CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_OK);
  CheckPlan(&plan, map, first->target);
}

/* Creates a planner in `arena`, as a firmware would; NULL on failure. */
static ariadne_planner* Create(const Buffer* model, const ariadne_config* config, void* arena,
                               size_t bytes) {
  ariadne_planner* planner = NULL;
  const char* error = NULL;
  CHECK_STATUS(
      ariadne_planner_create(model->bytes, model->size, config, arena, bytes, &planner, &error),
      ARIADNE_OK);
  if (planner == NULL) fprintf(stderr, "create: %s\n", error != NULL ? error : "(no message)");
  return planner;
}

/* Every call on a destroyed planner, whose arena is still held, is refused
 * and says why; a new planner in the same arena is live again. */
static void TestDestroyedPlanner(const Buffer* model, size_t need, const Map* map) {
  const ariadne_config config = ariadne_default_config();
  const ariadne_window all = {0, 0, 639, 479};
  void* arena = malloc(need);
  ariadne_planner* planner = Create(model, &config, arena, need);
  ariadne_plan plan;
  int width = 0;
  int height = 0;

  if (planner != NULL) {
    CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_OK);
    CHECK_STATUS(ariadne_planner_destroy(planner), ARIADNE_OK);
    CHECK_STATUS(ariadne_planner_destroy(planner), ARIADNE_FAILED_PRECONDITION);
    CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_FAILED_PRECONDITION);
    CHECK_STATUS(ariadne_planner_update(planner, &map->grid, kStart, all),
                 ARIADNE_FAILED_PRECONDITION);
    CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_FAILED_PRECONDITION);
    CHECK_STATUS(ariadne_planner_map_size(planner, &width, &height), ARIADNE_FAILED_PRECONDITION);
    CHECK(strcmp(ariadne_planner_last_error(planner), "planner was destroyed") == 0);
  }
  planner = Create(model, &config, arena, need);
  if (planner != NULL) {
    CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_OK);
    CHECK_STATUS(ariadne_planner_destroy(planner), ARIADNE_OK);
  }
  free(arena);
}

/* The same plan from an arena at an odd address, and from the ROS encoding of
 * the same map; a small max_nodes is honoured (the room's graph overflows it). */
static void TestArenasAndEncodings(const Buffer* model, size_t need, const Map* map,
                                   const ariadne_plan* expected) {
  const ariadne_config config = ariadne_default_config();
  ariadne_config tiny = config;
  unsigned char* arena = (unsigned char*)malloc(need + 1);
  unsigned char* ros = (unsigned char*)malloc((size_t)map->grid.stride * map->grid.height);
  ariadne_grid ros_grid = map->grid;
  ariadne_planner* planner;
  ariadne_plan plan;
  size_t tiny_need = 0;
  size_t i;

  planner = Create(model, &config, arena + 1, need);
  if (planner != NULL) {
    /* The handle is the arena's first 64-byte aligned byte. */
    CHECK((void*)planner >= (void*)(arena + 1) && (void*)planner < (void*)(arena + 1 + 64));
    CHECK((uintptr_t)planner % 64 == 0);
    CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_OK);
    CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_OK);
    CHECK(plan.node == expected->node && plan.action == expected->action);
    CHECK(plan.target.x == expected->target.x && plan.target.y == expected->target.y);

    for (i = 0; i < (size_t)map->grid.stride * map->grid.height; ++i) {
      ros[i] = map->cells[i] == ARIADNE_CELL_FREE      ? 0
               : map->cells[i] == ARIADNE_CELL_UNKNOWN ? 0xff /* -1 */
                                                       : 100;
    }
    ros_grid.cells = ros;
    ros_grid.encoding = ARIADNE_CELLS_ROS_OCCUPANCY;
    CHECK_STATUS(ariadne_planner_reset(planner, &ros_grid, kStart), ARIADNE_OK);
    CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_OK);
    CHECK(plan.node == expected->node && plan.action == expected->action);
    ros_grid.occupied_threshold = 0;
    CHECK_STATUS(ariadne_planner_reset(planner, &ros_grid, kStart), ARIADNE_INVALID_ARGUMENT);
    ariadne_planner_destroy(planner);
  }

  tiny.max_nodes = 5;
  CHECK_STATUS(ariadne_planner_arena_size(model->bytes, model->size, &tiny, &tiny_need, NULL),
               ARIADNE_OK);
  CHECK(tiny_need > 0 && tiny_need < need);
  planner = Create(model, &tiny, arena, tiny_need);
  if (planner != NULL) {
    const ariadne_window room = {kRoomX0, kRoomY0, kRoomX1, kRoomY1};
    CHECK_STATUS(ariadne_planner_reset(planner, &map->grid, kStart), ARIADNE_CAPACITY_EXCEEDED);
    /* Full: plan and update say so until the next reset. */
    plan = StalePlan();
    CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_CAPACITY_EXCEEDED);
    CHECK(strstr(ariadne_planner_last_error(planner), "max_nodes") != NULL);
    CheckNoTarget(&plan, ARIADNE_STUCK);
    CHECK_STATUS(ariadne_planner_update(planner, &map->grid, kStart, room),
                 ARIADNE_CAPACITY_EXCEEDED);
    ariadne_planner_destroy(planner);
  }
  free(ros);
  free(arena);
}

/* A fully known map has no frontier: the first plan says exploration is
 * done, and why; without the deployment guards the policy moves on. */
static void TestDoneOnAKnownMap(const Buffer* model, size_t need, const Map* map) {
  ariadne_config config = ariadne_default_config();
  const size_t cells = (size_t)map->grid.stride * map->grid.height;
  unsigned char* known = (unsigned char*)malloc(cells);
  void* arena = malloc(need);
  ariadne_grid grid = map->grid;
  ariadne_planner* planner;
  ariadne_plan plan;
  int guards;

  memset(known, ARIADNE_CELL_FREE, cells);
  grid.cells = known;
  for (guards = 1; guards >= 0; --guards) {
    config.deployment_guards = guards;
    planner = Create(model, &config, arena, need);
    if (planner == NULL) continue;
    CHECK_STATUS(ariadne_planner_reset(planner, &grid, kStart), ARIADNE_OK);
    plan = StalePlan();
    CHECK_STATUS(ariadne_planner_plan(planner, &plan), ARIADNE_OK);
    if (guards) {
      CheckNoTarget(&plan, ARIADNE_DONE_NO_FRONTIERS);
      CHECK(plan.done == 1);
      CHECK(strstr(ariadne_exploration_state_message(plan.exploration), "utility 0") != NULL);
    } else {
      CHECK(plan.node > 0 && plan.done == 0 && plan.exploration == ARIADNE_EXPLORING);
    }
    ariadne_planner_destroy(planner);
  }
  free(arena);
  free(known);
}

int main(int argc, char** argv) {
  Buffer model = {NULL, 0};
  const ariadne_config config = ariadne_default_config();
  size_t need = 0;
  const char* error = NULL;
  ariadne_planner* planner;
  void* arena;
  ariadne_plan first;
  Map map;
  int width = 0;
  int height = 0;

  if (argc != 2 || !ReadFile(argv[1], &model)) {
    fprintf(stderr, "usage: c_api_test MODEL.ariadne (a readable model file)\n");
    return 2;
  }
  TestStatusAndConfig();
  TestArenaSizeErrors(&model);
  CHECK_STATUS(ariadne_planner_arena_size(model.bytes, model.size, &config, &need, &error),
               ARIADNE_OK);
  CHECK(strcmp(error, "ok") == 0);
  if (need == 0) {
    fprintf(stderr, "arena_size failed: %s\n", error);
    return 1;
  }
  TestCreateErrors(&model, need);

  arena = malloc(need);
  planner = Create(&model, &config, arena, need);
  if (planner == NULL) return 1;
  CHECK_STATUS(ariadne_planner_map_size(planner, &width, &height), ARIADNE_OK);
  CHECK(width == 640 && height == 480); /* The published map size, which init writes. */
  map = MakeMap(width, height);
  TestNullPlanner(&map);
  TestResetErrors(planner, &map);
  TestGridBytes(planner, &map);
  TestCycle(planner, &map, &first);
  CHECK_STATUS(ariadne_planner_destroy(planner), ARIADNE_OK);
  TestDestroyedPlanner(&model, need, &map);
  TestArenasAndEncodings(&model, need, &map, &first);
  TestDoneOnAKnownMap(&model, need, &map);

  free(map.cells);
  free(arena);
  free(model.bytes);
  if (g_failures > 0) {
    fprintf(stderr, "c_api_test: %d checks failed\n", g_failures);
    return 1;
  }
  printf("c_api_test: all checks passed (arena %zu bytes)\n", need);
  return 0;
}
