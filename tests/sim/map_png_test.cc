#include "ariadne/sim/map_png.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ariadne/cell_values.h"
#include "ariadne/geometry.h"
#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/map_generator.h"
#include "tests/test_paths.h"

namespace ariadne::sim {
namespace {

namespace fs = std::filesystem;
using ariadne::testing::SharedDir;

// The colours of the DungeonMaps encoding, in OpenCV's BGR order.
const cv::Scalar kWall(127, 127, 127, 255);
const cv::Scalar kFree(194, 195, 195, 255);
const cv::Scalar kStart(0, 216, 255, 255);

std::string TempPath(const std::string& name) {
  return (fs::path(::testing::TempDir()) / ("map_png_test_" + name)).string();
}

// A 640 x 480 image in the map colours: a free room with the start square at
// top-left (x0, y0) and `start_side` pixels a side (16 in the real maps).
cv::Mat SyntheticMap(int channels, int x0, int y0, int start_side) {
  cv::Mat image(480, 640, CV_8UC(channels), kWall);
  image(cv::Rect(64, 64, 320, 240)).setTo(kFree);
  if (start_side > 0) image(cv::Rect(x0, y0, start_side, start_side)).setTo(kStart);
  return image;
}

std::string WriteImage(const cv::Mat& image, const std::string& name) {
  const std::string path = TempPath(name);
  EXPECT_TRUE(cv::imwrite(path, image)) << path;
  return path;
}

TEST(MakeGroundTruthTest, CountsFreeCells) {
  std::vector<uint8_t> cells(12, kCellOccupied);
  cells[5] = cells[6] = cells[9] = kCellFree;
  GroundTruth t;
  std::string error;
  ASSERT_TRUE(MakeGroundTruth(4, 3, cells, {1, 1}, "tiny", &t, &error)) << error;
  EXPECT_EQ(t.width, 4);
  EXPECT_EQ(t.height, 3);
  EXPECT_EQ(t.free_cells, 3);
  EXPECT_EQ(t.start, (Point{1, 1}));
  EXPECT_EQ(t.name, "tiny");
  EXPECT_EQ(t.at(2, 1), kCellFree);
  EXPECT_EQ(t.cells, cells);
}

TEST(MakeGroundTruthTest, RejectsInconsistentInput) {
  std::vector<uint8_t> cells(12, kCellOccupied);
  cells[5] = kCellFree;
  struct Case {
    const char* what;
    int width;
    int height;
    std::vector<uint8_t> cells;
    Point start;
    const char* message;
  };
  std::vector<uint8_t> unknown = cells;
  unknown[3] = kCellUnknown;
  const Case cases[] = {
      {"zero width", 0, 3, {}, {0, 0}, "not positive"},
      {"short cells", 4, 3, std::vector<uint8_t>(11, kCellFree), {1, 1}, "11 cells"},
      {"unknown cell", 4, 3, unknown, {1, 1}, "neither free nor occupied"},
      {"start left of map", 4, 3, cells, {-1, 1}, "outside the map"},
      {"start below map", 4, 3, cells, {1, 3}, "outside the map"},
      {"start on a wall", 4, 3, cells, {0, 0}, "not in free space"},
  };
  for (const Case& c : cases) {
    GroundTruth t;
    std::string error;
    EXPECT_FALSE(MakeGroundTruth(c.width, c.height, c.cells, c.start, "m", &t, &error)) << c.what;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.what << ": " << error;
  }
}

TEST(MapPngTest, RoundTripKeepsCellsAndStart) {
  for (MapLevel level : {MapLevel::kEasy, MapLevel::kMedium, MapLevel::kComplex}) {
    const GroundTruth saved = GenerateDungeonMap({640, 480, level, 11});
    const std::string path = TempPath(std::string(MapLevelName(level)) + "_11.png");
    std::string error;
    ASSERT_TRUE(SaveDungeonMap(saved, path, &error)) << error;
    GroundTruth loaded;
    ASSERT_TRUE(LoadDungeonMap(path, &loaded, &error)) << error;
    EXPECT_EQ(loaded.width, saved.width);
    EXPECT_EQ(loaded.height, saved.height);
    EXPECT_EQ(loaded.cells, saved.cells) << saved.name;
    EXPECT_EQ(loaded.start, saved.start) << saved.name;
    EXPECT_EQ(loaded.free_cells, saved.free_cells);
    EXPECT_EQ(loaded.name, fs::path(path).filename().string());
  }
}

TEST(MapPngTest, SavesTheThreeColoursAsRgba) {
  const GroundTruth saved = GenerateDungeonMap({640, 480, MapLevel::kMedium, 4});
  const std::string path = TempPath("colours.png");
  std::string error;
  ASSERT_TRUE(SaveDungeonMap(saved, path, &error)) << error;
  const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.type(), CV_8UC4);
  int start_pixels = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec4b p = image.at<cv::Vec4b>(y, x);
      if (p == cv::Vec4b(0, 216, 255, 255)) {
        ++start_pixels;
      } else if (saved.at(x, y) == kCellFree) {
        ASSERT_EQ(p, cv::Vec4b(194, 195, 195, 255)) << x << ", " << y;
      } else {
        ASSERT_EQ(p, cv::Vec4b(127, 127, 127, 255)) << x << ", " << y;
      }
    }
  }
  EXPECT_EQ(start_pixels, 256);
}

TEST(MapPngTest, SaveRejectsStartSquareOutsideFreeSpace) {
  GroundTruth t = GenerateDungeonMap({640, 480, MapLevel::kEasy, 1});
  std::string error;
  t.start = {3, 3};  // The square would leave the map.
  EXPECT_FALSE(SaveDungeonMap(t, TempPath("bad_start.png"), &error));
  EXPECT_NE(error.find("start square"), std::string::npos) << error;
}

TEST(MapPngTest, SaveReportsUnwritablePath) {
  const GroundTruth t = GenerateDungeonMap({640, 480, MapLevel::kEasy, 1});
  std::string error;
  const std::string path = TempPath("no_such_dir/map.png");
  EXPECT_FALSE(SaveDungeonMap(t, path, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
}

TEST(MapPngTest, LoadsThreeAndOneChannelImages) {
  // Start square at (100, 80): the start is (100 + 15, 80 + 7).
  const cv::Mat bgra = SyntheticMap(4, 100, 80, 16);
  cv::Mat bgr;
  cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
  // A grey image's value is its luma: 194 free, 208 start, 127 wall.
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(127));
  grey(cv::Rect(64, 64, 320, 240)).setTo(cv::Scalar(194));
  grey(cv::Rect(100, 80, 16, 16)).setTo(cv::Scalar(208));
  for (const auto& [image, name] :
       {std::pair{bgra, "bgra.png"}, std::pair{bgr, "bgr.png"}, std::pair{grey, "grey.png"}}) {
    GroundTruth t;
    std::string error;
    ASSERT_TRUE(LoadDungeonMap(WriteImage(image, name), &t, &error)) << name << ": " << error;
    EXPECT_EQ(t.start, (Point{115, 87})) << name;
    EXPECT_EQ(t.free_cells, 320 * 240) << name;
    EXPECT_EQ(t.at(64, 64), kCellFree) << name;
    EXPECT_EQ(t.at(63, 64), kCellOccupied) << name;
  }
}

TEST(MapPngTest, TransparentPixelsAreCompositedOverWhite) {
  // As skimage's rgba2rgb does: a transparent wall pixel becomes white, so free.
  cv::Mat image = SyntheticMap(4, 100, 80, 16);
  image.at<cv::Vec4b>(10, 10) = cv::Vec4b(127, 127, 127, 0);
  GroundTruth t;
  std::string error;
  ASSERT_TRUE(LoadDungeonMap(WriteImage(image, "alpha.png"), &t, &error)) << error;
  EXPECT_EQ(t.at(10, 10), kCellFree);
  EXPECT_EQ(t.at(11, 10), kCellOccupied);
}

TEST(MapPngTest, RejectsMissingFile) {
  GroundTruth t;
  std::string error;
  const std::string path = TempPath("does_not_exist.png");
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;
}

TEST(MapPngTest, RejectsNonImageFile) {
  const std::string path = TempPath("not_a_png.png");
  std::ofstream(path) << "this is not an image\n";
  GroundTruth t;
  std::string error;
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
  EXPECT_NE(error.find("not a readable image"), std::string::npos) << error;
}

TEST(MapPngTest, RejectsEmptyFile) {
  const std::string path = TempPath("empty.png");
  std::ofstream{path};
  GroundTruth t;
  std::string error;
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
  EXPECT_NE(error.find("not a readable image"), std::string::npos) << error;
}

TEST(MapPngTest, RejectsWrongSizeUnlessAnySizeIsAllowed) {
  const GroundTruth small = GenerateDungeonMap({320, 240, MapLevel::kMedium, 2});
  const std::string path = TempPath("small.png");
  std::string error;
  ASSERT_TRUE(SaveDungeonMap(small, path, &error)) << error;
  GroundTruth t;
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
  EXPECT_NE(error.find("320x240, expected 640x480"), std::string::npos) << error;
  ASSERT_TRUE(LoadDungeonMap(path, &t, &error, 0, 0)) << error;
  EXPECT_EQ(t.cells, small.cells);
  EXPECT_EQ(t.start, small.start);
}

TEST(MapPngTest, RejectsImageWithoutStartSquare) {
  for (int side : {0, 11}) {  // None, or 121 pixels: fewer than the 128 the loader needs.
    GroundTruth t;
    std::string error;
    const std::string name = "no_start_" + std::to_string(side) + ".png";
    EXPECT_FALSE(LoadDungeonMap(WriteImage(SyntheticMap(4, 100, 80, side), name), &t, &error));
    EXPECT_NE(error.find("no start square"), std::string::npos) << error;
  }
}

TEST(MapPngTest, RejectsSeveralStartSquares) {
  cv::Mat image = SyntheticMap(4, 100, 80, 16);
  image(cv::Rect(200, 150, 16, 16)).setTo(kStart);
  GroundTruth t;
  std::string error;
  EXPECT_FALSE(LoadDungeonMap(WriteImage(image, "two_starts.png"), &t, &error));
  EXPECT_NE(error.find("several start squares"), std::string::npos) << error;
  EXPECT_NE(error.find("(100, 80) to (215, 165)"), std::string::npos) << error;
  // One square, even at the edge of the room, is fine.
  ASSERT_TRUE(LoadDungeonMap(WriteImage(SyntheticMap(4, 64, 64, 16), "one_start.png"), &t, &error))
      << error;
  EXPECT_EQ(t.start, (Point{64 + 15, 64 + 7}));
}

TEST(MapPngTest, RejectsDirectoryAndDevice) {
  const std::string folder = TempPath("folder.png");
  fs::create_directories(folder);
  for (const std::string& path : {folder, std::string("/dev/zero")}) {
    GroundTruth t;
    std::string error;
    EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
    EXPECT_EQ(error, path + ": not a regular file");
  }
}

// The 24 bytes every PNG starts with: signature, IHDR length and type, width, height.
std::string PngHeader(uint32_t width, uint32_t height) {
  std::string h("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  for (const uint32_t v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) h.push_back(char(v >> shift));
  }
  return h + std::string("\x08\x06\0\0\0", 5);  // 8-bit RGBA; no CRC, no data.
}

TEST(MapPngTest, ChecksTheHeaderSizeBeforeDecoding) {
  const std::string path = TempPath("huge_header.png");
  std::ofstream(path, std::ios::binary) << PngHeader(100000, 100000);
  GroundTruth t;
  std::string error;
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
  EXPECT_EQ(error, path + ": image is 100000x100000, expected 640x480");
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error, 0, 0));
  EXPECT_EQ(error, path + ": image is 100000x100000, beyond the largest map (sides up to 32767, "
                          "67108864 pixels)");
  std::ofstream(path, std::ios::binary) << PngHeader(20000, 20000);  // Sides fine, area not.
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error, 0, 0));
  EXPECT_NE(error.find("beyond the largest map"), std::string::npos) << error;
  std::ofstream(path, std::ios::binary) << PngHeader(0, 480);
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error, 0, 0));
  EXPECT_NE(error.find("image is 0x480, beyond the largest map"), std::string::npos) << error;
  // The header of a good size passes; the missing data then fails the decode.
  std::ofstream(path, std::ios::binary) << PngHeader(640, 480);
  EXPECT_FALSE(LoadDungeonMap(path, &t, &error));
  EXPECT_EQ(error, path + ": not a readable image (PNG expected)");
}

TEST(MapPngTest, RejectsSixteenBitImage) {
  cv::Mat image;
  SyntheticMap(3, 100, 80, 16).convertTo(image, CV_16UC3, 257.0);
  GroundTruth t;
  std::string error;
  EXPECT_FALSE(LoadDungeonMap(WriteImage(image, "deep.png"), &t, &error));
  EXPECT_NE(error.find("16-bit"), std::string::npos) << error;
}

// The published loader's start and free-cell count, recorded in the reference
// traces, for every traced map of ../shared/maps/dungeon-dev.
TEST(MapPngTest, MatchesPublishedLoaderOnRealMaps) {
  const fs::path shared = SharedDir();
  const fs::path traces = ariadne::testing::ReferenceDir();
  if (!fs::is_directory(traces) || !fs::is_directory(shared / "maps")) {
    GTEST_SKIP() << "shared folder with maps and reference traces not found at '" << shared.string()
                 << "' (set ARIADNE_SHARED_DIR)";
  }
  int checked = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(traces)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("trace_", 0) != 0 || entry.path().extension() != ".json") continue;
    SCOPED_TRACE(file);
    std::ifstream in(entry.path());
    const nlohmann::json trace = nlohmann::json::parse(in);
    const fs::path map = shared / "maps" / "dungeon-dev" / trace.at("map").get<std::string>();
    GroundTruth t;
    std::string error;
    ASSERT_TRUE(LoadDungeonMap(map.string(), &t, &error)) << error;
    EXPECT_EQ(t.start.x, trace.at("start").at(0).get<int>());
    EXPECT_EQ(t.start.y, trace.at("start").at(1).get<int>());
    EXPECT_EQ(t.free_cells, trace.at("ground_truth_free_cells").get<int>());
    ++checked;
  }
  EXPECT_GE(checked, 1) << "no trace_*.json in " << traces.string();
}

// Every shipped map, training maps included, has exactly one start square.
TEST(MapPngTest, LoadsEveryShippedMap) {
  const fs::path maps = SharedDir() / "maps";
  if (!fs::is_directory(maps / "dungeon-dev")) {
    GTEST_SKIP() << maps.string() << " not found (set ARIADNE_SHARED_DIR)";
  }
  int loaded = 0;
  for (const char* set : {"dungeon-dev", "dungeon-train"}) {
    if (!fs::is_directory(maps / set)) continue;
    for (const fs::directory_entry& entry : fs::directory_iterator(maps / set)) {
      if (entry.path().extension() != ".png") continue;
      GroundTruth t;
      std::string error;
      EXPECT_TRUE(LoadDungeonMap(entry.path().string(), &t, &error)) << error;
      ++loaded;
    }
  }
  EXPECT_GE(loaded, 100);
}

TEST(MapPngTest, LoadsImg10007) {
  const fs::path map = SharedDir() / "maps" / "dungeon-dev" / "img_10007.png";
  if (!fs::is_regular_file(map)) {
    GTEST_SKIP() << map.string() << " not found (set ARIADNE_SHARED_DIR)";
  }
  GroundTruth t;
  std::string error;
  ASSERT_TRUE(LoadDungeonMap(map.string(), &t, &error)) << error;
  EXPECT_EQ(t.start, (Point{175, 375}));
  EXPECT_EQ(t.free_cells, 57600);
  EXPECT_EQ(t.name, "img_10007.png");
}

}  // namespace
}  // namespace ariadne::sim
