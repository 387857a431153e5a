# The classical planners of the paper's Table 1 (nearest frontier, utility,
# NBVP, TARE Local) and TARE's hierarchy above TARE Local, for evaluation, as
# experts for the trainer and for a robot that runs one through the runtime's
# Planner: a target on top of the runtime, not in it.
add_library(ariadne_baselines
  src/nbvp_planner.cc
  src/nearest_frontier_planner.cc
  src/planner_registry.cc
  src/tare_local_planner.cc
  src/tare_planner.cc
  src/utility_planner.cc
)
add_library(ariadne::baselines ALIAS ariadne_baselines)
# The classical planners are ariadne::baselines, their headers ariadne/baselines/;
# what they take from the runtime is its ariadne/planning/ headers.
target_sources(ariadne_baselines PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ariadne/baselines/nbvp_planner.h
  include/ariadne/baselines/nearest_frontier_planner.h
  include/ariadne/baselines/planner_registry.h
  include/ariadne/baselines/tare_local_planner.h
  include/ariadne/baselines/tare_planner.h
  include/ariadne/baselines/utility_planner.h
)
target_link_libraries(ariadne_baselines PUBLIC ariadne::runtime)
target_compile_options(ariadne_baselines PRIVATE -Wall -Wextra -Wpedantic -fno-exceptions -fno-rtti)
# In the package beside the runtime (runtime/CMakeLists.txt) as ariadne::baselines.
set_target_properties(ariadne_baselines PROPERTIES EXPORT_NAME baselines)
install(TARGETS ariadne_baselines EXPORT ariadneTargets
  ARCHIVE COMPONENT runtime
  LIBRARY COMPONENT runtime
  FILE_SET HEADERS COMPONENT runtime)
