#include "lab/least_squares.h"

#include <Eigen/Dense>

namespace bpm2d {

Line fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t a, std::size_t b) {
  const double n = static_cast<double>(b - a + 1);
  double sx = 0, sy = 0;
  for (std::size_t i = a; i <= b; ++i) sx += x[i], sy += y[i];
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = a; i <= b; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  Line l;
  l.slope = sxx > 0 ? sxy / sxx : 0.0;
  l.intercept = my - l.slope * mx;
  return l;
}

double lsq(const std::vector<std::vector<double>>& cols, const std::vector<double>& y,
           std::vector<double>* coef) {
  const Eigen::Index n = static_cast<Eigen::Index>(y.size());
  const Eigen::Index m = static_cast<Eigen::Index>(cols.size());
  Eigen::MatrixXd A(n, m);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    b(i) = y[i];
    for (Eigen::Index j = 0; j < m; ++j) A(i, j) = cols[j][i];
  }
  Eigen::VectorXd c = Eigen::VectorXd::Zero(m);
  if (m > 0) c = A.colPivHouseholderQr().solve(b);
  if (coef) coef->assign(c.data(), c.data() + m);
  return m > 0 ? (A * c - b).squaredNorm() : b.squaredNorm();
}

}  // namespace bpm2d
