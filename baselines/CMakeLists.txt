# The classical planners of the paper's Table 1 (nearest frontier, utility,
# NBVP, TARE Local), for evaluation and as experts for the trainer: a target
# on top of the runtime, not in it. The runtime keeps what a robot needs, the
# learned planner and its nearest-frontier fallback (ariadne/planning/graph_search.h).
add_library(ariadne_baselines
  src/nbvp_planner.cc
  src/nearest_frontier_planner.cc
  src/planner_registry.cc
  src/tare_local_planner.cc
  src/utility_planner.cc
)
add_library(ariadne::baselines ALIAS ariadne_baselines)
# The classical planners are ariadne::baselines, their headers ariadne/baselines/;
# what they take from the runtime is its ariadne/planning/ headers.
target_include_directories(ariadne_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ariadne_baselines PUBLIC ariadne::runtime)
target_compile_options(ariadne_baselines PRIVATE -Wall -Wextra -Wpedantic -fno-exceptions -fno-rtti)
