add_library(ariadne_runtime
  src/attention_network.cc
  src/dense_kernels.cc
  src/graph_search.cc
  src/grid_view.cc
  src/line_of_sight.cc
  src/model.cc
  src/nbvp_planner.cc
  src/nearest_frontier_planner.cc
  src/observation_builder.cc
  src/observation_config.cc
  src/planner.cc
  src/policy_planner.cc
  src/status.cc
  src/tare_local_planner.cc
  src/utility_planner.cc
)
add_library(ariadne::runtime ALIAS ariadne_runtime)
target_include_directories(ariadne_runtime
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ariadne_runtime PUBLIC ariadne::schema)
# The runtime is firmware-side: no exceptions, no RTTI.
target_compile_options(ariadne_runtime PRIVATE -Wall -Wextra -Wpedantic -fno-exceptions -fno-rtti)
# GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized on their own
# _mm512_undefined_ps() (GCC bug 105593); silence it for the kernels only.
set_source_files_properties(src/dense_kernels.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
