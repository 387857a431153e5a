#include "trainer/learning_curve.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/png_file.h"

namespace ariadne::trainer {
namespace {

constexpr int kWidth = 900, kPanelHeight = 300, kLeft = 70, kRight = 20, kTop = 40, kGap = 50;
const cv::Scalar kBlack(0, 0, 0), kGrey(215, 215, 215), kBlue(180, 110, 40), kRed(40, 40, 200),
    kGreen(60, 150, 60), kOrange(30, 140, 230);

struct Panel {
  int top;
  double x_max, y_min, y_max;
  cv::Point At(double x, double y) const {
    const double fx = x_max > 0 ? x / x_max : 0.0;
    const double fy = y_max > y_min ? (y - y_min) / (y_max - y_min) : 0.5;
    return {kLeft + int(fx * (kWidth - kLeft - kRight)), top + kPanelHeight - int(fy * kPanelHeight)};
  }
};

void DrawAxes(cv::Mat& image, const Panel& panel, const std::string& label) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (int i = 0; i <= 4; ++i) {
    const double y = panel.y_min + (panel.y_max - panel.y_min) * i / 4.0;
    const cv::Point p = panel.At(0, y);
    cv::line(image, p, {kWidth - kRight, p.y}, kGrey, 1);
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", y);
    cv::putText(image, text, {6, p.y + 4}, font, 0.4, kBlack, 1, cv::LINE_AA);
  }
  for (int i = 0; i <= 5; ++i) {
    const cv::Point p = panel.At(panel.x_max * i / 5.0, panel.y_min);
    char text[32];
    std::snprintf(text, sizeof text, "%.0f", panel.x_max * i / 5.0);
    cv::putText(image, text, {p.x - 10, p.y + 16}, font, 0.4, kBlack, 1, cv::LINE_AA);
  }
  cv::rectangle(image, panel.At(0, panel.y_max), panel.At(panel.x_max, panel.y_min), kBlack, 1);
  cv::putText(image, label, {kLeft, panel.top - 8}, font, 0.5, kBlack, 1, cv::LINE_AA);
}

void DrawSeries(cv::Mat& image, const Panel& panel, const std::vector<cv::Point2d>& points,
                const cv::Scalar& colour, int thickness) {
  for (size_t i = 1; i < points.size(); ++i) {
    cv::line(image, panel.At(points[i - 1].x, points[i - 1].y), panel.At(points[i].x, points[i].y),
             colour, thickness, cv::LINE_AA);
  }
  if (points.size() == 1) cv::circle(image, panel.At(points[0].x, points[0].y), 3, colour, cv::FILLED);
}

// The eval rows of an evolve log: folder -> iteration -> mean length, in the
// order the folders first appear.
bool ReadEvolutionLog(const std::string& log_csv,
                      std::vector<std::pair<std::string, std::map<int, double>>>* folders,
                      std::string* error) {
  std::ifstream in(log_csv);
  if (!in) {
    *error = "cannot read " + log_csv;
    return false;
  }
  std::string line;
  std::getline(in, line);  // The header.
  for (int number = 2; std::getline(in, line); ++number) {
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    if (fields.empty() || fields[0] != "eval") continue;
    char* end_iteration = nullptr;
    char* end_length = nullptr;
    const long iteration =
        fields.size() >= 5 ? std::strtol(fields[1].c_str(), &end_iteration, 10) : -1;
    const double length = fields.size() >= 5 ? std::strtod(fields[4].c_str(), &end_length) : 0.0;
    if (fields.size() < 5 || *end_iteration != '\0' || *end_length != '\0' || iteration < 0 ||
        !std::isfinite(length) || fields[3].empty()) {
      *error = log_csv + " line " + std::to_string(number) +
               ": not an eval row (kind,iteration,hours,folder,length,...)";
      return false;
    }
    auto it = std::find_if(folders->begin(), folders->end(),
                           [&](const auto& f) { return f.first == fields[3]; });
    if (it == folders->end()) it = folders->insert(folders->end(), {fields[3], {}});
    it->second[int(iteration)] = length;
  }
  if (folders->empty()) {
    *error = log_csv + " has no eval rows";
    return false;
  }
  return true;
}

}  // namespace

bool WriteEvolutionCurves(const std::string& log_csv, const std::string& path,
                          const std::string& title, std::string* error) {
  std::vector<std::pair<std::string, std::map<int, double>>> folders;
  if (!ReadEvolutionLog(log_csv, &folders, error)) return false;
  double x_max = 1.0;
  for (const auto& [folder, lengths] : folders)
    x_max = std::max(x_max, double(lengths.rbegin()->first));
  const int height = kTop + int(folders.size()) * (kPanelHeight + kGap) + 20;
  cv::Mat image(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, title, {kLeft, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack, 1, cv::LINE_AA);
  for (size_t f = 0; f < folders.size(); ++f) {
    const auto& [folder, lengths] = folders[f];
    std::vector<cv::Point2d> points;
    double lo = 1e300, hi = -1e300;
    for (const auto& [iteration, length] : lengths) {
      points.push_back({double(iteration), length});
      lo = std::min(lo, length), hi = std::max(hi, length);
    }
    const double margin = std::max(1.0, 0.1 * (hi - lo));
    const Panel panel{kTop + 10 + int(f) * (kPanelHeight + kGap), x_max, lo - margin, hi + margin};
    DrawAxes(image, panel,
             "greedy mean length on " + folder +
                 " (red), the start (green), "
                 "against the iteration");
    const cv::Point start = panel.At(0, points.front().y);
    cv::line(image, start, {kWidth - kRight, start.y}, kGreen, 1, cv::LINE_AA);
    DrawSeries(image, panel, points, kRed, 2);
    for (const cv::Point2d& p : points) cv::circle(image, panel.At(p.x, p.y), 3, kRed, cv::FILLED);
  }
  return cli::WritePng(image, path, error);
}

bool WriteLearningCurves(const std::string& path, const std::string& title,
                         const std::vector<CurveRow>& rows,
                         const std::vector<std::pair<std::string, double>>& reference,
                         std::string* error) {
  std::vector<cv::Point2d> train, smoothed, eval, alpha, entropy;
  double x_max = 1.0;
  for (const CurveRow& r : rows) {
    x_max = std::max(x_max, r.episodes);
    if (r.kind == "train") {
      train.push_back({r.episodes, r.length});
      alpha.push_back({r.episodes, r.alpha});
      entropy.push_back({r.episodes, r.entropy});
    } else if (r.kind == "eval") {
      eval.push_back({r.episodes, r.length});
    }
  }
  // A moving mean over the last 50 training episodes.
  double sum = 0.0;
  for (size_t i = 0; i < train.size(); ++i) {
    sum += train[i].y;
    if (i >= 50) sum -= train[i - 50].y;
    smoothed.push_back({train[i].x, sum / double(std::min<size_t>(i + 1, 50))});
  }
  double lo = 1e300, hi = -1e300;
  for (const auto* series : {&smoothed, &eval}) {
    for (const cv::Point2d& p : *series) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  }
  for (const auto& [name, length] : reference) lo = std::min(lo, length), hi = std::max(hi, length);
  if (lo > hi) lo = 0.0, hi = 1.0;
  const double margin = std::max(1.0, 0.05 * (hi - lo));
  double second_hi = 0.0;
  for (const auto* series : {&alpha, &entropy}) {
    for (const cv::Point2d& p : *series) second_hi = std::max(second_hi, p.y);
  }
  const int height = kTop + 2 * kPanelHeight + kGap + 60;
  cv::Mat image(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, title, {kLeft, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack, 1, cv::LINE_AA);
  const Panel lengths{kTop + 10, x_max, lo - margin, hi + margin};
  DrawAxes(image, lengths,
           "trajectory length: training episodes (mean of 50, blue), greedy on dev maps (red)");
  for (const auto& [name, length] : reference) {
    const cv::Point p = lengths.At(0, length);
    cv::line(image, p, {kWidth - kRight, p.y}, kGreen, 1, cv::LINE_AA);
    cv::putText(image, name, {kWidth - kRight - 120, p.y - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                kGreen, 1, cv::LINE_AA);
  }
  DrawSeries(image, lengths, smoothed, kBlue, 2);
  DrawSeries(image, lengths, eval, kRed, 2);
  const Panel second{kTop + 10 + kPanelHeight + kGap, x_max, 0.0, std::max(1e-3, second_hi * 1.05)};
  DrawAxes(image, second, "temperature alpha (orange) and policy entropy in nats (green)");
  DrawSeries(image, second, alpha, kOrange, 2);
  DrawSeries(image, second, entropy, kGreen, 2);
  cv::putText(image, "episodes", {kWidth / 2 - 30, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              kBlack, 1, cv::LINE_AA);
  return cli::WritePng(image, path, error);
}

}  // namespace ariadne::trainer
