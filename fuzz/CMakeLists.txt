# libFuzzer targets (clang): scripts/fuzz.sh configures build-fuzz/ with
# clang, -DARIADNE_FUZZ=ON and the sanitizers plus fuzzer-no-link, so that
# every library is instrumented; docs/fuzzing.md says how to run them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ARIADNE_FUZZ needs clang (libFuzzer): CXX=clang++ CC=clang")
endif()

set(ARIADNE_FUZZ_TARGETS model_loader pth_reader map_png map_server observation weights_manifest)
foreach(name IN LISTS ARIADNE_FUZZ_TARGETS)
  add_executable(ariadne_fuzz_${name} ${name}_fuzzer.cc)
  target_include_directories(ariadne_fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(ariadne_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(ariadne_fuzz_model_loader PRIVATE ariadne::runtime)
target_link_libraries(ariadne_fuzz_pth_reader PRIVATE ariadne::model_io)
target_link_libraries(ariadne_fuzz_map_png PRIVATE ariadne::sim)
target_link_libraries(ariadne_fuzz_map_server PRIVATE ariadne::sim)
target_link_libraries(ariadne_fuzz_observation PRIVATE ariadne::model_io)
target_link_libraries(ariadne_fuzz_weights_manifest PRIVATE ariadne::model_io)

add_executable(ariadne_fuzz_seeds make_seed_corpus.cc)
target_include_directories(ariadne_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_fuzz_seeds PRIVATE ariadne::model_io ariadne::sim)
