find_package(benchmark REQUIRED)

add_executable(ariadne-bench observation_bench.cc)
target_include_directories(ariadne-bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne-bench PRIVATE ariadne::sim benchmark::benchmark)
target_compile_definitions(ariadne-bench PRIVATE ARIADNE_SHARED_DIR="${ARIADNE_SHARED_DIR}")
target_compile_options(ariadne-bench PRIVATE -Wall -Wextra)

if(ARIADNE_BUILD_TESTS)
  # Every benchmark also runs in ctest with a tiny time budget so it cannot rot.
  add_test(NAME bench_smoke COMMAND ariadne-bench --benchmark_min_time=0.001)
  set_tests_properties(bench_smoke PROPERTIES LABELS "bench")
endif()
