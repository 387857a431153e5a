#include "map_file.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>

#include "ariadne/checked_size.h"

namespace ariadne::sim::internal {
namespace {

// The PNG bytes read before decoding: the signature, the IHDR chunk's length
// and type, its width and height.
constexpr size_t kPngHeaderBytes = 24;

bool Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

uint32_t Be32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

}  // namespace

bool ReadMapFile(const std::string& path, std::vector<uint8_t>* bytes, std::string* error) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return Fail(error, path + ": no such file");
  if (!std::filesystem::is_regular_file(status)) {
    return Fail(error, path + ": not a regular file");
  }
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return Fail(error, path + ": cannot read the file size");
  if (size > kMaxMapFileBytes) {
    return Fail(error, path + ": " + std::to_string(size) + " bytes, more than the " +
                           std::to_string(kMaxMapFileBytes) + " a map file may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(error, path + ": cannot open for reading");
  bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) return Fail(error, path + ": read error");
  return true;
}

bool CheckMapSize(const std::string& path, uint64_t width, uint64_t height, std::string* error) {
  uint64_t pixels = 0;
  if (width == 0 || height == 0 || width > kMaxMapSide || height > kMaxMapSide ||
      !CheckedMul(width, height, &pixels) || pixels > kMaxMapPixels) {
    return Fail(error, path + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                           ", beyond the largest map (sides up to " + std::to_string(kMaxMapSide) +
                           ", " + std::to_string(kMaxMapPixels) + " pixels)");
  }
  return true;
}

bool CheckPngHeader(const std::string& path, const std::vector<uint8_t>& bytes, int expected_width,
                    int expected_height, std::string* error) {
  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < kPngHeaderBytes ||
      !std::equal(std::begin(kSignature), std::end(kSignature), bytes.begin()) ||
      std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) {
    return Fail(error, path + ": not a readable image (PNG expected)");
  }
  const uint32_t width = Be32(bytes.data() + 16);
  const uint32_t height = Be32(bytes.data() + 20);
  if (expected_width > 0 && expected_height > 0) {
    if (width != uint32_t(expected_width) || height != uint32_t(expected_height)) {
      return Fail(error, path + ": image is " + std::to_string(width) + "x" +
                             std::to_string(height) + ", expected " +
                             std::to_string(expected_width) + "x" +
                             std::to_string(expected_height));
    }
    return true;
  }
  return CheckMapSize(path, width, height, error);
}

}  // namespace ariadne::sim::internal
