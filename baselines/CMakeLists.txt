# The classical planners of the paper's Table 1 (nearest frontier, utility,
# NBVP, TARE Local), for evaluation and as experts for the trainer: a target
# on top of the runtime, not in it. The runtime keeps what a robot needs, the
# learned planner and its nearest-frontier fallback (runtime/src/graph_search.h).
add_library(ariadne_baselines
  src/nbvp_planner.cc
  src/nearest_frontier_planner.cc
  src/planner_registry.cc
  src/tare_local_planner.cc
  src/utility_planner.cc
)
add_library(ariadne::baselines ALIAS ariadne_baselines)
target_include_directories(ariadne_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           # The runtime's graph search, line walk and generator.
                           PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_link_libraries(ariadne_baselines PUBLIC ariadne::runtime)
target_compile_options(ariadne_baselines PRIVATE -Wall -Wextra -Wpedantic -fno-exceptions -fno-rtti)
