cmake_minimum_required(VERSION 3.25)
project(ariadne VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # A default, not a forced type: -DCMAKE_BUILD_TYPE overrides it.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ARIADNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ARIADNE_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(ARIADNE_BUILD_TOOLS "Build the simulator, tools and trainer (need OpenCV)" ON)
option(ARIADNE_FUZZ "Build the libFuzzer targets in fuzz/ (clang; scripts/fuzz.sh)" OFF)
# What a firmware or cross build needs (cmake/toolchains/): the runtime, the
# classical baselines, the ROS map adapter, the simulator and model writer the
# tests use, and the tests that need neither OpenCV nor zlib. No tools,
# trainer or benchmarks.
option(ARIADNE_RUNTIME_ONLY "Build only the runtime and the tests that need no OpenCV" OFF)
if(ARIADNE_RUNTIME_ONLY)
  set(ARIADNE_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
  set(ARIADNE_BUILD_BENCH OFF CACHE BOOL "" FORCE)
endif()
# The default build runs on any CPU of its architecture: the network's
# kernels are compiled for several instruction sets and the best the CPU has
# is chosen at Init() (runtime/CMakeLists.txt). ARIADNE_NATIVE compiles
# everything for the build machine instead (-march=native), one kernel set.
option(ARIADNE_NATIVE "Compile everything for the build machine's CPU (-march=native)" OFF)
if(ARIADNE_NATIVE)
  add_compile_options(-march=native)
endif()
# The trainer runs where it is built, and its Eigen GEMMs are several times
# faster with the machine's vector units: it alone is built for the build
# machine unless this is off.
option(ARIADNE_TRAINER_NATIVE "Compile the trainer for the build machine's CPU" ON)

# Sanitizers for every target and for what tests compile at run time (the
# export-c harness, the consumer project): e.g. -DARIADNE_SANITIZE=address,undefined.
set(ARIADNE_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list; empty for none")
if(ARIADNE_SANITIZE)
  set(ARIADNE_SANITIZE_FLAGS "-fsanitize=${ARIADNE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all")
  if(ARIADNE_SANITIZE MATCHES "undefined")
    # The runtime is built without RTTI, which UBSan's vptr check needs.
    string(APPEND ARIADNE_SANITIZE_FLAGS " -fno-sanitize=vptr")
  endif()
  foreach(kind C CXX EXE_LINKER SHARED_LINKER)
    string(APPEND CMAKE_${kind}_FLAGS " ${ARIADNE_SANITIZE_FLAGS}")
  endforeach()
endif()

# Where ../shared (maps, reference fixtures) lives; tests skip when it is absent.
set(ARIADNE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared data folder")

# Install destinations (lib/, include/) for the ariadne package (runtime/).
include(GNUInstallDirs)
add_subdirectory(schema)
add_subdirectory(runtime)
add_subdirectory(baselines)
# Without the tools these two leave out the parts that need zlib (the .pth
# importer) and OpenCV (PNG maps).
add_subdirectory(model_io)
add_subdirectory(sim)
add_subdirectory(ros)
if(ARIADNE_BUILD_TOOLS)
  add_subdirectory(cli)
  add_subdirectory(tools)
  add_subdirectory(trainer)
endif()
if(ARIADNE_FUZZ AND ARIADNE_BUILD_TOOLS)
  add_subdirectory(fuzz)
endif()
if(ARIADNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ARIADNE_BUILD_BENCH AND ARIADNE_BUILD_TOOLS)
  add_subdirectory(bench)
endif()
