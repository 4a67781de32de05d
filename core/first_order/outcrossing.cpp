#include "mmrel/core/first_order/outcrossing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/detail/adaptive_kronrod.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

namespace {

constexpr double kSphereTol = 1e-9;  // relative, of each adaptive Gauss-Kronrod level
constexpr double kSphereFloor =
    1e-10;  // absolute, of the integrand scaled to at most 1 (rounding of a zero rate)

// E[max(0, Y)] for Y ~ N(m, s^2).
double positivePartMean(double m, double s) {
  if (!(s > 0.0)) return std::max(0.0, m);
  const double z = m / s;
  return m * normalCdf(z) + s * std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
}

}  // namespace

double ballOutcrossingRate(const Eigen::Matrix3d& c, const Eigen::Matrix3d& k, const Eigen::Matrix3d& v,
                           double delta) {
  if (!(delta > 0.0) || !std::isfinite(delta))
    throw InputError("ballOutcrossingRate: delta must be positive and finite, got " + formatValue(delta));
  if (!c.allFinite() || !k.allFinite() || !v.allFinite())
    throw InputError("ballOutcrossingRate: the covariances must be finite");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (c + c.transpose()));
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (!(l[0] > 1e-12 * l[2]))
    throw InputError("ballOutcrossingRate: the error covariance is not positive definite (eigenvalues " +
                     formatValue(l[0]) + ", " + formatValue(l[2]) + ")");
  // In C's eigenbasis: the conditional mean's matrix K C^-1 and the conditional covariance V - K C^-1 K'.
  const Eigen::Matrix3d& e = eig.eigenvectors();
  const Eigen::Matrix3d kt = e.transpose() * k * e;
  const Eigen::Matrix3d mean = kt * l.cwiseInverse().asDiagonal();
  const Eigen::Matrix3d spread = e.transpose() * v * e - mean * kt.transpose();
  const double d2 = delta * delta;
  const double density = 1.0 / (std::pow(2.0 * std::numbers::pi, 1.5) * std::sqrt(l.prod()));
  // Relative to its largest possible value (the density's peak at the pole times the largest mean of
  // the positive part), so that an absolute tolerance ends the work on a rate that is zero (an error
  // that only turns).
  const double peak = delta * mean.norm() + std::sqrt(std::max(0.0, spread.norm()));
  if (!(peak > 0.0)) return 0.0;
  auto integrand = [&](const Eigen::Vector3d& n) {
    const double q = n[0] * n[0] / l[0] + n[1] * n[1] / l[1] + n[2] * n[2] / l[2];
    const double m = delta * n.dot(mean * n), s = std::sqrt(std::max(0.0, n.dot(spread * n)));
    return std::exp(-0.5 * d2 * (q - 1.0 / l[2])) * positivePartMean(m, s) / peak;
  };
  // n = (r cos phi, r sin phi, w), r = sqrt(1 - w^2), dA = dw dphi; the integrand is even in n, so the
  // upper half sphere counts twice. The azimuth inside keeps the pole's sqrt out of the outer integrand.
  auto ring = [&](double w) {
    const double r = std::sqrt(std::max(0.0, 1.0 - w * w));
    auto f = [&](double phi) { return integrand(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), w)); };
    constexpr double kPi = std::numbers::pi;
    const std::array<double, 5> quarters = {0.0, 0.5 * kPi, kPi, 1.5 * kPi, 2.0 * kPi};
    return detail::adaptiveKronrod<64>(f, quarters, kSphereTol, kSphereFloor);
  };
  // Split near the pole, where the mass concentrates as the rate gets small.
  const std::array<double, 3> span = {0.0, 1.0 - std::min(0.5, 4.0 * l[2] / d2), 1.0};
  return 2.0 * d2 * density * peak * std::exp(-0.5 * d2 / l[2]) *
         detail::adaptiveKronrod<64>(ring, span, kSphereTol, kSphereFloor);
}

double integrateRate(const std::vector<double>& rate, const std::vector<double>& t) {
  double total = 0.0;
  for (std::size_t k = 1; k < rate.size(); ++k) total += 0.5 * (rate[k - 1] + rate[k]) * (t[k] - t[k - 1]);
  return total;
}

Outcrossing pathOutcrossing(const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& s,
                            const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& velocities,
                            const std::vector<double>& t, double delta, double p0,
                            ClearanceInTime clearance) {
  Outcrossing o;
  if (clearance != ClearanceInTime::kFixed) {
    o.reason = std::string("clearances ") + toString(clearance) +
               " in time: the error process is not differentiable and has no outcrossing rate";
    return o;
  }
  for (std::size_t k = 0; k < s.size(); ++k) {
    const Eigen::Matrix3d c = s[k] * s[k].transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
    if (!(eig.eigenvalues()[0] > 1e-12 * eig.eigenvalues()[2])) {
      o.reason = "the error covariance is singular at t = " + formatValue(t[k]) + " s (step " +
                 std::to_string(k) + "): Rice's integral needs a density on the sphere";
      o.rate.clear();
      return o;
    }
    const auto& v = velocities[k];
    o.rate.push_back(v.isZero(0.0) ? 0.0
                                   : ballOutcrossingRate(c, v * s[k].transpose(), v * v.transpose(), delta));
  }
  o.integrated_rate = integrateRate(o.rate, t);
  o.applies = true;
  o.pf = std::min(1.0, p0 + o.integrated_rate);
  return o;
}

}  // namespace mmrel
