// The small fits of the curve analyses (lab/loop_analysis.h): a straight line over a range of
// samples, a least-squares fit on given columns, and the formatting and clamping their messages and
// scores share.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lab/format.h"

namespace bpm2d {

/// "12.3 MPa" (three significant digits) for a stress in Pa.
inline std::string mpa(double pa) { return significant(pa / 1e6, 3) + " MPa"; }

/// `x` clamped to [0, 1]; 0 when it is not finite.
inline double clamp01(double x) { return std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : 0.0; }

/// Least-squares slope and intercept of y on x over [a, b].
struct Line {
  double slope = 0.0, intercept = 0.0;
};
Line fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t a, std::size_t b);

/// Sum of squared residuals of the least-squares fit of y on the given columns; coefficients out.
double lsq(const std::vector<std::vector<double>>& cols, const std::vector<double>& y,
           std::vector<double>* coef);

}  // namespace bpm2d
