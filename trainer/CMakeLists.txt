# The offline trainer: the networks with gradients, discrete SAC, episode
# collection and ariadne-train. Links the simulator, the classical planners
# (experts and rollout bases) and the command-line support of cli/ (OpenCV
# for the learning curves); not the tools, and never linked by the runtime.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(ariadne_trainer
  adam.cc
  checkpoint.cc
  critic_probe.cc
  discrete_sac.cc
  episode_collector.cc
  episode_record.cc
  evolution_run.cc
  evolution_strategy.cc
  data_parallel_network.cc
  graph_batch.cc
  ground_truth_graph.cc
  learning_curve.cc
  map_source.cc
  parameters.cc
  privileged_features.cc
  replay_buffer.cc
  rollout_labeler.cc
  train_config.cc
  trainable_network.cc
  training_run.cc
)
add_library(ariadne::trainer ALIAS ariadne_trainer)
target_include_directories(ariadne_trainer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_trainer
  PUBLIC ariadne::runtime ariadne::model_io ariadne::sim ariadne::baselines ariadne::cli Eigen3::Eigen
         OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json)
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ARIADNE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set_source_files_properties(training_run.cc PROPERTIES COMPILE_DEFINITIONS
  "ARIADNE_VERSION=\"${PROJECT_VERSION}\";ARIADNE_GIT_COMMIT=\"${ARIADNE_GIT_COMMIT}\"")
# GCC 12 warns inside Eigen's AVX-512 intrinsics (maybe-uninitialized), not in our code.
target_compile_options(ariadne_trainer PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)

add_executable(ariadne-train main.cc)
target_link_libraries(ariadne-train PRIVATE ariadne::trainer)
target_compile_definitions(ariadne-train PRIVATE ARIADNE_SHARED_DIR="${ARIADNE_SHARED_DIR}")
target_compile_options(ariadne-train PRIVATE -Wall -Wextra)
add_executable(ariadne-evolve evolve_main.cc)
target_link_libraries(ariadne-evolve PRIVATE ariadne::trainer)
target_compile_options(ariadne-evolve PRIVATE -Wall -Wextra)

# Built for the machine that trains (CMakeLists.txt, ARIADNE_TRAINER_NATIVE):
# only binaries that link the trainer (ariadne-train, the tests) carry it.
if(ARIADNE_TRAINER_NATIVE AND NOT ARIADNE_NATIVE)
  target_compile_options(ariadne_trainer PRIVATE -march=native)
  target_compile_options(ariadne-train PRIVATE -march=native)
  target_compile_options(ariadne-evolve PRIVATE -march=native)
endif()
