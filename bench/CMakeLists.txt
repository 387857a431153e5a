find_package(benchmark REQUIRED)

add_executable(ariadne-bench
  attention_network_bench.cc
  episode_bench.cc
  observation_bench.cc
  planner_bench.cc
  recorded_episode.cc
  trainer_bench.cc
)
# runtime/src for the private kernel header the GEMM benchmark calls.
target_include_directories(ariadne-bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/src)
target_link_libraries(ariadne-bench PRIVATE ariadne::tools_common ariadne::trainer benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(ariadne-bench PRIVATE ARIADNE_SHARED_DIR="${ARIADNE_SHARED_DIR}")
target_compile_options(ariadne-bench PRIVATE -Wall -Wextra)
# The benchmarks run where they are built: BM_FmaPeak measures the build
# machine's vector unit (the runtime it times picks its kernels at run time).
if(ARIADNE_TRAINER_NATIVE AND NOT ARIADNE_NATIVE)
  target_compile_options(ariadne-bench PRIVATE -march=native)
endif()

if(ARIADNE_BUILD_TESTS)
  # Every benchmark also runs in ctest with a tiny time budget so it cannot rot.
  # The SAC iterations run a fixed count (seconds each); ctest takes the fast network's only.
  # The scale-free planner's 16x and 64x floors explore for 40 s; ctest runs 1x and 4x.
  add_test(NAME bench_smoke COMMAND ariadne-bench --benchmark_min_time=0.001
                                    "--benchmark_filter=-(BM_SacIteration|BM_ScaleFreePlannerAtScale/(16|64))")
  add_test(NAME bench_sac_smoke COMMAND ariadne-bench --benchmark_filter=BM_SacIteration/0/1)
  set_tests_properties(bench_smoke bench_sac_smoke PROPERTIES LABELS "bench")
endif()
