<!-- ariadne_node with its parameters (ros/README.md has the table).
     roslaunch ariadne ariadne.launch planner:=utility10 sensor_range:=10.0 -->
<launch>
  <arg name="planner" default="ariadne"/>
  <!-- Empty: the shipped models/default.ariadne of the source tree the node was built from. -->
  <arg name="model" default=""/>
  <arg name="sensor_range" default="8.0"/>
  <arg name="waypoint_tolerance" default="0.3"/>
  <arg name="replan_period" default="0.0"/>
  <arg name="map_frame" default="map"/>
  <arg name="robot_frame" default="base_link"/>
  <arg name="odom_topic" default=""/>
  <arg name="map_topic" default="map"/>
  <arg name="waypoint_topic" default="way_point"/>

  <node pkg="ariadne" type="ariadne_node" name="ariadne_node" output="screen" required="true">
    <param name="planner" value="$(arg planner)"/>
    <param name="model" value="$(arg model)" if="$(eval arg('model') != '')"/>
    <param name="sensor_range" value="$(arg sensor_range)"/>
    <param name="waypoint_tolerance" value="$(arg waypoint_tolerance)"/>
    <param name="replan_period" value="$(arg replan_period)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="robot_frame" value="$(arg robot_frame)"/>
    <param name="odom_topic" value="$(arg odom_topic)"/>
    <remap from="map" to="$(arg map_topic)"/>
    <remap from="way_point" to="$(arg waypoint_topic)"/>
  </node>
</launch>
