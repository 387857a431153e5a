// What the map readers (map_png.cc, map_server.cc) check before they decode
// anything: the file itself and an image's size from its header, so that a
// crafted file cannot make a decoder allocate an image of its choosing.
#ifndef ARIADNE_SIM_SRC_MAP_FILE_H_
#define ARIADNE_SIM_SRC_MAP_FILE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace ariadne::sim::internal {

// ObservationConfig's largest map side, and at most 2^26 cells in all.
inline constexpr uint64_t kMaxMapSide = 32767;
inline constexpr uint64_t kMaxMapPixels = uint64_t{1} << 26;
// An image of kMaxMapPixels is far smaller, even stored uncompressed.
inline constexpr uintmax_t kMaxMapFileBytes = uintmax_t{1} << 30;

// The bytes of `path`: false with a message naming it when it is missing, not
// a regular file (a folder, a device), larger than kMaxMapFileBytes or
// unreadable.
bool ReadMapFile(const std::string& path, std::vector<uint8_t>* bytes, std::string* error);

// False with a message naming `path` when a width x height image is beyond
// the largest map (either side 0 or above kMaxMapSide, or more than
// kMaxMapPixels).
bool CheckMapSize(const std::string& path, uint64_t width, uint64_t height, std::string* error);

// The PNG signature and the IHDR chunk's size (bytes 16 to 24 of every PNG):
// exactly expected_width x expected_height when those are > 0, else within
// CheckMapSize().
bool CheckPngHeader(const std::string& path, const std::vector<uint8_t>& bytes, int expected_width,
                    int expected_height, std::string* error);

}  // namespace ariadne::sim::internal

#endif  // ARIADNE_SIM_SRC_MAP_FILE_H_
