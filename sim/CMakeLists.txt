# The simulator: ground truth, lidar, episodes, generated maps, and (with the
# tools, which bring OpenCV) the DungeonMaps PNG and map_server map loaders.
add_library(ariadne_sim
  src/episode.cc
  src/episode_runner.cc
  src/ground_truth.cc
  src/lidar.cc
  src/map_generator.cc
)
add_library(ariadne::sim ALIAS ariadne_sim)
target_include_directories(ariadne_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ariadne_sim PUBLIC ariadne::runtime)
target_compile_options(ariadne_sim PRIVATE -Wall -Wextra)
if(ARIADNE_BUILD_TOOLS)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  target_sources(ariadne_sim PRIVATE src/map_file.cc src/map_png.cc src/map_server.cc)
  target_link_libraries(ariadne_sim PRIVATE ${OpenCV_LIBS})
  target_include_directories(ariadne_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
