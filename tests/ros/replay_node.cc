// ariadne_ros_replay: the other end of the closed-loop ROS test
// (ros_closed_loop_test.sh). Publishes a DungeonMaps map's growing belief on
// /map at a real resolution and the robot on TF (map -> base_link), moves the
// robot to every /way_point ariadne_node sends and senses there, until the
// node's status says done; the pose also goes out as nav_msgs/Odometry on
// /odom. With --bad-messages it first sends, at the third waypoint, an empty
// map, a map of zero resolution, a map whose data size is wrong, a NaN pose,
// a map with no pose and a map that shrank, and checks that the node answers
// each of the first five with an error status and goes on after all six. With
// --odom the node reads the pose from /odom: the NaN pose then reaches it
// (tf2 refuses one) and there is no "no pose" case. With --model the world's
// graph is that model's observation (a scale-free model's spaced lattice),
// as the node plans with it.
//
// A map_server .yaml is a robot's floor at its own resolution and origin: the
// robot drives to each waypoint off the world's graph, and the world agrees
// with a done when at least --min-explored of its free cells are known.
//
// Prints "replay: steps S length L explored E world_done D" and exits 0 when
// the node said done, the world agrees and every bad message was answered.
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "tests/ros/replay_world.h"

namespace {

using ariadne::ros::testing::ReplayWorld;

struct Args {
  std::string map;
  std::string model;  // The graph of this model's observation (ReplayWorld::Load).
  double resolution = 0.1;
  double timeout = 300.0;
  bool bad_messages = false;
  bool odom = false;
  double min_explored = 1.0;  // A robot's floor is explored at this share of its free cells.
};

bool WaitFor(const std::function<bool()>& ready, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

class Replay {
 public:
  explicit Replay(const Args& args) : args_(args) {}

  int Run() {
    if (const std::string e = world_.Load(args_.map, args_.resolution, args_.model); !e.empty()) {
      std::fprintf(stderr, "replay: %s\n", e.c_str());
      return 2;
    }
    ros::NodeHandle nh;
    map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    waypoint_sub_ = nh.subscribe("way_point", 10, &Replay::OnWaypoint, this);
    status_sub_ = nh.subscribe("ariadne_node/status", 100, &Replay::OnStatus, this);
    if (!WaitFor(
            [&] {
              return map_pub_.getNumSubscribers() > 0 && status_sub_.getNumPublishers() > 0 &&
                     (!args_.odom || odom_pub_.getNumSubscribers() > 0);
            },
            30.0)) {
      return Fail("ariadne_node did not connect");
    }
    PublishWorld();
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(args_.timeout);
    while (ros::ok() && !node_done_) {
      if (ros::WallTime::now() > deadline) return Fail("timed out before the node said done");
      ros::spinOnce();
      if (!has_waypoint_) {
        // As SLAM republishes its map: a node that missed this state's pose
        // (TF connects on its own, after the map) gets it again instead of
        // waiting for ever. A step takes milliseconds, so a normal run never
        // comes here.
        if (ros::WallTime::now() - last_published_ > ros::WallDuration(2.0)) {
          std::fprintf(stderr, "replay: no waypoint for 2 s, the world again\n");
          PublishWorld();
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      has_waypoint_ = false;
      if (args_.bad_messages && world_.steps() == 3 && !bad_sent_) {
        bad_sent_ = true;
        if (!SendBadMessages()) return 1;
      }
      if (const std::string e = world_.MoveTo(waypoint_x_, waypoint_y_); !e.empty()) {
        return Fail("waypoint (" + std::to_string(waypoint_x_) + ", " +
                    std::to_string(waypoint_y_) + "): " + e);
      }
      PublishWorld();
    }
    const bool world_done =
        world_.on_floor() ? world_.explored() >= args_.min_explored : world_.done();
    std::printf("replay: steps %d length %.2f explored %.4f world_done %d node_status \"%s\"\n",
                world_.steps(), world_.trajectory_length(), world_.explored(), world_done ? 1 : 0,
                statuses_.back().c_str());
    if (!world_done) return Fail("the node said done but the world is not explored");
    if (args_.bad_messages && !bad_sent_) return Fail("the run ended before the bad messages");
    return 0;
  }

 private:
  int Fail(const std::string& why) {
    std::fprintf(stderr, "replay: FAILED: %s\n", why.c_str());
    return 1;
  }

  void OnWaypoint(const geometry_msgs::PointStamped::ConstPtr& p) {
    waypoint_x_ = p->point.x;
    waypoint_y_ = p->point.y;
    has_waypoint_ = true;
  }

  void OnStatus(const std_msgs::String::ConstPtr& s) {
    statuses_.push_back(s->data);
    if (s->data.rfind("done", 0) == 0) node_done_ = true;
  }

  nav_msgs::OccupancyGrid Grid(const ros::Time& stamp) const {
    nav_msgs::OccupancyGrid grid;
    grid.header.stamp = stamp;
    grid.header.frame_id = "map";
    grid.info.resolution = float(world_.resolution());
    grid.info.origin.position.x = world_.origin_x();
    grid.info.origin.position.y = world_.origin_y();
    grid.info.width = uint32_t(world_.width());
    grid.info.height = uint32_t(world_.height());
    grid.info.origin.orientation.w = 1.0;
    world_.Belief(&grid.data);
    return grid;
  }

  void SendPose(const ros::Time& stamp, double x, double y) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = "map";
    t.child_frame_id = "base_link";
    t.transform.translation.x = x;
    t.transform.translation.y = y;
    t.transform.rotation.w = 1.0;
    tf_.sendTransform(t);
    nav_msgs::Odometry odom;
    odom.header = t.header;
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = x;
    odom.pose.pose.position.y = y;
    odom.pose.pose.orientation.w = 1.0;
    odom_pub_.publish(odom);
  }

  // TF first, then the map of the same time: the node looks the pose up at the map's stamp.
  void PublishWorld() {
    const ros::Time stamp = ros::Time::now();
    double x, y;
    world_.Robot(&x, &y);
    SendPose(stamp, x, y);
    map_pub_.publish(Grid(stamp));
    last_published_ = ros::WallTime::now();
  }

  // Publishes `grid` (after `before`, if any) and waits for a status that
  // starts with "error" and contains `expected`.
  bool ExpectError(const char* what, const std::string& expected,
                   const std::function<void(nav_msgs::OccupancyGrid*)>& spoil, bool pose = true) {
    const size_t mark = statuses_.size();
    const ros::Time stamp = ros::Time::now();
    double x, y;
    world_.Robot(&x, &y);
    if (pose) SendPose(stamp, x, y);
    nav_msgs::OccupancyGrid grid = Grid(stamp);
    spoil(&grid);
    map_pub_.publish(grid);
    const bool answered = WaitFor(
        [&] {
          for (size_t i = mark; i < statuses_.size(); ++i) {
            if (statuses_[i].rfind("error", 0) == 0 &&
                statuses_[i].find(expected) != std::string::npos) {
              return true;
            }
          }
          return false;
        },
        10.0);
    if (!answered) {
      std::fprintf(stderr, "replay: FAILED: no error status for %s (wanted \"%s\")\n", what,
                   expected.c_str());
      return false;
    }
    std::printf("replay: %s -> \"%s\"\n", what, statuses_.back().c_str());
    return true;
  }

  bool SendBadMessages() {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!ExpectError("empty map", "map is empty", [](nav_msgs::OccupancyGrid* g) {
          g->info.width = g->info.height = 0;
          g->data.clear();
        })) {
      return false;
    }
    if (!ExpectError("zero resolution", "resolution",
                     [](nav_msgs::OccupancyGrid* g) { g->info.resolution = 0.0f; })) {
      return false;
    }
    if (!ExpectError("size mismatch", "size",
                     [](nav_msgs::OccupancyGrid* g) { g->data.resize(10); })) {
      return false;
    }
    // A NaN pose. Over TF, tf2 refuses it, so the node finds no pose at the
    // map's time; over odometry it reaches the node.
    SendPose(ros::Time::now(), nan, 1.0);
    if (!ExpectError(
            "NaN pose", args_.odom ? "not finite" : "no robot pose",
            [](nav_msgs::OccupancyGrid*) {}, /*pose=*/false)) {
      return false;
    }
    if (!args_.odom && !ExpectError(
                           "missing TF", "no robot pose", [](nav_msgs::OccupancyGrid*) {},
                           /*pose=*/false)) {
      return false;
    }
    // A map that shrank to its lower left quarter. Taken when some of the
    // known area is in it (the rest reads unknown; no plan, as the robot has
    // not moved); refused with an error status when none is, since a map
    // with nothing known would lose the robot's. Either way the node goes on:
    // the run must still finish.
    const size_t mark = statuses_.size();
    const ros::Time stamp = ros::Time::now();
    double x, y;
    world_.Robot(&x, &y);
    SendPose(stamp, x, y);
    nav_msgs::OccupancyGrid grid = Grid(stamp);
    const int w = world_.width() / 2, h = world_.height() / 2;
    std::vector<int8_t> quarter(size_t(w) * h);
    for (int r = 0; r < h; ++r) {
      std::copy_n(grid.data.begin() + size_t(r) * world_.width(), w,
                  quarter.begin() + size_t(r) * w);
    }
    grid.info.width = uint32_t(w);
    grid.info.height = uint32_t(h);
    grid.data = quarter;
    map_pub_.publish(grid);
    WaitFor([] { return false; }, 1.0);
    std::printf("replay: shrunk map -> %s\n",
                statuses_.size() > mark ? ("\"" + statuses_.back() + "\"").c_str() : "no status");
    return true;
  }

  Args args_;
  ReplayWorld world_;
  ros::Publisher map_pub_, odom_pub_;
  ros::Subscriber waypoint_sub_, status_sub_;
  tf2_ros::TransformBroadcaster tf_;
  std::vector<std::string> statuses_{""};
  ros::WallTime last_published_;
  double waypoint_x_ = 0.0, waypoint_y_ = 0.0;
  bool has_waypoint_ = false, node_done_ = false, bad_sent_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "ariadne_replay");
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--map" && i + 1 < argc) {
      args.map = argv[++i];
    } else if (a == "--model" && i + 1 < argc) {
      args.model = argv[++i];
    } else if (a == "--resolution" && i + 1 < argc) {
      args.resolution = std::stod(argv[++i]);
    } else if (a == "--timeout" && i + 1 < argc) {
      args.timeout = std::stod(argv[++i]);
    } else if (a == "--bad-messages") {
      args.bad_messages = true;
    } else if (a == "--odom") {
      args.odom = true;
    } else if (a == "--min-explored" && i + 1 < argc) {
      args.min_explored = std::stod(argv[++i]);
    } else {
      std::fprintf(
          stderr,
          "usage: ariadne_ros_replay --map FILE.png|FILE.yaml [--model M.ariadne] "
          "[--resolution M] [--timeout S] [--bad-messages] [--odom] [--min-explored SHARE]\n");
      return 2;
    }
  }
  if (args.map.empty()) {
    std::fprintf(stderr, "ariadne_ros_replay: --map is required\n");
    return 2;
  }
  return Replay(args).Run();
}
