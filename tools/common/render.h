// Pictures of an episode in the style of the ARiADNE paper's Fig. 3 (Cao et
// al., ICRA 2023): the belief (unknown grey, free white, occupied black), the
// frontiers (red), the viewpoint graph (tan edges, nodes coloured by utility),
// the route so far (blue, guidepost nodes ringed), the start (green) and the
// robot (magenta), above a banner with the step, trajectory length, explored
// share and a utility colour bar.
#ifndef ARIADNE_TOOLS_COMMON_RENDER_H_
#define ARIADNE_TOOLS_COMMON_RENDER_H_

#include <string>

#include <opencv2/core.hpp>

#include <opencv2/videoio.hpp>
#include "cli/png_file.h"

#include "ariadne/sim/episode.h"

namespace ariadne::tools {

struct RenderOptions {
  int scale = 2;         // Output pixels per map cell; values below 1 count as 1.
  int utility_max = 50;  // Utility at the top of the colour scale (the feature
                         // normalisation, ../shared/docs/reference-setting.md); higher ones saturate;
                         // values below 1 count as 1.
  bool draw_edges = true;
};

// Height in pixels of the banner under the map.
inline constexpr int kRenderBannerHeight = 28;

// A BGR image of width * scale by height * scale + kRenderBannerHeight pixels
// (the banner needs width * scale >= 320 to show everything).
cv::Mat RenderEpisode(const sim::Episode& episode, const RenderOptions& options = {});

// Writes a sequence of equally sized frames, either as numbered PNG files or
// as one video. Open once, Write() each frame, Close() (also done by the
// destructor) to finish a video file.
class AnimationWriter {
 public:
  AnimationWriter() = default;
  ~AnimationWriter() { Close(); }
  AnimationWriter(const AnimationWriter&) = delete;
  AnimationWriter& operator=(const AnimationWriter&) = delete;

  // Frames go to `directory`/frame_00000.png, frame_00001.png, ...; the
  // directory is created when missing and existing frames are overwritten.
  bool OpenFrames(const std::string& directory, std::string* error);
  // Frames go to a video at `path` whose extension picks the codec: .mp4 (mp4v)
  // or .avi (MJPG). Fails with a message when OpenCV has no backend for it.
  bool OpenVideo(const std::string& path, double fps, cv::Size frame_size, std::string* error);
  // `frame` must be BGR 8-bit and, for a video, of the size given to OpenVideo().
  bool Write(const cv::Mat& frame, std::string* error);
  void Close();

  int frames_written() const { return frames_written_; }

 private:
  enum class Mode { kClosed, kFrames, kVideo };
  Mode mode_ = Mode::kClosed;
  std::string directory_;
  cv::VideoWriter video_;
  cv::Size frame_size_;
  int frames_written_ = 0;
};

}  // namespace ariadne::tools

#endif  // ARIADNE_TOOLS_COMMON_RENDER_H_
