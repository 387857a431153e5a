# The offline trainer: the networks with gradients, discrete SAC, episode
# collection and ariadne-train. Links the simulator; never linked by the runtime.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)

add_library(ariadne_trainer
  graph_batch.cc
  parameters.cc
  trainable_network.cc
)
add_library(ariadne::trainer ALIAS ariadne_trainer)
target_include_directories(ariadne_trainer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_trainer
  PUBLIC ariadne::runtime ariadne::model_io ariadne::sim Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(ariadne_trainer PRIVATE -Wall -Wextra)
