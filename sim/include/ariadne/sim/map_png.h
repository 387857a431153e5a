// Reads and writes maps in the DungeonMaps PNG encoding
// (../shared/docs/reference-setting.md, "Maps"): walls (127, 127, 127), free (195, 195, 194),
// a 16 x 16 start square (255, 216, 0).
#ifndef ARIADNE_SIM_MAP_PNG_H_
#define ARIADNE_SIM_MAP_PNG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/sim/ground_truth.h"

namespace ariadne::sim {

// Loads `path` exactly as the published loader does: luma = 0.2125 R +
// 0.7154 G + 0.0721 B truncated, > 150 free; the start is the 128th pixel
// (row-major) of the start square. Returns false with a one-line message
// naming `path` and the problem: missing file, not a regular file (a
// directory, a device), a file over 1 GiB, not a PNG, a size other than
// `expected_width` x `expected_height` when those are > 0 (else sides above
// 32767 or more than 2^26 pixels) — the size read from the PNG header before
// anything is decoded —, no start square or several, start not free.
bool LoadDungeonMap(const std::string& path, GroundTruth* out, std::string* error,
                    int expected_width = 640, int expected_height = 480);

// LoadDungeonMap() of a PNG file's `bytes`; `path` names it in messages and
// gives the map its name.
bool DecodeDungeonMap(const std::vector<uint8_t>& bytes, const std::string& path,
                      GroundTruth* out, std::string* error, int expected_width = 640,
                      int expected_height = 480);

// Writes `truth` in the same encoding, the start square drawn so that
// LoadDungeonMap() finds the same start. Returns false with a message on failure.
bool SaveDungeonMap(const GroundTruth& truth, const std::string& path, std::string* error);

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_MAP_PNG_H_
