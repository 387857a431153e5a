find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(ariadne_tests
  runtime/attention_network_test.cc
  runtime/dense_kernels_test.cc
  runtime/graph_search_test.cc
  runtime/grid_view_test.cc
  runtime/model_test.cc
  runtime/nbvp_planner_test.cc
  runtime/nearest_frontier_planner_test.cc
  runtime/observation_builder_test.cc
  runtime/tare_local_planner_test.cc
  runtime/utility_planner_test.cc
  sim/episode_runner_test.cc
  sim/episode_test.cc
  sim/lidar_test.cc
  sim/map_generator_test.cc
  sim/map_png_test.cc
  tools/cli_test.cc
  tools/eval_cli_test.cc
  tools/explore_cli_test.cc
  tools/mapgen_cli_test.cc
  tools/model_tool_test.cc
  trainer/checkpoint_test.cc
  trainer/discrete_sac_test.cc
  trainer/layers_test.cc
  trainer/replay_buffer_test.cc
  trainer/train_cli_test.cc
  trainer/trainable_network_test.cc
  model_io/model_writer_test.cc
  model_io/pth_reader_test.cc
  integration/incremental_vs_full_test.cc
  integration/published_baselines_test.cc
  integration/trace_replay_test.cc
)
# runtime/src for the private kernel headers that tests check directly.
target_include_directories(ariadne_tests PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/src)
target_link_libraries(ariadne_tests PRIVATE ariadne::tools_common ariadne::trainer GTest::gtest GTest::gtest_main)
target_compile_definitions(ariadne_tests PRIVATE
  ARIADNE_SHARED_DIR="${ARIADNE_SHARED_DIR}"
  ARIADNE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_compile_options(ariadne_tests PRIVATE -Wall -Wextra)
add_dependencies(ariadne_tests ariadne-eval ariadne-explore ariadne-mapgen ariadne-model ariadne-train)
gtest_discover_tests(ariadne_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")

# Replaces the global operator new to count allocations, so it is a binary of its own.
add_executable(ariadne_allocation_tests runtime/allocation_test.cc)
target_include_directories(ariadne_allocation_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_allocation_tests PRIVATE ariadne::tools_common GTest::gtest GTest::gtest_main)
target_compile_options(ariadne_allocation_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(ariadne_allocation_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
