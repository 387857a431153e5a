// Brings a robot's nav_msgs/OccupancyGrid (any resolution, size and origin,
// in metres) to the model's setting: cells of the trained scale, so that the
// model's sensor range in cells equals the robot's range in metres, in the
// model's fixed window (map_width x map_height cells), placed once and kept
// there while the known area fits: centred on the grid along an axis the
// whole grid fits, on the known area along one it does not. Written for the ROS
// node, which is to pass every map message through it; it needs no ROS
// itself, so the default build tests it.
//
// Resampling is conservative: a window cell is occupied when any grid cell
// it covers is occupied, free when at least half of them are known free (and
// none occupied), unknown otherwise. Cells outside the grid are unknown.
#ifndef ARIADNE_ROS_MAP_ADAPTER_H_
#define ARIADNE_ROS_MAP_ADAPTER_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"
#include "ariadne/status.h"

namespace ariadne::ros {

// The fields of nav_msgs/OccupancyGrid the adapter reads; `data` holds
// `size` bytes, row-major from the origin corner (-1 unknown, 0..100).
struct OccupancyGridView {
  const int8_t* data = nullptr;
  size_t size = 0;
  int width = 0;
  int height = 0;
  double resolution = 0.0;  // Metres per grid cell.
  double origin_x = 0.0;    // Map-frame position of the corner of cell (0, 0).
  double origin_y = 0.0;
  double origin_yaw = 0.0;  // Radians; only 0 is supported.
};

struct MapAdapterConfig {
  double sensor_range_m = 0.0;  // The robot's sensor range in metres.
  int model_sensor_range = 0;   // The model's, in cells (Model: observation sensor_range).
  int window_width = 0;         // The model's map size in cells (ObservationConfig).
  int window_height = 0;
  int occupied_threshold = 65;  // Grid values at or above it are occupied, in [1, 100].
  // The window's corner sits a whole multiple of this many window cells from
  // the grid's origin, so that a lattice every align_cells window cells lies
  // on the grid's cells 0, align_cells, ... as ariadne-explore lays it on the
  // same map. In [1, window side].
  int align_cells = 1;
};

class MapAdapter {
 public:
  // Checks `config` and takes the window's memory, once.
  Status Init(const MapAdapterConfig& config);
  // Forgets the window's placement (a new exploration).
  void Reset();

  // Resamples `grid` into the window and writes in *changed the window cells
  // whose value changed (empty when none did). The first grid with a known
  // cell places the window. kInvalidArgument for a message that cannot be a
  // map (empty, sizes that disagree, a resolution that is not a positive
  // number, an origin that is not finite or is rotated): nothing changes then.
  // kFailedPrecondition while no cell is known. kOutOfRange when the known
  // area no longer fits the window: the window holds the part that does, and
  // outgrown() stays true until Reset().
  Status Update(const OccupancyGridView& grid, Window* changed);

  bool placed() const { return placed_; }
  bool outgrown() const { return outgrown_; }
  double cell_size() const { return cell_size_; }  // Metres per window cell.
  // The window in the published encoding, valid until the next Update().
  GridView view() const;

  // The window cell holding map-frame point (x, y); false outside the window
  // or before it is placed.
  bool ToCell(double x, double y, Point* cell) const;
  // The map-frame centre of window cell `cell`.
  void ToMetres(Point cell, double* x, double* y) const;

 private:
  MapAdapterConfig config_;
  double cell_size_ = 0.0;
  bool placed_ = false;
  bool outgrown_ = false;
  double window_x_ = 0.0;  // Map-frame corner of window cell (0, 0).
  double window_y_ = 0.0;
  std::vector<uint8_t> cells_;
  // Per window column, the grid columns it covers (Update() scratch) and how
  // many it would cover with no grid edge in the way.
  std::vector<int> col_begin_, col_end_, col_full_;
};

}  // namespace ariadne::ros

#endif  // ARIADNE_ROS_MAP_ADAPTER_H_
