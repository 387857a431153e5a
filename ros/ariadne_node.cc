// ariadne_node: plans exploration on a robot's nav_msgs/OccupancyGrid and
// sends it to the next viewpoint on /way_point (TARE's convention).
//
// Callbacks only store the newest message and wake the planning thread, so
// nothing ROS delivers ever waits for a plan. The planning thread takes the
// newest map, the robot pose at that map's time (TF map -> base_link, or the
// newest odometry), and plans when the robot has reached its waypoint (or
// has none yet, or the replanning period is up). A plan made while a newer
// map arrived is dropped and made again on that map.
//
// Topics and parameters: ros/README.md.
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "ros/node_bridge.h"

namespace ariadne::ros {
namespace {

using Clock = std::chrono::steady_clock;

class Node {
 public:
  Node() : private_("~"), listener_(tf_) {}

  // Reads the parameters, loads the model and sets up the core; false (with
  // a fatal log) when the node cannot run.
  bool Start() {
    private_.param<std::string>("model", config_.model_path, ARIADNE_SHIPPED_MODEL);
    private_.param<std::string>("planner", config_.planner, "ariadne");
    private_.param("sensor_range", config_.sensor_range_m, 8.0);
    private_.param("occupied_threshold", config_.occupied_threshold, 65);
    private_.param<std::string>("large_map_planner", config_.large_map_planner, "utility25");
    private_.param("large_map_cells", config_.large_map_cells, 2048);
    int seed = 1;
    private_.param("seed", seed, 1);
    config_.seed = uint64_t(seed);
    private_.param("waypoint_tolerance", tolerance_, 0.3);
    private_.param("replan_period", replan_period_, 0.0);
    private_.param<std::string>("map_frame", map_frame_, "map");
    private_.param<std::string>("robot_frame", robot_frame_, "base_link");
    private_.param<std::string>("odom_topic", odom_topic_, "");
    // Written so that a NaN parameter fails too: every comparison with it is false.
    if (!(tolerance_ > 0.0 && tolerance_ <= 1e3) ||
        !(replan_period_ >= 0.0 && replan_period_ <= 3600.0)) {
      ROS_FATAL(
          "ariadne_node: waypoint_tolerance must be in (0, 1000] m and replan_period in "
          "[0, 3600] s");
      return false;
    }

    if (const std::string error = core_.Init(config_); !error.empty()) {
      ROS_FATAL("ariadne_node: %s", error.c_str());
      return false;
    }
    ::ros::NodeHandle nh;
    waypoint_pub_ = nh.advertise<geometry_msgs::PointStamped>("way_point", 1, true);
    path_pub_ = private_.advertise<nav_msgs::Path>("path", 1, true);
    markers_pub_ = private_.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    status_pub_ = private_.advertise<std_msgs::String>("status", 10, true);
    latency_pub_ = private_.advertise<std_msgs::Float64>("plan_latency_ms", 10);
    map_sub_ = nh.subscribe("map", 1, &Node::OnMap, this);
    if (!odom_topic_.empty()) odom_sub_ = nh.subscribe(odom_topic_, 1, &Node::OnOdometry, this);
    ROS_INFO("ariadne_node: planner %s, model %s, sensor range %.2f m (window cells of %.3f m)",
             core_.planner_name().c_str(), config_.model_path.c_str(), config_.sensor_range_m,
             core_.cell_size());
    PublishStatus("waiting for a map");
    thread_ = std::thread([this] { PlanLoop(); });
    return true;
  }

  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void OnMap(const nav_msgs::OccupancyGrid::ConstPtr& map) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      map_ = map;
      ++map_seq_;
    }
    wake_.notify_all();
  }

  void OnOdometry(const nav_msgs::Odometry::ConstPtr& odom) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      odom_ = odom;
    }
    odom_arrived_.notify_all();
  }

  // The robot in the map frame at `stamp`; false with the reason in *why.
  bool RobotPose(const ::ros::Time& stamp, double* x, double* y, std::string* why) {
    if (!odom_topic_.empty()) {
      // The newest odometry, waiting up to 0.5 s for one of the map's time
      // or later (as the TF lookup waits), so that a map and the pose it was
      // built at go together when they arrive on separate connections.
      nav_msgs::Odometry::ConstPtr odom;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        odom_arrived_.wait_for(lock, std::chrono::milliseconds(500), [&] {
          return stop_ || (odom_ != nullptr && odom_->header.stamp >= stamp);
        });
        odom = odom_;
      }
      if (odom == nullptr) {
        *why = "no odometry on " + odom_topic_ + " yet";
        return false;
      }
      *x = odom->pose.pose.position.x;
      *y = odom->pose.pose.position.y;
    } else {
      try {
        const geometry_msgs::TransformStamped t =
            tf_.lookupTransform(map_frame_, robot_frame_, stamp, ::ros::Duration(0.5));
        *x = t.transform.translation.x;
        *y = t.transform.translation.y;
      } catch (const tf2::TransformException& e) {
        *why = std::string("no robot pose from TF: ") + e.what();
        return false;
      }
    }
    if (!std::isfinite(*x) || !std::isfinite(*y)) {
      *why = "robot pose is not finite";
      return false;
    }
    return true;
  }

  void PlanLoop() {
    uint64_t seen = 0;
    Clock::time_point last_plan = Clock::now();
    while (true) {
      nav_msgs::OccupancyGrid::ConstPtr map;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        const auto ready = [&] { return stop_ || map_seq_ != seen; };
        if (replan_period_ > 0.0) {
          wake_.wait_for(lock, std::chrono::duration<double>(replan_period_), ready);
        } else {
          wake_.wait(lock, ready);
        }
        if (stop_) return;
        map = map_;
        seen = map_seq_;
      }
      if (map == nullptr || done_) continue;
      BridgeGrid grid;
      grid.data = map->data.data();
      grid.size = map->data.size();
      grid.width = int(map->info.width);
      grid.height = int(map->info.height);
      grid.resolution = map->info.resolution;
      grid.origin_x = map->info.origin.position.x;
      grid.origin_y = map->info.origin.position.y;
      grid.origin_yaw = Yaw(map->info.origin.orientation);
      std::string outgrown;
      if (const std::string error = core_.OnMap(grid, &outgrown); !error.empty()) {
        PublishStatus("error: " + error);
        continue;
      }
      if (!outgrown.empty()) ROS_WARN_THROTTLE(10.0, "ariadne_node: %s", outgrown.c_str());
      double x = 0.0, y = 0.0;
      std::string why;
      if (!RobotPose(map->header.stamp, &x, &y, &why)) {
        PublishStatus("error: " + why);
        continue;
      }
      const bool reached = has_target_ && std::hypot(x - target_x_, y - target_y_) <= tolerance_;
      const bool period_up =
          replan_period_ > 0.0 &&
          std::chrono::duration<double>(Clock::now() - last_plan).count() >= replan_period_;
      if (core_.started() && !reached && !replan_now_ && !period_up) continue;

      const Clock::time_point start = Clock::now();
      BridgePlan plan;
      const std::string planned = core_.Plan(x, y, reached, &plan);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      last_plan = Clock::now();
      replan_now_ = false;
      if (!planned.empty()) {
        PublishStatus("error: " + planned);
        continue;
      }
      std_msgs::Float64 latency;
      latency.data = ms;
      latency_pub_.publish(latency);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (map_seq_ != seen) {
          // The observation has moved on to the robot's node; the next pass
          // plans from there on the newer map.
          has_target_ = false;
          replan_now_ = true;
          ROS_DEBUG("ariadne_node: plan dropped, a newer map arrived");
          continue;
        }
      }
      if (plan.done) {
        done_ = true;
        has_target_ = false;
        PublishStatus(plan.reason);  // "done: ...", ExplorationStateMessage().
        PublishMarkers(map->header.stamp, nullptr);
        ROS_INFO("ariadne_node: %s", plan.reason.c_str());
        continue;
      }
      has_target_ = true;
      target_x_ = plan.x;
      target_y_ = plan.y;
      ROS_INFO("ariadne_node: waypoint (%.2f, %.2f) m, planned in %.2f ms%s", plan.x, plan.y, ms,
               plan.fallback ? " (whole map, large_map_planner: map outgrew the window)" : "");
      PublishPlan(map->header.stamp, x, y, plan);
      PublishStatus(plan.fallback ? "exploring (whole map: the map outgrew the model's window)"
                                  : "exploring");
    }
  }

  static double Yaw(const geometry_msgs::Quaternion& q) {
    return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  }

  void PublishStatus(const std::string& text) {
    std_msgs::String msg;
    msg.data = text;
    status_pub_.publish(msg);
    if (text.rfind("error", 0) == 0) ROS_WARN("ariadne_node: %s", text.c_str());
  }

  void PublishPlan(const ::ros::Time& stamp, double x, double y, const BridgePlan& plan) {
    geometry_msgs::PointStamped waypoint;
    waypoint.header.stamp = stamp;
    waypoint.header.frame_id = map_frame_;
    waypoint.point.x = plan.x;
    waypoint.point.y = plan.y;
    waypoint_pub_.publish(waypoint);
    nav_msgs::Path path;
    path.header = waypoint.header;
    for (const auto& [px, py] : {std::pair{x, y}, std::pair{plan.x, plan.y}}) {
      geometry_msgs::PoseStamped pose;
      pose.header = waypoint.header;
      pose.pose.position.x = px;
      pose.pose.position.y = py;
      pose.pose.orientation.w = 1.0;
      path.poses.push_back(pose);
    }
    path_pub_.publish(path);
    PublishMarkers(stamp, &plan);
  }

  // The graph (nodes coloured by utility, edges), the frontiers and the target.
  void PublishMarkers(const ::ros::Time& stamp, const BridgePlan* plan) {
    if (markers_pub_.getNumSubscribers() == 0) return;
    BridgeGraph graph;
    core_.Graph(&graph);
    const auto point = [](double x, double y) {
      geometry_msgs::Point p;
      p.x = x;
      p.y = y;
      return p;
    };
    const auto marker = [&](int id, const char* ns, int type, double scale) {
      visualization_msgs::Marker m;
      m.header.stamp = stamp;
      m.header.frame_id = map_frame_;
      m.ns = ns;
      m.id = id;
      m.type = type;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.scale.x = m.scale.y = m.scale.z = scale;
      m.color.a = 1.0;
      return m;
    };
    const double cell = core_.cell_size();
    visualization_msgs::Marker nodes =
        marker(0, "nodes", visualization_msgs::Marker::SPHERE_LIST, 3 * cell);
    visualization_msgs::Marker edges =
        marker(1, "edges", visualization_msgs::Marker::LINE_LIST, 0.5 * cell);
    edges.color.r = edges.color.g = edges.color.b = 0.6f;
    edges.color.a = 0.5f;
    const int most = std::max(
        1,
        graph.utility.empty() ? 1 : *std::max_element(graph.utility.begin(), graph.utility.end()));
    for (size_t i = 0; i < graph.node_x.size(); ++i) {
      nodes.points.push_back(point(graph.node_x[i], graph.node_y[i]));
      std_msgs::ColorRGBA c;
      c.a = 1.0f;
      c.r = float(graph.utility[i]) / float(most);  // Red: much to see; blue: nothing.
      c.b = 1.0f - c.r;
      nodes.colors.push_back(c);
    }
    for (const int i : graph.edges) edges.points.push_back(point(graph.node_x[i], graph.node_y[i]));
    visualization_msgs::Marker frontiers =
        marker(2, "frontiers", visualization_msgs::Marker::POINTS, cell);
    frontiers.color.r = 1.0f;
    frontiers.color.g = 0.8f;
    for (size_t i = 0; i < graph.frontier_x.size(); ++i) {
      frontiers.points.push_back(point(graph.frontier_x[i], graph.frontier_y[i]));
    }
    visualization_msgs::Marker target =
        marker(3, "target", visualization_msgs::Marker::SPHERE, 6 * cell);
    target.color.g = 1.0f;
    if (plan != nullptr) {
      target.pose.position = point(plan->x, plan->y);
    } else {
      target.action = visualization_msgs::Marker::DELETE;
    }
    visualization_msgs::MarkerArray array;
    array.markers = {nodes, edges, frontiers, target};
    markers_pub_.publish(array);
  }

  ::ros::NodeHandle private_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  ::ros::Subscriber map_sub_, odom_sub_;
  ::ros::Publisher waypoint_pub_, path_pub_, markers_pub_, status_pub_, latency_pub_;

  std::string map_frame_, robot_frame_, odom_topic_;
  double tolerance_ = 0.3, replan_period_ = 0.0;
  BridgeConfig config_;

  // Shared with the callbacks.
  std::mutex mutex_;
  std::condition_variable wake_, odom_arrived_;
  nav_msgs::OccupancyGrid::ConstPtr map_;
  nav_msgs::Odometry::ConstPtr odom_;
  uint64_t map_seq_ = 0;
  bool stop_ = false;

  // The planning thread's own.
  std::thread thread_;
  NodeBridge core_;
  bool has_target_ = false, replan_now_ = false, done_ = false;
  double target_x_ = 0.0, target_y_ = 0.0;
};

}  // namespace
}  // namespace ariadne::ros

int main(int argc, char** argv) {
  ros::init(argc, argv, "ariadne_node");
  ariadne::ros::Node node;
  if (!node.Start()) return 1;
  ros::spin();
  node.Stop();
  return 0;
}
