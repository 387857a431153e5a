# What the command-line programs share, the tools and ariadne-train alike:
# parsing on CLI11 with the project's value checks, the exit-status frame,
# the output-path check made before any work, and PNG files. The trainer
# links this and not the tools.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(CLI11 CONFIG REQUIRED)

add_library(ariadne_cli
  cli.cc
  output_paths.cc
  png_file.cc
)
add_library(ariadne::cli ALIAS ariadne_cli)
target_include_directories(ariadne_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(ariadne_cli SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(ariadne_cli PUBLIC ariadne::sim ariadne::baselines ariadne::model_io CLI11::CLI11
                                         ${OpenCV_LIBS})
target_compile_options(ariadne_cli PRIVATE -Wall -Wextra)
