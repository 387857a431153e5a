<?xml version="1.0"?>
<!-- Makes build/ros_package a ROS package, so that roslaunch finds
     ariadne_node (ros/CMakeLists.txt puts the node and the launch file there). -->
<package format="2">
  <name>ariadne</name>
  <version>@PROJECT_VERSION@</version>
  <description>ARiADNE exploration planner: plans on /map, drives through /way_point.</description>
  <maintainer email="ariadne@localhost">ariadne</maintainer>
  <license>none chosen yet</license>
  <depend>roscpp</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>visualization_msgs</depend>
</package>
