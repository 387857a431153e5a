/* The C API of the runtime: the ARiADNE planner (planner.h) for firmware
 * written in C (C99 or later) or behind another language's C FFI.
 *
 * One buffer, no heap. The caller gives one arena that holds everything: the
 * planner handle, the Model object (which points into the model bytes) and
 * the planner's buffers (observation, network activations, features). No call allocates, throws or
 * aborts; every fallible call returns an ariadne_status.
 *
 *   size_t bytes;
 *   ariadne_config config = ariadne_default_config();
 *   ariadne_planner_arena_size(model, model_size, &config, &bytes, &error);
 *   void* arena = my_allocator(bytes);                  // any alignment
 *   ariadne_planner* planner;
 *   ariadne_planner_create(model, model_size, &config, arena, bytes, &planner, &error);
 *   ariadne_planner_reset(planner, &grid, start);       // once per exploration
 *   loop: ariadne_planner_plan(planner, &plan);         // the next viewpoint
 *         if (plan.done) stop: ariadne_exploration_state_message(plan.exploration)
 *         ... drive to plan.target, update the map ...
 *         ariadne_planner_update(planner, &grid, plan.target, changed);
 *   ariadne_planner_destroy(planner);                   // then free the arena
 *
 * Arena (carved in this order, each part 64-byte aligned):
 *   +---------+--------------------------+---------------------------------+
 *   | padding | handle: Model + Planner  | Planner arena (builder, policy) |
 *   | 0..63 B | (C++ objects, placement) | Planner::RequiredArenaBytes()   |
 *   +---------+--------------------------+---------------------------------+
 * The arena may have any alignment: the size includes the padding to align it.
 *
 * Lifetimes: the model bytes must stay alive, unchanged and 4-byte aligned
 * until ariadne_planner_destroy() (the weights are read in place, model.h);
 * so must the arena. The grid is read only during the call that takes it.
 *
 * Threads: a planner is used by one thread at a time; planners in different
 * arenas are independent and may share one model buffer.
 *
 * Units: every coordinate is a cell of the full-resolution map, x to the
 * right (column), y down (row), as in geometry.h. */
#ifndef ARIADNE_ARIADNE_H_
#define ARIADNE_ARIADNE_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The codes of ariadne::StatusCode (status.h), with the same values. */
typedef enum ariadne_status {
  ARIADNE_OK = 0,
  ARIADNE_INVALID_ARGUMENT = 1,    /* A value passed is out of its documented range. */
  ARIADNE_CAPACITY_EXCEEDED = 2,   /* The arena or max_nodes is too small for this input. */
  ARIADNE_FAILED_PRECONDITION = 3, /* Not valid in the planner's state (e.g. plan before reset). */
  ARIADNE_OUT_OF_RANGE = 4,        /* A position lies outside the map. */
  ARIADNE_DATA_LOSS = 5            /* The model bytes are malformed or corrupt. */
} ariadne_status;

/* The cell values of cell_values.h, for grids in ARIADNE_CELLS_PUBLISHED. */
enum { ARIADNE_CELL_OCCUPIED = 1, ARIADNE_CELL_UNKNOWN = 127, ARIADNE_CELL_FREE = 255 };

/* How a grid's bytes read (ariadne::CellEncoding, grid_view.h). */
typedef enum ariadne_cell_encoding {
  /* 255 free, 127 unknown, anything else occupied. */
  ARIADNE_CELLS_PUBLISHED = 0,
  /* ROS nav_msgs/OccupancyGrid bytes: -1 unknown, 0..100 occupancy; a value at
   * or above occupied_threshold is occupied, below it free, others unknown. */
  ARIADNE_CELLS_ROS_OCCUPANCY = 1
} ariadne_cell_encoding;

typedef struct ariadne_point {
  int x;
  int y;
} ariadne_point;

/* A box of cells, both corners inclusive; empty when x0 > x1 or y0 > y1. */
typedef struct ariadne_window {
  int x0;
  int y0;
  int x1;
  int y1;
} ariadne_window;

/* A read-only view of the caller's occupancy grid; the cells are not copied.
 * Its size must be the model's map size (ariadne_planner_map_size()). */
typedef struct ariadne_grid {
  const uint8_t* cells; /* Row-major; cell (x, y) at cells[y * stride + x]. */
  int width;            /* Cells per row. */
  int height;           /* Rows. */
  int stride;           /* Bytes between the starts of two rows (>= width). */
  ariadne_cell_encoding encoding;
  int occupied_threshold; /* ARIADNE_CELLS_ROS_OCCUPANCY only, in [1, 100]. */
  /* Bytes readable from `cells`: at least (height - 1) * stride + width, or
   * the call is refused (ARIADNE_INVALID_ARGUMENT) before it reads a cell. Last,
   * so that a grid initialised without it reads 0 and is refused, not read
   * past its end. */
  size_t cells_bytes;
} ariadne_grid;

/* ariadne::PlannerConfig (planner.h). Start from ariadne_default_config(). */
typedef struct ariadne_config {
  int max_nodes;         /* Graph capacity; 0 takes the model's observation max_nodes. */
  int greedy;            /* Nonzero: argmax (as in the paper's tests); 0: sampled. */
  uint64_t seed;         /* Sampling only. */
  int oscillation_guard; /* Nonzero: the guard of oscillation_guard.h may override the policy. */
  /* Nonzero: the done reports and the fallback of ariadne_planner_plan()
   * when the policy has no move; 0: the policy moves whatever the utility. */
  int deployment_guards;
} ariadne_config;

/* Whether exploration goes on, and if not why (ariadne::ExplorationState,
 * plan_result.h, with the same values). */
typedef enum ariadne_exploration_state {
  ARIADNE_EXPLORING = 0,                  /* The plan has a target. */
  ARIADNE_DONE_NO_FRONTIERS = 1,          /* Done: no node sees a frontier (total utility 0). */
  ARIADNE_DONE_NO_REACHABLE_FRONTIER = 2, /* Done: the graph reaches no node that sees one. */
  ARIADNE_STUCK = 3                       /* No target, not done: the status says why. */
} ariadne_exploration_state;

/* The outcome of ariadne_planner_plan(). */
typedef struct ariadne_plan {
  ariadne_point target; /* The next viewpoint. */
  int node;             /* Its node index in the viewpoint graph. */
  int action;           /* Its index in the current node's neighbour list, in [0, k). */
  /* The policy's k log-probabilities, one per neighbour-list entry (masked
   * entries about -1e8); points into the arena, valid until the next plan or
   * destroy. */
  const float* log_probs;
  int action_count; /* k: the entries of log_probs (0 without a target). */
  /* Nonzero when a guard replaced the policy's choice with the nearest
   * frontier's next step: the oscillation guard, or the masked-action
   * fallback when the policy masks every action (log_probs stay the policy's). */
  int fallback;
  /* Nonzero when exploration is over: there is no target, and `exploration`
   * says why. */
  int done;
  ariadne_exploration_state exploration;
} ariadne_plan;

typedef struct ariadne_planner ariadne_planner;

/* The defaults of ariadne::PlannerConfig: the model's max_nodes, greedy,
 * seed 1, oscillation guard and deployment guards on. */
ariadne_config ariadne_default_config(void);

/* A short name of `status` ("ok", "capacity exceeded", ...); never NULL. */
const char* ariadne_status_name(ariadne_status status);

/* A short static message for `state` ("exploring", "done: ..."); never NULL. */
const char* ariadne_exploration_state_message(ariadne_exploration_state state);

/* Verifies the model (as create does) and writes to *out_bytes the arena size
 * create needs for it with `config`. `error`, if not NULL, receives a static
 * message saying what failed ("ok" on success). */
ariadne_status ariadne_planner_arena_size(const void* model_bytes, size_t model_size,
                                          const ariadne_config* config, size_t* out_bytes,
                                          const char** error);

/* Loads the model and builds a planner inside `arena`, which must hold at
 * least ariadne_planner_arena_size() bytes (ARIADNE_CAPACITY_EXCEEDED
 * otherwise). On success *out is the planner, which lives at the start of the
 * arena; on failure *out is NULL and nothing needs destroying. `error` as for
 * ariadne_planner_arena_size(): there is no planner yet to hold the message. */
ariadne_status ariadne_planner_create(const void* model_bytes, size_t model_size,
                                      const ariadne_config* config, void* arena, size_t arena_bytes,
                                      ariadne_planner** out, const char** error);

/* Runs the planner's destructors and marks the handle destroyed; the arena
 * and the model bytes are the caller's again afterwards. NULL is a no-op, as
 * for free() (ARIADNE_OK).
 *
 * Destroy does not free: the handle's memory is the caller's arena. While
 * the arena is still allocated and not reused, a destroyed handle is
 * recognised: destroying it again and every other call on it return
 * ARIADNE_FAILED_PRECONDITION, with "planner was destroyed" from
 * ariadne_planner_last_error(), and touch nothing else. Once the arena is
 * freed or reused, the handle must not be passed at all, as for any freed
 * pointer: no call can tell. */
ariadne_status ariadne_planner_destroy(ariadne_planner* planner);

/* The map size the model was trained with, in cells: every grid must have it. */
ariadne_status ariadne_planner_map_size(const ariadne_planner* planner, int* width, int* height);

/* Starts an exploration with the robot at `start`, which must be a free cell
 * (ARIADNE_OUT_OF_RANGE outside the map, ARIADNE_INVALID_ARGUMENT occupied or
 * unknown; ARIADNE_CAPACITY_EXCEEDED when the graph exceeds max_nodes). Until
 * a reset succeeds, update and plan fail. */
ariadne_status ariadne_planner_reset(ariadne_planner* planner, const ariadne_grid* grid,
                                     ariadne_point start);

/* The robot reached the viewpoint at `robot` (a node: the target of a plan),
 * which must still be a free cell, and the map changed only inside `changed`
 * (clipped to the map; pass the whole map when unsure). ARIADNE_OUT_OF_RANGE
 * outside the map, ARIADNE_INVALID_ARGUMENT occupied, unknown or not a node:
 * then the observation is unchanged. ARIADNE_CAPACITY_EXCEEDED: the graph is
 * full, and update and plan fail so until the next reset. */
ariadne_status ariadne_planner_update(ariadne_planner* planner, const ariadne_grid* grid,
                                      ariadne_point robot, ariadne_window changed);

/* The next viewpoint (ariadne::Planner::Plan(), planner.h, says each case).
 * *out is always written: a target, or none (node and action -1, target
 * (-1, -1), log_probs NULL, action_count 0) with `exploration` saying why:
 * ARIADNE_OK with done set when exploration is over; ARIADNE_STUCK with an
 * error otherwise: ARIADNE_FAILED_PRECONDITION before a successful reset, at
 * a node with no neighbour, or when every action is masked and nothing can
 * be reached; ARIADNE_CAPACITY_EXCEEDED when the graph is full. */
ariadne_status ariadne_planner_plan(ariadne_planner* planner, ariadne_plan* out);

/* The static message of the planner's last reset, update or plan ("ok" when
 * it succeeded); for NULL, "planner is null", and for a destroyed planner,
 * "planner was destroyed": what a call with such a handle failed on. */
const char* ariadne_planner_last_error(const ariadne_planner* planner);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ARIADNE_ARIADNE_H_ */
