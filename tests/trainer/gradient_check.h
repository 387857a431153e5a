// Central finite differences for the trainer's gradient tests, in double.
#ifndef ARIADNE_TESTS_TRAINER_GRADIENT_CHECK_H_
#define ARIADNE_TESTS_TRAINER_GRADIENT_CHECK_H_

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace ariadne::trainer::testing {

inline std::vector<double> RandomVector(size_t n, std::mt19937_64& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

// max |analytic - numeric| / max |numeric| over the entries of `x`, where
// numeric is the central difference of `loss` with step h: the error relative
// to the gradient's own scale, so that small gradients are held to account
// too. 1 when the numeric gradient is zero everywhere (nothing was checked).
inline double WorstGradientError(std::vector<double>& x, const std::vector<double>& analytic,
                                 const std::function<double()>& loss, double h = 1e-6) {
  double worst = 0.0, scale = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + h;
    const double up = loss();
    x[i] = keep - h;
    const double down = loss();
    x[i] = keep;
    const double numeric = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(analytic[i] - numeric));
    scale = std::max(scale, std::abs(numeric));
  }
  return scale > 0.0 ? worst / scale : 1.0;
}

}  // namespace ariadne::trainer::testing

#endif  // ARIADNE_TESTS_TRAINER_GRADIENT_CHECK_H_
