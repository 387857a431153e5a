# The offline trainer: the networks with gradients, discrete SAC, episode
# collection and ariadne-train. Links the simulator, the classical planners
# (experts and rollout bases) and the command-line support of cli/ (OpenCV
# for the learning curves); not the tools, and never linked by the runtime.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The learner-collector messages (collection.fbs), generated beside the model schema's header.
set(ARIADNE_COLLECTION_HEADER ${CMAKE_BINARY_DIR}/generated/ariadne/schema/collection_generated.h)
add_custom_command(
  OUTPUT ${ARIADNE_COLLECTION_HEADER}
  COMMAND ${FLATC} --cpp --scoped-enums -o ${CMAKE_BINARY_DIR}/generated/ariadne/schema
          ${CMAKE_CURRENT_SOURCE_DIR}/collection.fbs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/collection.fbs
  COMMENT "flatc: generating collection_generated.h from collection.fbs"
  VERBATIM)

add_library(ariadne_trainer
  ${ARIADNE_COLLECTION_HEADER}
  adam.cc
  checkpoint.cc
  collection_messages.cc
  critic_probe.cc
  discrete_sac.cc
  episode_collector.cc
  episode_record.cc
  evolution_run.cc
  evolution_strategy.cc
  float_products.cc
  data_parallel_network.cc
  graph_batch.cc
  ground_truth_graph.cc
  learning_curve.cc
  map_source.cc
  mpi_collection.cc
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
  PRIVATE ariadne::schema nlohmann_json::nlohmann_json)
# MPI is optional: without it a run launched with several ranks is refused
# (mpi_collection.h). MPI's C functions, without its deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX GLOBAL)
if(MPI_CXX_FOUND)
  target_link_libraries(ariadne_trainer PRIVATE MPI::MPI_CXX)
  set_property(SOURCE mpi_collection.cc APPEND PROPERTY COMPILE_DEFINITIONS ARIADNE_HAVE_MPI)
endif()
set(ARIADNE_HAVE_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)
# The float products call the runtime's kernels through its private header.
set_property(SOURCE float_products.cc APPEND PROPERTY INCLUDE_DIRECTORIES
             ${PROJECT_SOURCE_DIR}/runtime/src)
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
