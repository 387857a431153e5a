// The DungeonMaps PNG encoding (../shared/docs/reference-setting.md, "Maps"). The published
// loader is skimage's io.imread(path, as_gray=True) * 255, truncated to int:
// RGBA is first composited over white (rgba2rgb), then luma = 0.2125 R +
// 0.7154 G + 0.0721 B. On the colours of the real maps that gives 194.93
// (free) and 208.71 (start square), far from an integer, so the order of the
// floating-point operations cannot change them; walls give 127 within
// rounding, which may truncate to 126 but is occupied either way.
#include "ariadne/sim/map_png.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ariadne/cell_values.h"
#include "ariadne/checked_size.h"
#include "ariadne/geometry.h"
#include "ariadne/sim/ground_truth.h"
#include "map_file.h"

namespace ariadne::sim {
namespace {

using internal::CheckPngHeader;
using internal::ReadMapFile;

constexpr int kFreeLumaAbove = 150;  // Luma > 150 is free, the start square included.
constexpr int kStartLuma = 208;      // The start square's colour (255, 216, 0).
constexpr int kStartSquareSide = 16;
// The start is the 128th start pixel in row-major order: in a 16 x 16 square
// with top-left (x0, y0), that is (x0 + 15, y0 + 7).
constexpr int kStartPixelIndex = 127;
constexpr int kStartDx = kStartPixelIndex % kStartSquareSide;
constexpr int kStartDy = kStartPixelIndex / kStartSquareSide;

// Colours written by SaveDungeonMap, in OpenCV's BGRA order.
const cv::Vec4b kWallBgra(127, 127, 127, 255);
const cv::Vec4b kFreeBgra(194, 195, 195, 255);
const cv::Vec4b kStartBgra(0, 216, 255, 255);

bool Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

int Luma(double r, double g, double b) { return int(0.2125 * r + 0.7154 * g + 0.0721 * b); }

// skimage's rgba2rgb: c' = (1 - alpha) * white + alpha * c, on a 0..255 scale.
double OverWhite(uint8_t c, double alpha) { return (1.0 - alpha) * 255.0 + alpha * c; }

// The luma of one pixel of an 8-bit image with 1, 3 (BGR) or 4 (BGRA)
// channels. A grey image's value is taken as its luma (the published loader
// mishandles grey images: it multiplies the uint8 values by 255 with wrap-around).
int PixelLuma(const uint8_t* p, int channels) {
  if (channels == 1) return p[0];
  if (channels == 3) return Luma(p[2], p[1], p[0]);
  const double alpha = p[3] / 255.0;
  return Luma(OverWhite(p[2], alpha), OverWhite(p[1], alpha), OverWhite(p[0], alpha));
}

}  // namespace

bool LoadDungeonMap(const std::string& path, GroundTruth* out, std::string* error,
                    int expected_width, int expected_height) {
  std::vector<uint8_t> bytes;
  if (!ReadMapFile(path, &bytes, error)) return false;
  return DecodeDungeonMap(bytes, path, out, error, expected_width, expected_height);
}

bool DecodeDungeonMap(const std::vector<uint8_t>& bytes, const std::string& path,
                      GroundTruth* out, std::string* error, int expected_width,
                      int expected_height) {
  if (!CheckPngHeader(path, bytes, expected_width, expected_height, error)) return false;
  // imdecode rather than imread: a missing file is reported above, and OpenCV
  // prints nothing of its own.
  const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty()) return Fail(error, path + ": not a readable image (PNG expected)");
  if (image.depth() != CV_8U) {
    return Fail(error, path + ": " + std::to_string(8 * image.elemSize1()) +
                           "-bit channels, 8-bit expected");
  }
  const int channels = image.channels();
  if (channels != 1 && channels != 3 && channels != 4) {
    return Fail(error, path + ": " + std::to_string(channels) +
                           " channels, expected 1 (grey), 3 (RGB) or 4 (RGBA)");
  }
  if (expected_width > 0 && expected_height > 0 &&
      (image.cols != expected_width || image.rows != expected_height)) {
    return Fail(error, path + ": image is " + std::to_string(image.cols) + "x" +
                           std::to_string(image.rows) + ", expected " +
                           std::to_string(expected_width) + "x" + std::to_string(expected_height));
  }

  std::vector<uint8_t> cells(size_t(image.rows) * size_t(image.cols));
  int start_pixels = 0;
  Point start;
  // The bounding box of the start pixels: one start square fits in 16 x 16.
  Window start_box = Window::Empty();
  // The maps hold long runs of one colour: the last pixel's luma is reused.
  uint32_t last_pixel = 0;
  int last_luma = -1;
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* row = image.ptr<uint8_t>(y);
    uint8_t* out_row = cells.data() + size_t(y) * size_t(image.cols);
    for (int x = 0; x < image.cols; ++x) {
      const uint8_t* p = row + size_t(x) * size_t(channels);
      uint32_t pixel = 0;
      for (int c = 0; c < channels; ++c) pixel = (pixel << 8) | p[c];
      if (last_luma < 0 || pixel != last_pixel) {
        last_pixel = pixel;
        last_luma = PixelLuma(p, channels);
      }
      out_row[x] = last_luma > kFreeLumaAbove ? kCellFree : kCellOccupied;
      if (last_luma == kStartLuma) {
        if (start_pixels == kStartPixelIndex) start = {x, y};
        ++start_pixels;
        start_box.Include({x, y});
      }
    }
  }
  if (start_pixels <= kStartPixelIndex) {
    return Fail(error, path + ": no start square (" + std::to_string(start_pixels) +
                           " pixels of luma 208, at least " + std::to_string(kStartPixelIndex + 1) +
                           " needed)");
  }
  if (start_box.x1 - start_box.x0 >= kStartSquareSide ||
      start_box.y1 - start_box.y0 >= kStartSquareSide) {
    return Fail(error, path + ": several start squares (pixels of luma 208 spread over (" +
                           std::to_string(start_box.x0) + ", " + std::to_string(start_box.y0) +
                           ") to (" + std::to_string(start_box.x1) + ", " +
                           std::to_string(start_box.y1) + "), more than one 16x16 square)");
  }
  const std::string name = std::filesystem::path(path).filename().string();
  std::string message;
  if (!MakeGroundTruth(image.cols, image.rows, std::move(cells), start, name, out, &message)) {
    return Fail(error, path + ": " + message);
  }
  return true;
}

bool SaveDungeonMap(const GroundTruth& truth, const std::string& path, std::string* error) {
  size_t cells = 0;
  if (truth.width <= 0 || truth.height <= 0 || !CheckedMul(truth.width, truth.height, &cells) ||
      truth.cells.size() != cells) {
    return Fail(error, path + ": ground truth '" + truth.name + "' has inconsistent sizes");
  }
  // The loader only finds the same start if the whole square is drawn, and
  // only gives back the same cells if the square covers free cells.
  const int x0 = truth.start.x - kStartDx;
  const int y0 = truth.start.y - kStartDy;
  const Window square{x0, y0, x0 + kStartSquareSide - 1, y0 + kStartSquareSide - 1};
  const Window full = Window::Full(truth.width, truth.height);
  bool square_free = full.Contains({square.x0, square.y0}) && full.Contains({square.x1, square.y1});
  for (int y = square.y0; square_free && y <= square.y1; ++y) {
    for (int x = square.x0; square_free && x <= square.x1; ++x) {
      square_free = truth.at(x, y) == kCellFree;
    }
  }
  if (!square_free) {
    return Fail(error, path + ": the 16x16 start square of start (" +
                           std::to_string(truth.start.x) + ", " + std::to_string(truth.start.y) +
                           ") is not inside free space");
  }

  cv::Mat image(truth.height, truth.width, CV_8UC4);
  for (int y = 0; y < truth.height; ++y) {
    cv::Vec4b* row = image.ptr<cv::Vec4b>(y);
    for (int x = 0; x < truth.width; ++x) {
      row[x] = square.Contains({x, y})       ? kStartBgra
               : truth.at(x, y) == kCellFree ? kFreeBgra
                                             : kWallBgra;
    }
  }
  // Encoded in memory so that the file is PNG whatever its extension, and so
  // that a failed write is reported here rather than by an OpenCV exception.
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", image, png)) return Fail(error, path + ": PNG encoding failed");
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return Fail(error, path + ": cannot open for writing");
  file.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  file.close();
  if (!file) return Fail(error, path + ": write error");
  return true;
}

}  // namespace ariadne::sim
