// The learning curves of a run as a PNG: trajectory length (training
// episodes, smoothed, and the greedy evaluation on dev maps) and the
// temperature and policy entropy, against the episode count.
#ifndef ARIADNE_TRAINER_LEARNING_CURVE_H_
#define ARIADNE_TRAINER_LEARNING_CURVE_H_

#include <string>
#include <vector>

namespace ariadne::trainer {

struct CurveRow {
  std::string kind;  // "train", "eval" or "clone".
  double episodes = 0.0;
  double length = 0.0;
  double alpha = 0.0;
  double entropy = 0.0;
};

// Writes the curves of `rows`; `reference` lines (name, length) are drawn
// across the length panel (e.g. a classical planner on the same dev maps).
bool WriteLearningCurves(const std::string& path, const std::string& title,
                         const std::vector<CurveRow>& rows,
                         const std::vector<std::pair<std::string, double>>& reference,
                         std::string* error);

// The evaluations of an ariadne-evolve log (its OUT.csv: kind, iteration,
// hours, folder, length, ...): a panel per evaluation folder, the mean length
// against the iteration, with the first evaluation's as a line. A resumed
// run that logged an iteration twice counts its last row. False with a
// message when the log cannot be read, has a malformed eval row or none.
bool WriteEvolutionCurves(const std::string& log_csv, const std::string& path,
                          const std::string& title, std::string* error);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_LEARNING_CURVE_H_
