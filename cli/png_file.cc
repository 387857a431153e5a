#include "cli/png_file.h"

#include <cstdint>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace ariadne::cli {

bool WritePng(const cv::Mat& image, const std::string& path, std::string* error) {
  std::vector<uint8_t> bytes;
  try {
    if (!cv::imencode(".png", image, bytes)) {
      *error = "cannot encode a PNG for " + path;
      return false;
    }
  } catch (const cv::Exception& e) {
    *error = "cannot encode a PNG for " + path + ": " + e.what();
    return false;
  }
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace ariadne::cli
