# The ROS side (issue 10). The map adapter needs no ROS and links the runtime
# only, so every build has it and the tests cover it; the node itself comes
# with the ROS development packages.
add_library(ariadne_ros_map map_adapter.cc)
add_library(ariadne::ros_map ALIAS ariadne_ros_map)
target_include_directories(ariadne_ros_map PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_ros_map PUBLIC ariadne::runtime)
target_compile_options(ariadne_ros_map PRIVATE -Wall -Wextra -Wpedantic)
