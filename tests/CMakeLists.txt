if(CMAKE_CROSSCOMPILING)
  # A cross sysroot has no GoogleTest of its architecture: build Debian's
  # sources (package googletest) with the cross compiler.
  set(ARIADNE_GTEST_SOURCE_DIR /usr/src/googletest/googletest CACHE PATH "GoogleTest sources")
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  # It names its targets GTest::gtest and GTest::gtest_main, as the package does.
  add_subdirectory(${ARIADNE_GTEST_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# The runtime, the baselines, the simulator's core, the model writer and the ROS map adapter:
# neither OpenCV nor zlib, so these run in a runtime-only or cross build too.
set(ARIADNE_RUNTIME_TEST_SOURCES
  baselines/baseline_arena_test.cc
  baselines/nbvp_planner_test.cc
  baselines/nearest_frontier_planner_test.cc
  baselines/tare_local_planner_test.cc
  baselines/tare_planner_test.cc
  baselines/utility_planner_test.cc
  runtime/attention_network_test.cc
  runtime/budgets_test.cc
  runtime/checked_size_test.cc
  runtime/dense_kernels_test.cc
  runtime/graph_search_test.cc
  runtime/key_node_graph_test.cc
  runtime/grid_view_test.cc
  runtime/model_test.cc
  runtime/observation_builder_test.cc
  runtime/oscillation_guard_test.cc
  runtime/planner_guards_test.cc
  runtime/planner_rules_test.cc
  runtime/planner_test.cc
  runtime/quantised_model_test.cc
  runtime/scale_free_planner_test.cc
  sim/episode_runner_test.cc
  sim/episode_test.cc
  sim/lidar_test.cc
  sim/map_generator_test.cc
  model_io/model_writer_test.cc
  ros/exploration_core_test.cc
  ros/map_adapter_test.cc
  integration/incremental_vs_full_test.cc
)
# The tools, the trainer, the .pth importer and the PNG maps.
set(ARIADNE_TOOL_TEST_SOURCES
  sim/map_png_test.cc
  sim/episode_real_floor_test.cc
  sim/map_server_test.cc
  cli/cli_test.cc
  tools/eval_cli_test.cc
  tools/explore_cli_test.cc
  tools/export_c_test.cc
  tools/mapgen_cli_test.cc
  tools/model_tool_test.cc
  trainer/checkpoint_test.cc
  trainer/collection_messages_test.cc
  trainer/critic_probe_test.cc
  trainer/data_parallel_network_test.cc
  trainer/discrete_sac_test.cc
  trainer/episode_collector_test.cc
  trainer/ground_truth_graph_test.cc
  trainer/evolution_strategy_test.cc
  trainer/evolve_cli_test.cc
  trainer/float_products_test.cc
  trainer/layers_test.cc
  trainer/privileged_features_test.cc
  trainer/replay_buffer_test.cc
  trainer/train_cli_test.cc
  trainer/train_config_test.cc
  trainer/trainable_network_test.cc
  model_io/pth_reader_test.cc
  integration/published_baselines_test.cc
  integration/shipped_model_test.cc
  integration/trace_replay_test.cc
)
if(ARIADNE_BUILD_TOOLS)
  add_executable(ariadne_tests ${ARIADNE_RUNTIME_TEST_SOURCES} ${ARIADNE_TOOL_TEST_SOURCES})
  target_link_libraries(ariadne_tests PRIVATE ariadne::tools_common ariadne::trainer)
  add_dependencies(ariadne_tests ariadne-eval ariadne-evolve ariadne-explore ariadne-mapgen ariadne-model
                   ariadne-train)
else()
  add_executable(ariadne_tests ${ARIADNE_RUNTIME_TEST_SOURCES})
endif()
# runtime/src for the private kernel headers that tests check directly.
target_include_directories(ariadne_tests PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/src)
target_link_libraries(ariadne_tests PRIVATE ariadne::baselines ariadne::model_io ariadne::sim
                                            ariadne::ros_core GTest::gtest GTest::gtest_main)
target_compile_definitions(ariadne_tests PRIVATE
  ARIADNE_SHARED_DIR="${ARIADNE_SHARED_DIR}"
  ARIADNE_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/default.ariadne"
  ARIADNE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  ARIADNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(ariadne_tests PRIVATE -Wall -Wextra)
if(ARIADNE_NATIVE)
  target_compile_definitions(ariadne_tests PRIVATE ARIADNE_TEST_NATIVE_KERNELS)
endif()
# tests/emulation.h: the cross builds' tests run under qemu-user.
if(CMAKE_CROSSCOMPILING_EMULATOR)
  set(ARIADNE_TEST_EMULATED ARIADNE_TEST_EMULATED)
endif()
target_compile_definitions(ariadne_tests PRIVATE ${ARIADNE_TEST_EMULATED})
# The stack pin holds for the build it was measured on (budgets_test.cc).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release" AND
   NOT ARIADNE_NATIVE AND NOT ARIADNE_SANITIZE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64")
  target_compile_definitions(ariadne_tests PRIVATE ARIADNE_STACK_PIN_BUILD)
endif()
target_compile_definitions(ariadne_tests PRIVATE
  ARIADNE_RUNTIME_OBJECT_DIR="${PROJECT_BINARY_DIR}/runtime/CMakeFiles")
# Under qemu-user (cross builds) listing the tests takes longer.
gtest_discover_tests(ariadne_tests DISCOVERY_TIMEOUT 240 PROPERTIES LABELS "unit")

# Replaces the global operator new to count allocations, so it is a binary of its own.
# It interposes malloc as AddressSanitizer does, and the two cannot share a
# process: a sanitizer build leaves it out (the plain build runs it).
if(NOT ARIADNE_SANITIZE)
  add_executable(ariadne_allocation_tests runtime/allocation_test.cc)
  target_include_directories(ariadne_allocation_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ariadne_allocation_tests PRIVATE ariadne::baselines ariadne::model_io
                                                         ariadne::sim GTest::gtest GTest::gtest_main)
  target_compile_definitions(ariadne_allocation_tests PRIVATE ${ARIADNE_TEST_EMULATED})
  target_compile_options(ariadne_allocation_tests PRIVATE -Wall -Wextra)
  gtest_discover_tests(ariadne_allocation_tests DISCOVERY_TIMEOUT 240 PROPERTIES LABELS "unit")
endif()

# A model file for the tests that read one: the published initialisation
# (untrained), written at test time.
set(ARIADNE_TEST_MODEL ${CMAKE_CURRENT_BINARY_DIR}/init_model.ariadne)
add_executable(ariadne_write_init_model write_init_model.cc)
target_include_directories(ariadne_write_init_model PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_write_init_model PRIVATE ariadne::model_io ariadne::sim)
add_test(NAME init_test_model COMMAND ariadne_write_init_model 1 ${ARIADNE_TEST_MODEL})
set_tests_properties(init_test_model PROPERTIES FIXTURES_SETUP test_model LABELS "unit")

# The C API from C99; CMake links it with the C++ runtime's linker.
enable_language(C)
add_executable(ariadne_c_api_test c_api/c_api_test.c)
set_target_properties(ariadne_c_api_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                    C_EXTENSIONS OFF)
target_link_libraries(ariadne_c_api_test PRIVATE ariadne::runtime m)
target_compile_options(ariadne_c_api_test PRIVATE -Wall -Wextra -Wpedantic)
add_test(NAME c_api_test COMMAND ariadne_c_api_test ${ARIADNE_TEST_MODEL})
set_tests_properties(c_api_test PROPERTIES FIXTURES_REQUIRED test_model LABELS "unit")

# tools/export_c_test.cc compiles what `ariadne-model export-c` writes at test
# time, with this build's compilers and flags, and links it with the runtime
# library as a firmware build would (the runtime's C API needs only
# runtime/include, no schema header).
target_compile_definitions(ariadne_tests PRIVATE
  ARIADNE_C_COMPILER="${CMAKE_C_COMPILER}"
  ARIADNE_C_FLAGS="${CMAKE_C_FLAGS}"
  ARIADNE_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  ARIADNE_CXX_FLAGS="${CMAKE_CXX_FLAGS}"
  ARIADNE_RUNTIME_LIBRARY="$<TARGET_FILE:ariadne_runtime>"
  ARIADNE_RUNTIME_INCLUDE_DIR="${PROJECT_SOURCE_DIR}/runtime/include"
  ARIADNE_EXPORT_C_HARNESS="${CMAKE_CURRENT_SOURCE_DIR}/tools/export_c_harness.c")

# The installed package as a downstream project sees it (tests/consumer).
string(REPLACE ";" "|" ARIADNE_EMULATOR_WORDS "${CMAKE_CROSSCOMPILING_EMULATOR}")
# Absolute, as CMake resolves it (build folder, then source folder): a
# reconfigure with a relative -DCMAKE_TOOLCHAIN_FILE keeps it relative.
set(ARIADNE_TOOLCHAIN_FILE "")
if(CMAKE_TOOLCHAIN_FILE)
  set(base ${PROJECT_SOURCE_DIR})
  if(EXISTS ${PROJECT_BINARY_DIR}/${CMAKE_TOOLCHAIN_FILE})
    set(base ${PROJECT_BINARY_DIR})
  endif()
  file(REAL_PATH ${CMAKE_TOOLCHAIN_FILE} ARIADNE_TOOLCHAIN_FILE BASE_DIRECTORY ${base})
endif()
add_test(NAME consumer_package
  COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
          "-DGENERATOR=${CMAKE_GENERATOR}"
          -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
          -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
          "-DCXX_FLAGS=${ARIADNE_SANITIZE_FLAGS}"
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DMODEL=${ARIADNE_TEST_MODEL}
          -DRUNTIME_INCLUDE_DIR=${PROJECT_SOURCE_DIR}/runtime/include
          -DTOOLCHAIN_FILE=${ARIADNE_TOOLCHAIN_FILE}
          "-DEMULATOR=${ARIADNE_EMULATOR_WORDS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_package PROPERTIES FIXTURES_REQUIRED test_model LABELS "unit"
                                                 TIMEOUT 120)

if(ARIADNE_BUILD_TOOLS)
  # The robustness suite: every planner on generated maps of every level. A
  # dozen maps in the default run; 1,000 under the slow label (docs/robustness.md).
  add_executable(ariadne_robustness_tests integration/robustness_test.cc)
  target_include_directories(ariadne_robustness_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ariadne_robustness_tests PRIVATE ariadne::tools_common ariadne::model_io
                                                         GTest::gtest GTest::gtest_main)
  target_compile_options(ariadne_robustness_tests PRIVATE -Wall -Wextra)
  add_test(NAME robustness_small COMMAND ariadne_robustness_tests)
  set_tests_properties(robustness_small PROPERTIES ENVIRONMENT ARIADNE_ROBUSTNESS_MAPS=12
                                                   LABELS "unit" TIMEOUT 600)
  add_test(NAME robustness_full COMMAND ariadne_robustness_tests)
  set_tests_properties(robustness_full PROPERTIES
    ENVIRONMENT "ARIADNE_ROBUSTNESS_MAPS=1000;ARIADNE_ROBUSTNESS_REPORT=${CMAKE_CURRENT_BINARY_DIR}/robustness.md"
    LABELS "slow" TIMEOUT 7200)
endif()

# Training over MPI (trainer/mpi_collection.h): the receiver fed bad messages,
# and ariadne-train under mpirun end to end, killed and resumed.
find_program(ARIADNE_MPIRUN mpirun)
if(NOT ARIADNE_BUILD_TOOLS)
  # No trainer in this build.
elseif(ARIADNE_HAVE_MPI AND ARIADNE_MPIRUN)
  add_executable(ariadne_mpi_receiver_test trainer/mpi_receiver_test.cc)
  target_include_directories(ariadne_mpi_receiver_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ariadne_mpi_receiver_test PRIVATE ariadne::trainer MPI::MPI_CXX)
  target_compile_options(ariadne_mpi_receiver_test PRIVATE -Wall -Wextra)
  set(ARIADNE_MPI_TEST_ENV
      OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
      OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_oob_tcp_if_include=lo
      OMPI_MCA_rmaps_base_oversubscribe=1
      # Under the sanitizers: no leak check in these two, as OpenMPI 4.1 frees
      # little at MPI_Finalize and unloads the components that allocated it, so
      # no report can be told from ours. The codec's and the trainer's own
      # tests keep the leak check.
      ASAN_OPTIONS=detect_leaks=0:strict_string_checks=1)
  add_test(NAME mpi_receiver COMMAND ${ARIADNE_MPIRUN} -np 2 $<TARGET_FILE:ariadne_mpi_receiver_test>)
  add_test(NAME distributed_train
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/trainer/distributed_train_test.sh
                   ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
  set_tests_properties(mpi_receiver distributed_train PROPERTIES
                       ENVIRONMENT "${ARIADNE_MPI_TEST_ENV}" LABELS "unit")
  set_tests_properties(mpi_receiver PROPERTIES TIMEOUT 120)
  set_tests_properties(distributed_train PROPERTIES TIMEOUT 600)
else()
  message(STATUS "MPI or mpirun not found: the distributed training tests are left out")
endif()

# The closed-loop ROS test (tests/ros/ros_closed_loop_test.sh): ariadne_node
# against a real rosmaster on the loopback address and a replay of dev maps.
# Needs the node (ROS found) and the tools (ariadne-explore, map PNGs).
if(ARIADNE_ROS_FOUND AND ARIADNE_BUILD_TOOLS)
  add_library(ariadne_ros_replay_world STATIC ros/replay_world.cc)
  target_include_directories(ariadne_ros_replay_world PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ariadne_ros_replay_world PRIVATE ariadne::sim ariadne::model_io
                                                         ariadne::tools_common)
  add_executable(ariadne_ros_replay ros/replay_node.cc)
  # ROS 1's headers need C++17 (ros/node_bridge.h says why).
  set_target_properties(ariadne_ros_replay PROPERTIES CXX_STANDARD 17)
  target_include_directories(ariadne_ros_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ariadne_ros_replay PRIVATE ariadne_ros_replay_world PkgConfig::ROS1)
  target_compile_options(ariadne_ros_replay PRIVATE -Wall -Wextra)
  add_test(NAME ros_closed_loop
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ros/ros_closed_loop_test.sh
                   ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_BINARY_DIR}/ros_package
                   ${ARIADNE_SHARED_DIR})
  set_tests_properties(ros_closed_loop PROPERTIES LABELS "ros" SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
