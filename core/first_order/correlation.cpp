#include "mmrel/core/first_order/correlation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <boost/random/sobol.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/joint_exceedance.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

namespace {

// corr(|e_1|, |e_2|) for (e_1, e_2) ~ N(0, cov) by the Sobol rule of derivedCorrelation.
double errorNormCorrelation(const Eigen::Matrix<double, 6, 6>& cov) {
  // Symmetric square root (robust to rank deficiency): cov = S S^T with S = V sqrt(D) V^T.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(cov);
  const Eigen::Matrix<double, 6, 6> root = eig.eigenvectors() *
                                           eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                                           eig.eigenvectors().transpose();

  boost::random::sobol sequence(6);
  double s1 = 0, s2 = 0, s11 = 0, s22 = 0, s12 = 0;
  Eigen::Matrix<double, 6, 1> z;
  for (int n = 0; n < kDerivedCorrelationPoints; ++n) {
    for (int d = 0; d < 6; ++d) {
      const double u = (static_cast<double>(sequence() >> 11) + 0.5) * 0x1.0p-53;  // 64-bit points, in (0, 1)
      z[d] = -normalSfQuantile(u);
    }
    const Eigen::Matrix<double, 6, 1> e = root * z;
    const double x = e.head<3>().norm(), y = e.tail<3>().norm();
    s1 += x;
    s2 += y;
    s11 += x * x;
    s22 += y * y;
    s12 += x * y;
  }
  const double n = kDerivedCorrelationPoints;
  const double var_x = s11 / n - (s1 / n) * (s1 / n), var_y = s22 / n - (s2 / n) * (s2 / n);
  if (!(var_x > 0.0) || !(var_y > 0.0)) return 0.0;  // a deterministic arm is uncorrelated with anything
  return (s12 / n - (s1 / n) * (s2 / n)) / std::sqrt(var_x * var_y);
}

// A fixed order of two errors (by their scaled Jacobians, entry by entry): the quasi-Monte Carlo rule
// is not symmetric in its two blocks, so both orders of a pair are evaluated in this one.
bool inCanonicalOrder(const FirstOrderError& a, const FirstOrderError& b) {
  const auto& x = a.scaled_jacobian;
  const auto& y = b.scaled_jacobian;
  if (x.cols() != y.cols()) return x.cols() < y.cols();
  return !std::lexicographical_compare(y.data(), y.data() + y.size(), x.data(), x.data() + x.size());
}

}  // namespace

double derivedCorrelation(const FirstOrderError& a, const FirstOrderError& b, double coupling) {
  if (!std::isfinite(coupling) || coupling < 0.0 || coupling >= 1.0) {
    throw InputError("correlation.input_coupling: must lie in [0, 1), got " + formatValue(coupling));
  }
  if (coupling == 0.0) return 0.0;  // independent inputs: independent errors
  if (!inCanonicalOrder(a, b)) return derivedCorrelation(b, a, coupling);
  return errorNormCorrelation(jointErrorCovariance({&a, &b}, {0, 1}, coupling));
}

double sameArmCorrelation(const FirstOrderError& a, const FirstOrderError& b) {
  if (!inCanonicalOrder(a, b)) return sameArmCorrelation(b, a);
  return errorNormCorrelation(jointErrorCovariance({&a, &b}, {0, 0}, 0.0));
}

double impliedCorrelation(double beta_i, double beta_j, double pair_pf) {
  if (!std::isfinite(beta_i) || !std::isfinite(beta_j))
    throw InputError("impliedCorrelation: beta must be finite, got " + formatValue(beta_i) + ", " +
                     formatValue(beta_j));
  if (!(pair_pf >= 0.0 && pair_pf <= 1.0))
    throw InputError("impliedCorrelation: pair_pf must lie in [0, 1], got " + formatValue(pair_pf));
  const double h = -beta_i, k = -beta_j;
  if (pair_pf <= bivariateNormalCdf(h, k, -1.0)) return -1.0;
  if (pair_pf >= bivariateNormalCdf(h, k, 1.0)) return 1.0;
  // Phi2 is increasing in rho: bisection to full precision.
  double a = -1.0, b = 1.0;
  for (int it = 0; it < 200 && b - a > 1e-15; ++it) {
    const double mid = 0.5 * (a + b);
    if (bivariateNormalCdf(h, k, mid) < pair_pf) {
      a = mid;
    } else {
      b = mid;
    }
  }
  return 0.5 * (a + b);
}

}  // namespace mmrel
