# The ROS side. The map adapter and the exploration core need no
# ROS and link the runtime and the classical planners only, so every build has
# them and the tests cover them; the node itself comes with Debian's ROS 1
# development packages (found through their pkg-config files, no catkin).
add_library(ariadne_ros_map map_adapter.cc)
add_library(ariadne::ros_map ALIAS ariadne_ros_map)
target_include_directories(ariadne_ros_map PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_ros_map PUBLIC ariadne::runtime)
target_compile_options(ariadne_ros_map PRIVATE -Wall -Wextra -Wpedantic)

add_library(ariadne_ros_core exploration_core.cc)
add_library(ariadne::ros_core ALIAS ariadne_ros_core)
target_link_libraries(ariadne_ros_core PUBLIC ariadne::ros_map ariadne::baselines)
target_compile_options(ariadne_ros_core PRIVATE -Wall -Wextra -Wpedantic)

# ARIADNE_BUILD_ROS: AUTO builds the node when the ROS packages are there.
set(ARIADNE_BUILD_ROS AUTO CACHE STRING "Build ariadne_node (ON, OFF or AUTO: when ROS 1 is found)")
if(ARIADNE_BUILD_ROS STREQUAL "OFF" OR (CMAKE_CROSSCOMPILING AND NOT ARIADNE_BUILD_ROS STREQUAL "ON"))
  return()
endif()
find_package(PkgConfig)
set(ARIADNE_ROS_FOUND FALSE)
if(PkgConfig_FOUND)
  pkg_check_modules(ROS1 IMPORTED_TARGET GLOBAL
                    roscpp tf2_ros nav_msgs geometry_msgs visualization_msgs std_msgs)
  set(ARIADNE_ROS_FOUND ${ROS1_FOUND})
endif()
if(NOT ARIADNE_ROS_FOUND)
  if(ARIADNE_BUILD_ROS STREQUAL "ON")
    message(FATAL_ERROR "ARIADNE_BUILD_ROS=ON but the ROS 1 packages are missing "
                        "(scripts/setup-ros.sh installs them)")
  endif()
  message(STATUS "ariadne_node: not built (no ROS 1 development packages)")
  return()
endif()
set(ARIADNE_ROS_FOUND TRUE PARENT_SCOPE)

# ROS 1's message headers need C++17 (node_bridge.h): the bridge is C++20
# like the rest, the node's ROS side C++17.
add_library(ariadne_ros_bridge STATIC node_bridge.cc)
target_link_libraries(ariadne_ros_bridge PRIVATE ariadne::ros_core)
target_compile_options(ariadne_ros_bridge PRIVATE -Wall -Wextra)
add_executable(ariadne_node ariadne_node.cc)
set_target_properties(ariadne_node PROPERTIES CXX_STANDARD 17)
target_include_directories(ariadne_node PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ariadne_node PRIVATE ariadne_ros_bridge PkgConfig::ROS1)
target_compile_options(ariadne_node PRIVATE -Wall -Wextra)
target_compile_definitions(ariadne_node
  PRIVATE ARIADNE_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/default.ariadne")

# build/ros_package: a ROS package for roslaunch (ROS_PACKAGE_PATH), holding
# the node (a link to the binary), package.xml and the launch file.
set(ARIADNE_ROS_PACKAGE_DIR ${PROJECT_BINARY_DIR}/ros_package)
configure_file(package.xml ${ARIADNE_ROS_PACKAGE_DIR}/package.xml @ONLY)
configure_file(launch/ariadne.launch ${ARIADNE_ROS_PACKAGE_DIR}/launch/ariadne.launch COPYONLY)
add_custom_command(TARGET ariadne_node POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:ariadne_node>
          ${ARIADNE_ROS_PACKAGE_DIR}/ariadne_node)
