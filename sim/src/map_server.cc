#include "ariadne/sim/map_server.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ariadne/cell_values.h"
#include "map_file.h"

namespace ariadne::sim {
namespace {

// Cells at most this many times finer than the map's pixels.
constexpr int kMaxUpsampling = 16;

bool Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

// The keys of a map_server .yaml this loader reads, with map_server's defaults.
struct MapYaml {
  std::string image;
  double resolution = std::numeric_limits<double>::quiet_NaN();
  int negate = 0;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  std::string mode = "trinary";
  double origin_x = 0.0, origin_y = 0.0;
};

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r");
  std::string out = text.substr(begin, end - begin + 1);
  // A quoted scalar: the quotes are not part of it.
  if (out.size() >= 2 && (out.front() == '"' || out.front() == '\'') && out.back() == out.front()) {
    out = out.substr(1, out.size() - 2);
  }
  return out;
}

bool ParseNumber(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*out);
}

// The flat "key: value" lines of a map_server .yaml; comments from '#'.
bool ParseYaml(const std::string& path, const std::string& text, MapYaml* out, std::string* error) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const size_t colon = line.find(':');
    if (Trim(line).empty()) continue;
    if (colon == std::string::npos) return Fail(error, path + ": not a 'key: value' line");
    const std::string key = Trim(line.substr(0, colon));
    const std::string value = Trim(line.substr(colon + 1));
    double number = 0.0;
    const bool numeric = ParseNumber(value, &number);
    if (key == "image") {
      out->image = value;
    } else if (key == "origin") {
      // [x, y, yaw]: the lower-left pixel's corner in the map frame.
      if (std::sscanf(value.c_str(), "[ %lf , %lf", &out->origin_x, &out->origin_y) != 2 ||
          !std::isfinite(out->origin_x) || !std::isfinite(out->origin_y)) {
        return Fail(error, path + ": origin '" + value + "' is not [x, y, yaw]");
      }
    } else if (key == "mode") {
      out->mode = value;
    } else if (key == "resolution" || key == "occupied_thresh" || key == "free_thresh" ||
               key == "negate") {
      if (!numeric) return Fail(error, path + ": " + key + " '" + value + "' is not a number");
      if (key == "resolution") out->resolution = number;
      if (key == "occupied_thresh") out->occupied_thresh = number;
      if (key == "free_thresh") out->free_thresh = number;
      if (key == "negate") out->negate = number == 0.0 ? 0 : number == 1.0 ? 1 : -1;
    }
  }
  if (out->image.empty()) return Fail(error, path + ": no image");
  if (!(out->resolution > 0.0 && out->resolution <= 100.0)) {
    return Fail(error, path + ": resolution must be in (0, 100] metres a pixel");
  }
  if (out->negate < 0) return Fail(error, path + ": negate must be 0 or 1");
  if (!(out->free_thresh >= 0.0 && out->free_thresh < out->occupied_thresh &&
        out->occupied_thresh <= 1.0)) {
    return Fail(error, path + ": thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  }
  if (out->mode != "trinary" && out->mode != "scale") {
    return Fail(error, path + ": mode '" + out->mode + "' is not trinary or scale");
  }
  return true;
}

// A PGM image (P5 binary or P2 text, maxval 1 to 255) as 8-bit grey; the
// header is read and checked before the pixels are.
bool DecodePgm(const std::string& path, const std::vector<uint8_t>& bytes, cv::Mat* out,
               std::string* error) {
  size_t at = 2;
  // The next header or P2 number, after whitespace and comments.
  auto next = [&](uint64_t* value) {
    while (at < bytes.size()) {
      if (bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n') ++at;
      } else if (std::isspace(bytes[at])) {
        ++at;
      } else {
        break;
      }
    }
    if (at >= bytes.size() || !std::isdigit(bytes[at])) return false;
    *value = 0;
    while (at < bytes.size() && std::isdigit(bytes[at])) {
      *value = *value * 10 + uint64_t(bytes[at++] - '0');
      if (*value > (uint64_t{1} << 32)) return false;
    }
    return true;
  };
  uint64_t width = 0, height = 0, maxval = 0;
  if (!next(&width) || !next(&height) || !next(&maxval)) {
    return Fail(error, path + ": not a readable PGM header");
  }
  if (!internal::CheckMapSize(path, width, height, error)) return false;
  if (maxval < 1 || maxval > 255) return Fail(error, path + ": PGM maxval must be in [1, 255]");
  const bool binary = bytes[1] == '5';
  const size_t pixels = size_t(width * height);
  if (binary && (at >= bytes.size() || bytes.size() - at - 1 < pixels)) {
    return Fail(error, path + ": PGM is truncated");
  }
  // Each P2 value takes a digit and a separator.
  if (!binary && (at >= bytes.size() || (bytes.size() - at) / 2 < pixels)) {
    return Fail(error, path + ": PGM is truncated");
  }
  cv::Mat image(int(height), int(width), CV_8UC1);
  ++at;  // The single whitespace byte after maxval.
  for (size_t i = 0; i < pixels; ++i) {
    uint64_t v = 0;
    if (binary) {
      v = bytes[at + i];
    } else if (!next(&v)) {
      return Fail(error, path + ": PGM is truncated");
    }
    if (v > maxval) return Fail(error, path + ": PGM value above its maxval");
    image.data[i] = uint8_t(v * 255 / maxval);
  }
  *out = image;
  return true;
}

bool DecodeImage(const std::string& path, const std::vector<uint8_t>& bytes, cv::Mat* out,
                 std::string* error) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) {
    return DecodePgm(path, bytes, out, error);
  }
  if (!internal::CheckPngHeader(path, bytes, 0, 0, error)) {
    return Fail(error, path + ": not a readable image (PGM or PNG expected)");
  }
  *out = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  if (out->empty()) return Fail(error, path + ": not a readable image (PGM or PNG expected)");
  return true;
}

enum Pixel : uint8_t { kFreePixel, kUnknownPixel, kOccupiedPixel };

// The pixel range [*begin, *end) that cell `i` of `cell` pixels covers along
// a side of `side` pixels: at least the one pixel it starts in.
void Cover(int i, double cell, int side, int* begin, int* end) {
  *begin = std::min(side - 1, int(std::floor(i * cell + 1e-9)));
  *end = std::clamp(int(std::ceil((i + 1) * cell - 1e-9)), *begin + 1, side);
}

// Free cells outside the largest 4-connected free region become wall; its
// most open cell (chessboard distance to the nearest wall or map edge, the
// first in row order among ties) is written to *start.
void KeepLargestRegion(int width, int height, std::vector<uint8_t>* cells, Point* start) {
  const size_t n = cells->size();
  std::vector<int32_t> region(n, -1);
  std::vector<int> sizes;
  std::deque<size_t> queue;
  for (size_t s = 0; s < n; ++s) {
    if ((*cells)[s] != kCellFree || region[s] >= 0) continue;
    const int label = int(sizes.size());
    sizes.push_back(0);
    region[s] = label;
    queue.push_back(s);
    while (!queue.empty()) {
      const size_t c = queue.front();
      queue.pop_front();
      ++sizes[size_t(label)];
      const int x = int(c % size_t(width)), y = int(c / size_t(width));
      const Point around[4] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
      for (const Point p : around) {
        if (p.x < 0 || p.y < 0 || p.x >= width || p.y >= height) continue;
        const size_t q = size_t(p.y) * size_t(width) + size_t(p.x);
        if ((*cells)[q] == kCellFree && region[q] < 0) {
          region[q] = label;
          queue.push_back(q);
        }
      }
    }
  }
  const int largest = int(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (size_t c = 0; c < n; ++c) {
    if ((*cells)[c] == kCellFree && region[c] != largest) (*cells)[c] = kCellOccupied;
  }
  // Chessboard distance to the nearest wall, by breadth-first search from every wall.
  std::vector<int32_t> distance(n, -1);
  for (size_t c = 0; c < n; ++c) {
    const int x = int(c % size_t(width)), y = int(c / size_t(width));
    const bool edge = x == 0 || y == 0 || x == width - 1 || y == height - 1;
    if ((*cells)[c] != kCellFree || edge) {
      distance[c] = (*cells)[c] != kCellFree ? 0 : 1;
      queue.push_back(c);
    }
  }
  while (!queue.empty()) {
    const size_t c = queue.front();
    queue.pop_front();
    const int x = int(c % size_t(width)), y = int(c / size_t(width));
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int px = x + dx, py = y + dy;
        if (px < 0 || py < 0 || px >= width || py >= height) continue;
        const size_t q = size_t(py) * size_t(width) + size_t(px);
        if (distance[q] >= 0) continue;
        distance[q] = distance[c] + 1;
        queue.push_back(q);
      }
    }
  }
  size_t best = n;
  for (size_t c = 0; c < n; ++c) {
    if ((*cells)[c] == kCellFree && (best == n || distance[c] > distance[best])) best = c;
  }
  *start = {int(best % size_t(width)), int(best / size_t(width))};
}

}  // namespace

bool LoadMapServerMap(const std::string& yaml_path, double cell_size_m, GroundTruth* out,
                      std::string* error) {
  std::vector<uint8_t> yaml_bytes;
  if (!internal::ReadMapFile(yaml_path, &yaml_bytes, error)) return false;
  const std::string yaml_text(yaml_bytes.begin(), yaml_bytes.end());
  MapYaml yaml;
  if (!ParseYaml(yaml_path, yaml_text, &yaml, error)) return false;
  const std::filesystem::path image_path =
      std::filesystem::path(yaml_path).parent_path() / yaml.image;
  std::vector<uint8_t> image_bytes;
  if (!internal::ReadMapFile(image_path.string(), &image_bytes, error)) return false;
  return DecodeMapServerMap(yaml_text, image_bytes, yaml_path, cell_size_m, out, error);
}

bool ReadMapServerFrame(const std::string& yaml_path, MapServerFrame* out, std::string* error) {
  std::vector<uint8_t> yaml_bytes;
  if (!internal::ReadMapFile(yaml_path, &yaml_bytes, error)) return false;
  MapYaml yaml;
  if (!ParseYaml(yaml_path, std::string(yaml_bytes.begin(), yaml_bytes.end()), &yaml, error)) {
    return false;
  }
  *out = {yaml.resolution, yaml.origin_x, yaml.origin_y};
  return true;
}

bool DecodeMapServerMap(const std::string& yaml_text, const std::vector<uint8_t>& image_bytes,
                        const std::string& yaml_path, double cell_size_m, GroundTruth* out,
                        std::string* error) {
  if (!(cell_size_m > 0.0 && cell_size_m <= 100.0)) {
    return Fail(error, yaml_path + ": the cell size must be in (0, 100] metres");
  }
  MapYaml yaml;
  if (!ParseYaml(yaml_path, yaml_text, &yaml, error)) return false;
  const std::string image_path =
      (std::filesystem::path(yaml_path).parent_path() / yaml.image).string();
  cv::Mat image;
  if (!DecodeImage(image_path, image_bytes, &image, error)) return false;

  // map_server's rule, pixel by pixel.
  std::vector<uint8_t> pixels(size_t(image.rows) * size_t(image.cols));
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* row = image.ptr<uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) {
      const double p = yaml.negate ? row[x] / 255.0 : (255 - row[x]) / 255.0;
      pixels[size_t(y) * size_t(image.cols) + size_t(x)] = p > yaml.occupied_thresh ? kOccupiedPixel
                                                           : p < yaml.free_thresh   ? kFreePixel
                                                                                    : kUnknownPixel;
    }
  }

  const double pixels_a_cell = cell_size_m / yaml.resolution;
  // Finer cells than that add nothing the map knows, only memory.
  if (pixels_a_cell < 1.0 / kMaxUpsampling) {
    return Fail(error, yaml_path + ": the cell size must be at least the resolution / " +
                           std::to_string(kMaxUpsampling));
  }
  const double width_cells = std::ceil(image.cols / pixels_a_cell - 1e-9);
  const double height_cells = std::ceil(image.rows / pixels_a_cell - 1e-9);
  if (!(width_cells <= double(internal::kMaxMapSide) &&
        height_cells <= double(internal::kMaxMapSide) &&
        width_cells * height_cells <= double(internal::kMaxMapPixels))) {
    return Fail(error, yaml_path + ": at " + std::to_string(cell_size_m) +
                           " m a cell the map is beyond the largest map (sides up to " +
                           std::to_string(internal::kMaxMapSide) + ", " +
                           std::to_string(internal::kMaxMapPixels) + " cells)");
  }
  const int width = int(width_cells), height = int(height_cells);
  std::vector<int> column_begin(static_cast<size_t>(width)), column_end(static_cast<size_t>(width));
  for (int i = 0; i < width; ++i) {
    Cover(i, pixels_a_cell, image.cols, &column_begin[size_t(i)], &column_end[size_t(i)]);
  }
  std::vector<uint8_t> cells(size_t(width) * size_t(height), kCellOccupied);
  int free_cells = 0;
  for (int j = 0; j < height; ++j) {
    int row_begin = 0, row_end = 0;
    Cover(j, pixels_a_cell, image.rows, &row_begin, &row_end);
    for (int i = 0; i < width; ++i) {
      int free = 0, covered = 0;
      bool occupied = false;
      for (int y = row_begin; y < row_end && !occupied; ++y) {
        const uint8_t* row = pixels.data() + size_t(y) * size_t(image.cols);
        for (int x = column_begin[size_t(i)]; x < column_end[size_t(i)]; ++x) {
          occupied |= row[x] == kOccupiedPixel;
          free += row[x] == kFreePixel;
          ++covered;
        }
      }
      if (!occupied && 2 * free >= covered) {
        cells[size_t(j) * size_t(width) + size_t(i)] = kCellFree;
        ++free_cells;
      }
    }
  }
  if (free_cells == 0) return Fail(error, yaml_path + ": the map has no free cell");
  Point start;
  KeepLargestRegion(width, height, &cells, &start);
  return MakeGroundTruth(width, height, std::move(cells), start,
                         std::filesystem::path(yaml_path).stem().string(), out, error);
}

}  // namespace ariadne::sim
