add_library(ariadne_runtime
  src/attention_network.cc
  src/c_api.cc
  src/dense_kernels.cc
  src/graph_search.cc
  src/grid_view.cc
  src/guarded_graph_planner.cc
  src/key_node_graph.cc
  src/line_of_sight.cc
  src/model.cc
  src/observation_builder.cc
  src/observation_config.cc
  src/oscillation_guard.cc
  src/plan_result.cc
  src/planner.cc
  src/policy_graph_planner.cc
  src/status.cc
)
add_library(ariadne::runtime ALIAS ariadne_runtime)
# The public surface: installed as is, and on the include path of every user.
target_sources(ariadne_runtime PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ariadne/ariadne.h
  include/ariadne/planning/attention_network.h
  include/ariadne/cell_values.h
  include/ariadne/checked_size.h
  include/ariadne/graph_planner.h
  include/ariadne/geometry.h
  include/ariadne/grid_view.h
  include/ariadne/line_of_sight.h
  include/ariadne/model.h
  include/ariadne/observation_builder.h
  include/ariadne/observation_config.h
  include/ariadne/planning/oscillation_guard.h
  include/ariadne/plan_result.h
  include/ariadne/planner.h
  include/ariadne/planning/arena.h
  include/ariadne/planning/graph_search.h
  include/ariadne/planning/guarded_graph_planner.h
  include/ariadne/planning/key_node_graph.h
  include/ariadne/planning/line_walk.h
  include/ariadne/planning/split_mix64.h
  include/ariadne/planning/policy_graph_planner.h
  include/ariadne/status.h
)
target_include_directories(ariadne_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ariadne_runtime PUBLIC ariadne::schema)
# The public headers use std::span and defaulted comparisons.
target_compile_features(ariadne_runtime PUBLIC cxx_std_20)
# The runtime is firmware-side: no exceptions, no RTTI.
target_compile_options(ariadne_runtime PRIVATE -Wall -Wextra -Wpedantic -fno-exceptions -fno-rtti)
# GCC writes each object's call graph with frame sizes beside it (.ci), which
# tests/runtime/budgets_test.cc adds up along Planner::Plan. Without
# speculative devirtualisation: it would turn the rules' virtual call to their
# planner into a guessed call to the rules' own override, a recursion in the
# graph (and a branch in the code) that no Planner takes.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(ARIADNE_RUNTIME_CALLGRAPH -fcallgraph-info=su -fno-devirtualize-speculatively)
  target_compile_options(ariadne_runtime PRIVATE ${ARIADNE_RUNTIME_CALLGRAPH})
endif()

# The fast kernels, once per instruction set, chosen at Init() from the CPU's
# features (src/dense_kernels.h): on x86-64 the baseline, AVX2 + FMA, the
# same with AVX-VNNI, AVX-512 (F, DQ, BW, VL), the same with VNNI (the
# int8 products' vpdpbusd) and with VNNI and BF16 (the bfloat16 products'
# vdpbf16ps); on aarch64 NEON, and NEON with the dot-product extension
# (ARMv8.2's sdot, for the int8 products, found from HWCAP_ASIMDDP), which every ARMv8-A CPU has (the
# compiler vectorises the portable loops with it); elsewhere (armhf, whose
# Debian baseline has no NEON), or with ARIADNE_NATIVE, the build's own target
# alone. The rest of the runtime is compiled for the baseline.
if(ARIADNE_NATIVE)
  set(ARIADNE_KERNEL_SETS native)
  target_compile_definitions(ariadne_runtime PRIVATE ARIADNE_KERNELS_NATIVE)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(ARIADNE_KERNEL_SETS baseline avx2 avxvnni avx512 avx512vnni avx512bf16)
  target_compile_definitions(ariadne_runtime PRIVATE ARIADNE_KERNELS_X86)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  set(ARIADNE_KERNEL_SETS neon neondot)
  target_compile_definitions(ariadne_runtime PRIVATE ARIADNE_KERNELS_AARCH64)
else()
  set(ARIADNE_KERNEL_SETS baseline)
endif()
set(ARIADNE_KERNEL_FLAGS_avx2 -mavx2 -mfma)
set(ARIADNE_KERNEL_FLAGS_avxvnni -mavx2 -mfma -mavxvnni)
set(ARIADNE_KERNEL_FLAGS_neondot -march=armv8.2-a+dotprod)
set(ARIADNE_KERNEL_FLAGS_avx512 -mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma)
set(ARIADNE_KERNEL_FLAGS_avx512vnni ${ARIADNE_KERNEL_FLAGS_avx512} -mavx512vnni)
set(ARIADNE_KERNEL_FLAGS_avx512bf16 ${ARIADNE_KERNEL_FLAGS_avx512vnni} -mavx512bf16)
foreach(set IN LISTS ARIADNE_KERNEL_SETS)
  add_library(ariadne_kernels_${set} OBJECT src/dense_kernels_target.cc)
  target_include_directories(ariadne_kernels_${set} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(ariadne_kernels_${set} PRIVATE ARIADNE_KERNEL_TARGET=${set})
  # GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized on their
  # own _mm512_undefined_ps() (GCC bug 105593).
  target_compile_options(ariadne_kernels_${set} PRIVATE ${ARIADNE_KERNEL_FLAGS_${set}}
                         -Wall -Wextra -Wpedantic -Wno-maybe-uninitialized -fno-exceptions -fno-rtti
                         ${ARIADNE_RUNTIME_CALLGRAPH})
  target_sources(ariadne_runtime PRIVATE $<TARGET_OBJECTS:ariadne_kernels_${set}>)
endforeach()
# Exported as ariadne::runtime, the name users link in and out of this tree.
set_target_properties(ariadne_runtime PROPERTIES EXPORT_NAME runtime)

# The package `find_package(ariadne)` finds: the runtime, the schema it links
# (installed by schema/) and the classical planners (baselines/), component
# "runtime" of `cmake --install`.
install(TARGETS ariadne_runtime EXPORT ariadneTargets
  ARCHIVE COMPONENT runtime
  LIBRARY COMPONENT runtime
  FILE_SET HEADERS COMPONENT runtime)
set(ARIADNE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ariadne)
install(EXPORT ariadneTargets NAMESPACE ariadne:: DESTINATION ${ARIADNE_PACKAGE_DIR}
        COMPONENT runtime)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/ariadneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ariadneConfig.cmake
  INSTALL_DESTINATION ${ARIADNE_PACKAGE_DIR})
# Before 1.0 a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ariadneConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ariadneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ariadneConfigVersion.cmake
        DESTINATION ${ARIADNE_PACKAGE_DIR} COMPONENT runtime)
