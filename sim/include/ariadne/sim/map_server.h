// A robot's own map as the world of an episode: a ROS map_server map (a
// .yaml naming a .pgm or .png image, its resolution in metres a pixel and its
// thresholds) brought to cells of a size the caller gives. A lidar of R m
// spans the model's 80 cells at R / 80 m a cell (R = 4 m: 0.05 m).
//
// Pixels follow map_server's rule: occupancy p = (255 - value) / 255 (value /
// 255 with negate 1); occupied above occupied_thresh, free below
// free_thresh, unknown between. Resampling to the cell size is conservative,
// as the ROS node's map adapter is: a cell is occupied when any pixel it
// covers is, free when at least half of them are free. Unknown cells become wall,
// and so does every free cell outside the largest 4-connected free region,
// whose most open cell (farthest from any wall, the first in row order among
// ties) is the start. Rows keep the image's order (row 0 at the top).
#ifndef ARIADNE_SIM_MAP_SERVER_H_
#define ARIADNE_SIM_MAP_SERVER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/sim/ground_truth.h"

namespace ariadne::sim {

// Loads the map of `yaml_path` at cells of `cell_size_m` metres (finite, in
// (0, 100], at least the resolution / 16). False with a one-line message naming the file and what
// is wrong: a missing or unreadable file, a key out of range (resolution, thresholds, negate, mode
// raw), an image beyond the largest map, no free cell. The map's name is the .yaml's stem.
bool LoadMapServerMap(const std::string& yaml_path, double cell_size_m, GroundTruth* out,
                      std::string* error);

// Where a map_server map lies: its resolution (metres a pixel) and origin (the
// map frame's metres of the image's lower-left corner; (0, 0) when the .yaml
// has none), for a caller that places the grid in a frame as a robot would.
struct MapServerFrame {
  double resolution = 0.0;
  double origin_x = 0.0;
  double origin_y = 0.0;
};
// False with LoadMapServerMap()'s messages for the .yaml, and for an origin
// that is not [x, y, yaw].
bool ReadMapServerFrame(const std::string& yaml_path, MapServerFrame* out, std::string* error);

// LoadMapServerMap() of a .yaml's text and its image's bytes in memory (the
// yaml's image key must be there, and is not read); `yaml_path` names the
// map in messages and gives its name.
bool DecodeMapServerMap(const std::string& yaml_text, const std::vector<uint8_t>& image,
                        const std::string& yaml_path, double cell_size_m, GroundTruth* out,
                        std::string* error);

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_MAP_SERVER_H_
