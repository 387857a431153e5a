#include "cli/png_file.h"

#include <cstdint>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "model_io/model_writer.h"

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
  return model_io::WriteFileBytes(path, bytes, error);
}

}  // namespace ariadne::cli
