// sim/map_server.h: a map_server map as a world. Small maps written here
// show the pixel rule, the resampling, the walls made of unknown and of
// free pockets, the start and the refusals; the real floors of
// ../shared/maps/real/ load at 0.05 m when they are there.
#include "ariadne/sim/map_server.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ariadne/cell_values.h"
#include "tests/test_paths.h"

namespace ariadne::sim {
namespace {

namespace fs = std::filesystem;

fs::path TempDir() {
  const fs::path dir =
      fs::temp_directory_path() / ("ariadne_map_server_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// A 40 x 20 P5 PGM at 0.1 m a pixel: free (254) inside a wall (0) border, an
// unknown (205) block at x in [30, 34), and a free pocket at (35..37, 2..4)
// closed off by wall.
std::vector<uint8_t> Room() {
  std::vector<uint8_t> pixels(40 * 20, 254);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 40; ++x) {
      uint8_t& p = pixels[size_t(y) * 40 + x];
      if (x == 0 || y == 0 || x == 39 || y == 19) p = 0;
      if (x >= 30 && x < 34) p = 205;
      if (x >= 34 && x <= 38 && y >= 1 && y <= 5) p = 0;
      if (x >= 35 && x <= 37 && y >= 2 && y <= 4) p = 254;
    }
  }
  return pixels;
}

std::string WriteMap(const std::string& stem, const std::string& yaml_body,
                     const std::vector<uint8_t>& pixels, int width = 40, int height = 20) {
  const fs::path dir = TempDir();
  std::ofstream(dir / (stem + ".pgm"), std::ios::binary)
      << "P5\n# a comment\n"
      << width << " " << height << "\n255\n"
      << std::string(pixels.begin(), pixels.end());
  std::ofstream(dir / (stem + ".yaml")) << "image: " << stem << ".pgm\n" << yaml_body;
  return (dir / (stem + ".yaml")).string();
}

constexpr char kYaml[] =
    "resolution: 0.1  # metres\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

TEST(MapServerTest, PixelsBecomeCellsOfTheGivenSize) {
  const std::string yaml = WriteMap("room", kYaml, Room());
  GroundTruth truth;
  std::string error;
  ASSERT_TRUE(LoadMapServerMap(yaml, 0.05, &truth, &error)) << error;
  EXPECT_EQ(truth.name, "room");
  ASSERT_EQ(truth.width, 80);
  ASSERT_EQ(truth.height, 40);
  EXPECT_EQ(truth.at(0, 0), kCellOccupied);    // The border.
  EXPECT_EQ(truth.at(10, 10), kCellFree);      // Pixel (5, 5), free.
  EXPECT_EQ(truth.at(61, 20), kCellOccupied);  // Pixel (30, 10), unknown: wall.
  EXPECT_EQ(truth.at(72, 6), kCellOccupied);   // Pixel (36, 3): the closed pocket.
  EXPECT_EQ(truth.at(truth.start.x, truth.start.y), kCellFree);
  // The most open cell of the free room (x in [2, 60), y in [2, 38)): 18
  // cells from the walls above and below, first in row order among the ties.
  EXPECT_EQ(truth.start, (Point{19, 19}));

  // Coarser cells: occupied wins, free needs half of the pixels free.
  GroundTruth coarse;
  ASSERT_TRUE(LoadMapServerMap(yaml, 0.2, &coarse, &error)) << error;
  EXPECT_EQ(coarse.width, 20);
  EXPECT_EQ(coarse.height, 10);
  EXPECT_EQ(coarse.at(0, 5), kCellOccupied);
  EXPECT_EQ(coarse.at(5, 5), kCellFree);
  EXPECT_LT(coarse.free_cells, truth.free_cells);
}

TEST(MapServerTest, TheFrameIsTheYamlsResolutionAndOrigin) {
  const std::string yaml = WriteMap("framed", kYaml, Room());
  MapServerFrame frame;
  std::string error;
  ASSERT_TRUE(ReadMapServerFrame(yaml, &frame, &error)) << error;
  EXPECT_EQ(frame.resolution, 0.1);
  EXPECT_EQ(frame.origin_x, -1.0);
  EXPECT_EQ(frame.origin_y, 2.0);
  const std::string bent = WriteMap("bent", "resolution: 0.1\norigin: [1.0]\n", Room());
  EXPECT_FALSE(ReadMapServerFrame(bent, &frame, &error));
  EXPECT_NE(error.find("origin '[1.0]' is not [x, y, yaw]"), std::string::npos) << error;
}

TEST(MapServerTest, NegateAndThresholdsFollowMapServer) {
  std::vector<uint8_t> pixels = Room();
  for (uint8_t& p : pixels) p = uint8_t(255 - p);
  const std::string yaml = WriteMap("negated", std::string(kYaml) + "negate: 1\n", pixels);
  GroundTruth truth;
  std::string error;
  ASSERT_TRUE(LoadMapServerMap(yaml, 0.1, &truth, &error)) << error;
  EXPECT_EQ(truth.at(5, 5), kCellFree);
  EXPECT_EQ(truth.at(0, 0), kCellOccupied);
}

TEST(MapServerTest, RefusesWhatIsWrongByName) {
  const std::vector<uint8_t> room = Room();
  const struct {
    std::string yaml;
    std::string message;
  } cases[] = {
      {"resolution: 0\n", "resolution must be in (0, 100]"},
      {"resolution: x\n", "resolution 'x' is not a number"},
      {"resolution: 0.1\nfree_thresh: 0.7\n",
       "thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1"},
      {"resolution: 0.1\nnegate: 2\n", "negate must be 0 or 1"},
      {"resolution: 0.1\nmode: raw\n", "mode 'raw' is not trinary or scale"},
      {"resolution: 0.1\nnot a key value line\n", "not a 'key: value' line"},
  };
  for (const auto& c : cases) {
    const std::string yaml = WriteMap("bad", c.yaml, room);
    GroundTruth truth;
    std::string error;
    EXPECT_FALSE(LoadMapServerMap(yaml, 0.05, &truth, &error)) << c.yaml;
    EXPECT_NE(error.find(c.message), std::string::npos) << error;
  }
  GroundTruth truth;
  std::string error;
  EXPECT_FALSE(LoadMapServerMap((TempDir() / "absent.yaml").string(), 0.05, &truth, &error));
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;
  const std::string yaml = WriteMap("room", kYaml, room);
  EXPECT_FALSE(LoadMapServerMap(yaml, 0.0, &truth, &error));
  EXPECT_NE(error.find("cell size must be in (0, 100]"), std::string::npos) << error;
  EXPECT_FALSE(LoadMapServerMap(yaml, 0.001, &truth, &error));
  EXPECT_NE(error.find("cell size must be at least the resolution / 16"), std::string::npos)
      << error;
  // A header that claims more pixels than the file holds, or than a map may have.
  std::ofstream(TempDir() / "short.pgm", std::ios::binary) << "P5 40 20 255\n"
                                                           << "abc";
  std::ofstream(TempDir() / "short.yaml") << "image: short.pgm\nresolution: 0.1\n";
  EXPECT_FALSE(LoadMapServerMap((TempDir() / "short.yaml").string(), 0.05, &truth, &error));
  EXPECT_NE(error.find("PGM is truncated"), std::string::npos) << error;
  std::ofstream(TempDir() / "huge.pgm", std::ios::binary) << "P5 100000 100000 255\n";
  std::ofstream(TempDir() / "huge.yaml") << "image: huge.pgm\nresolution: 0.1\n";
  EXPECT_FALSE(LoadMapServerMap((TempDir() / "huge.yaml").string(), 0.05, &truth, &error));
  EXPECT_NE(error.find("beyond the largest map"), std::string::npos) << error;
  // All wall.
  const std::string walls = WriteMap("walls", kYaml, std::vector<uint8_t>(40 * 20, 0));
  EXPECT_FALSE(LoadMapServerMap(walls, 0.05, &truth, &error));
  EXPECT_NE(error.find("no free cell"), std::string::npos) << error;
}

// The six real floors (../shared/maps/real/README.md) at 0.05 m, a 4 m lidar.
TEST(MapServerTest, TheRealFloorsLoadAtFiveCentimetres) {
  const fs::path dir = testing::SharedDir() / "maps" / "real";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real floors at " << dir;
  int floors = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    GroundTruth truth;
    std::string error;
    ASSERT_TRUE(LoadMapServerMap(entry.path().string(), 0.05, &truth, &error)) << error;
    EXPECT_GT(truth.free_cells, 20000);
    EXPECT_EQ(truth.at(truth.start.x, truth.start.y), kCellFree);
    ++floors;
  }
  EXPECT_EQ(floors, 6);
}

}  // namespace
}  // namespace ariadne::sim
