#include "tools/common/render.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <span>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ariadne/cell_values.h"

namespace ariadne::tools {
namespace {

// BGR colours.
const cv::Scalar kFrontierColor(0, 0, 255);
const cv::Scalar kEdgeColor(140, 180, 210);  // Tan.
const cv::Scalar kTrajectoryColor(255, 0, 0);
const cv::Scalar kGuidepostColor(0, 0, 0);
const cv::Scalar kStartColor(0, 170, 0);
const cv::Scalar kRobotColor(255, 0, 255);
const cv::Scalar kBannerColor(255, 255, 255);
const cv::Scalar kTextColor(0, 0, 0);
constexpr int kColorMap = cv::COLORMAP_VIRIDIS;
constexpr int kLegendWidth = 100;

// The colour map sampled at 256 levels, a 1 x 256 BGR row.
cv::Mat ColorLut() {
  cv::Mat levels(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) levels.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  cv::Mat lut;
  cv::applyColorMap(levels, lut, kColorMap);
  return lut;
}

cv::Scalar UtilityColor(const cv::Mat& lut, int utility, int utility_max) {
  const int clamped = std::clamp(utility, 0, utility_max);
  const int level = (clamped * 255 + utility_max / 2) / utility_max;
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, level);
  return cv::Scalar(c[0], c[1], c[2]);
}

// The belief as a grey image: free 255, unknown 127, anything else (occupied) 0.
cv::Mat BeliefImage(const GridView& belief) {
  cv::Mat grey(belief.height, belief.width, CV_8UC1);
  for (int y = 0; y < belief.height; ++y) {
    const uint8_t* in = belief.cells + static_cast<size_t>(y) * belief.stride;
    uint8_t* out = grey.ptr<uint8_t>(y);
    for (int x = 0; x < belief.width; ++x) {
      out[x] = in[x] == kCellFree ? 255 : in[x] == kCellUnknown ? 127 : 0;
    }
  }
  return grey;
}

void DrawBanner(const sim::Episode& episode, const cv::Mat& lut, const RenderOptions& options,
                cv::Mat* image, int top) {
  const int width = image->cols;
  cv::rectangle(*image, cv::Rect(0, top, width, kRenderBannerHeight), kBannerColor, cv::FILLED);
  char text[160];
  std::snprintf(text, sizeof(text), "step %d  length %.1f  explored %.1f%%  nodes %d%s",
                episode.steps(), episode.travel_distance(), 100.0 * episode.explored_ratio(),
                episode.observation().node_count(), episode.done() ? "  done" : "");
  const double font_scale = 0.45;
  const int baseline = top + kRenderBannerHeight - 9;
  cv::putText(*image, text, cv::Point(6, baseline), cv::FONT_HERSHEY_SIMPLEX, font_scale,
              kTextColor, 1, cv::LINE_AA);

  // Utility colour bar at the right: "0 [bar] max".
  const int bar_x1 = width - 30;
  const int bar_x0 = bar_x1 - kLegendWidth;
  const int bar_y0 = top + 8;
  const int bar_h = kRenderBannerHeight - 16;
  for (int i = 0; i < kLegendWidth; ++i) {
    const cv::Vec3b c = lut.at<cv::Vec3b>(0, i * 255 / (kLegendWidth - 1));
    cv::line(*image, cv::Point(bar_x0 + i, bar_y0), cv::Point(bar_x0 + i, bar_y0 + bar_h - 1),
             cv::Scalar(c[0], c[1], c[2]));
  }
  cv::putText(*image, "0", cv::Point(bar_x0 - 12, baseline), cv::FONT_HERSHEY_SIMPLEX, font_scale,
              kTextColor, 1, cv::LINE_AA);
  cv::putText(*image, std::to_string(options.utility_max), cv::Point(bar_x1 + 4, baseline),
              cv::FONT_HERSHEY_SIMPLEX, font_scale, kTextColor, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat RenderEpisode(const sim::Episode& episode, const RenderOptions& options) {
  static const cv::Mat lut = ColorLut();
  const int scale = std::max(options.scale, 1);
  RenderOptions effective = options;
  effective.utility_max = std::max(options.utility_max, 1);
  const auto at = [scale](Point p) {
    return cv::Point(p.x * scale + scale / 2, p.y * scale + scale / 2);
  };

  const GridView belief = episode.belief();
  cv::Mat grey;
  cv::resize(BeliefImage(belief), grey, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::Mat image(grey.rows + kRenderBannerHeight, grey.cols, CV_8UC3);
  cv::Mat map_area = image(cv::Rect(0, 0, grey.cols, grey.rows));
  cv::cvtColor(grey, map_area, cv::COLOR_GRAY2BGR);

  const ObservationBuilder& obs = episode.observation();
  const std::span<const Point> nodes = obs.node_coords();
  if (options.draw_edges) {
    for (int i = 0; i < obs.node_count(); ++i) {
      for (const int32_t j : obs.neighbors(i)) {
        // Edges are directed; draw each linked pair once.
        if (j > i || (j < i && std::ranges::find(obs.neighbors(j), i) == obs.neighbors(j).end())) {
          cv::line(map_area, at(nodes[i]), at(nodes[j]), kEdgeColor, 1, cv::LINE_AA);
        }
      }
    }
  }

  const std::vector<Point>& route = episode.trajectory();
  std::vector<cv::Point> polyline;
  polyline.reserve(route.size());
  for (const Point& p : route) polyline.push_back(at(p));
  if (polyline.size() > 1) {
    cv::polylines(map_area, polyline, false, kTrajectoryColor, 2, cv::LINE_AA);
  }

  const int frontier_half = std::max(1, scale);
  for (const Point& f : obs.frontiers()) {
    const cv::Point c = at(f);
    cv::rectangle(map_area, cv::Point(c.x - frontier_half, c.y - frontier_half),
                  cv::Point(c.x + frontier_half, c.y + frontier_half), kFrontierColor, cv::FILLED);
  }

  const int node_radius = std::max(2, scale + 1);
  const std::span<const int32_t> utility = obs.utilities();
  const std::span<const uint8_t> guidepost = obs.guidepost();
  for (int i = 0; i < obs.node_count(); ++i) {
    const cv::Point c = at(nodes[i]);
    cv::circle(map_area, c, node_radius, UtilityColor(lut, utility[i], effective.utility_max),
               cv::FILLED, cv::LINE_AA);
    if (guidepost[i] != 0) {
      cv::circle(map_area, c, node_radius + 1, kGuidepostColor, 1, cv::LINE_AA);
    }
  }

  cv::circle(map_area, at(episode.truth().start), node_radius + 3, kStartColor, cv::FILLED,
             cv::LINE_AA);
  cv::circle(map_area, at(episode.robot()), node_radius + 4, kRobotColor, 2, cv::LINE_AA);

  DrawBanner(episode, lut, effective, &image, grey.rows);
  return image;
}

bool AnimationWriter::OpenFrames(const std::string& directory, std::string* error) {
  Close();
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    *error = "cannot create the frame directory " + directory +
             (ec ? ": " + ec.message() : std::string(": not a directory"));
    return false;
  }
  directory_ = directory;
  mode_ = Mode::kFrames;
  return true;
}

bool AnimationWriter::OpenVideo(const std::string& path, double fps, cv::Size frame_size,
                                std::string* error) {
  Close();
  const std::string extension = std::filesystem::path(path).extension().string();
  int fourcc = 0;
  if (extension == ".mp4") {
    fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else if (extension == ".avi") {
    fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else {
    *error = "video " + path + ": unsupported extension (use .mp4 or .avi)";
    return false;
  }
  bool opened = false;
  try {
    opened = video_.open(path, fourcc, fps, frame_size, true);
  } catch (const cv::Exception& e) {
    *error = "video " + path + ": " + e.what();
    return false;
  }
  if (!opened || !video_.isOpened()) {
    *error = "video " + path + ": OpenCV cannot write this format here (no " +
             (extension == ".mp4" ? std::string("mp4v") : std::string("MJPG")) +
             " encoder in its video backend); try --frames DIR";
    return false;
  }
  frame_size_ = frame_size;
  mode_ = Mode::kVideo;
  return true;
}

bool AnimationWriter::Write(const cv::Mat& frame, std::string* error) {
  switch (mode_) {
    case Mode::kClosed:
      *error = "animation writer is not open";
      return false;
    case Mode::kFrames: {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%05d.png", frames_written_);
      if (!cli::WritePng(frame, (std::filesystem::path(directory_) / name).string(), error)) {
        return false;
      }
      break;
    }
    case Mode::kVideo:
      // VideoWriter drops frames of another size or type silently.
      if (frame.size() != frame_size_ || frame.type() != CV_8UC3) {
        *error = "video frame " + std::to_string(frames_written_) +
                 " does not match the video's size or is not 8-bit BGR";
        return false;
      }
      video_.write(frame);
      break;
  }
  ++frames_written_;
  return true;
}

void AnimationWriter::Close() {
  if (mode_ == Mode::kVideo) video_.release();
  mode_ = Mode::kClosed;
  frames_written_ = 0;
}

}  // namespace ariadne::tools
