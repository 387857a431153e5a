// Writing an image as a PNG file, for the tools' pictures and the trainer's
// learning curves.
#ifndef ARIADNE_CLI_PNG_FILE_H_
#define ARIADNE_CLI_PNG_FILE_H_

#include <string>

#include <opencv2/core.hpp>

namespace ariadne::cli {

// Writes `image` as PNG whatever the file name's extension; false with a message on failure.
bool WritePng(const cv::Mat& image, const std::string& path, std::string* error);

}  // namespace ariadne::cli

#endif  // ARIADNE_CLI_PNG_FILE_H_
