#include "mmrel/core/arm_reliability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "mmrel/core/error.hpp"
#include "mmrel/core/normal.hpp"

namespace mmrel {

namespace {

using boost::math::quadrature::gauss_kronrod;

// Relative tolerance and depth of the adaptive Gauss-Kronrod rules. The depth bounds the work: a
// tolerance near the round-off floor would otherwise subdivide to the depth limit (2^depth panels).
constexpr double kQuadratureTol = 1e-12;
constexpr unsigned kMaxDepth = 12;

// P(chi^2_3 > x) = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2): both terms positive, no cancellation.
// x = inf (delta^2 overflows beyond delta ~ 1e154) gives 0, not inf * 0.
double chiSquare3Survival(double x) {
  if (x <= 0.0) return 1.0;
  if (std::isinf(x)) return 0.0;
  return std::erfc(std::sqrt(x / 2.0)) + std::sqrt(2.0 * x / kPi) * std::exp(-x / 2.0);
}

Eigen::Vector3d checkedEigenvalues(const Eigen::Vector3d& eigenvalues) {
  Eigen::Vector3d l;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(eigenvalues[i]) || eigenvalues[i] < -1e-300) {
      throw InputError("error covariance eigenvalue " + std::to_string(i) + " must be finite and >= 0, got " +
                       formatValue(eigenvalues[i]) +
                       (std::isfinite(eigenvalues[i])
                            ? ""
                            : " (the covariance J diag(sigma^2) J' overflows: a sigma or a "
                              "length too large for double precision)"));
    }
    l[i] = std::max(0.0, eigenvalues[i]);
  }
  std::sort(l.data(), l.data() + 3);
  return l;
}

void checkDelta(double delta) {
  if (!std::isfinite(delta) || !(delta > 0.0))
    throw InputError("delta: must be finite and > 0, got " + formatValue(delta));
}

}  // namespace

FirstOrderError firstOrderError(const ArmModel& model, const RandomModel& random, const Eigen::VectorXd& q) {
  random.validate(model.dof());
  ArmData data(model);
  forwardKinematics(model, data, q);
  FirstOrderError e;
  e.jacobian = randomInputJacobian(model, data);
  e.scaled_jacobian = e.jacobian * random.stackedSigma().asDiagonal();
  e.covariance = e.scaled_jacobian * e.scaled_jacobian.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(e.covariance);
  e.eigenvalues = solver.eigenvalues().cwiseMax(0.0);
  return e;
}

double expectedErrorNorm(const Eigen::Vector3d& eigenvalues) {
  const Eigen::Vector3d l = checkedEigenvalues(eigenvalues);
  const double scale = l[2];
  if (scale == 0.0) return 0.0;
  const Eigen::Vector3d r = l / scale;  // integrate in units of the largest eigenvalue
  // With t = s^2: E|e| = sqrt(scale) / sqrt(pi) * int_0^inf (1 - prod (1 + 2 r_i s^2)^-1/2) / s^2 ds.
  auto integrand = [&](double s) {
    if (s == 0.0) return r.sum();
    const double s2 = s * s;
    const double log_prod =
        std::log1p(2.0 * r[0] * s2) + std::log1p(2.0 * r[1] * s2) + std::log1p(2.0 * r[2] * s2);
    return -std::expm1(-0.5 * log_prod) / s2;
  };
  // Split at s = 1: [0, 1] finite, [1, inf) mapped by Gauss-Kronrod's own transformation.
  const double head = gauss_kronrod<double, 61>::integrate(integrand, 0.0, 1.0, kMaxDepth, kQuadratureTol);
  const double tail = gauss_kronrod<double, 61>::integrate(
      integrand, 1.0, std::numeric_limits<double>::infinity(), kMaxDepth, kQuadratureTol);
  return std::sqrt(scale / kPi) * (head + tail);
}

double errorNormExceedance(const Eigen::Vector3d& eigenvalues, double delta) {
  checkDelta(delta);
  const Eigen::Vector3d l = checkedEigenvalues(eigenvalues);
  if (l[2] == 0.0) return 0.0;
  const double d2 = delta * delta;
  // Octant of the unit sphere: u = (sqrt(1-w^2) cos phi, sqrt(1-w^2) sin phi, w), dA = dw dphi, area pi/2.
  // The largest eigenvalue sits on the pole w = 1, where the integrand peaks in the far tail.
  auto inner = [&](double phi) {
    const double c = std::cos(phi), s = std::sin(phi);
    const double equator = l[0] * c * c + l[1] * s * s;
    auto f = [&](double w) {
      const double q = equator * (1.0 - w * w) + l[2] * w * w;
      return q > 0.0 ? chiSquare3Survival(d2 / q) : 0.0;
    };
    // Split near the pole, where the mass concentrates as Pf gets small.
    const double split = 1.0 - std::min(0.5, 4.0 * l[2] / d2);
    return gauss_kronrod<double, 31>::integrate(f, 0.0, split, kMaxDepth, kQuadratureTol) +
           gauss_kronrod<double, 31>::integrate(f, split, 1.0, kMaxDepth, kQuadratureTol);
  };
  const double total = gauss_kronrod<double, 31>::integrate(inner, 0.0, kPi / 2.0, kMaxDepth, kQuadratureTol);
  return std::min(1.0, total * 2.0 / kPi);
}

double errorNormExceedanceCylindrical(const Eigen::Vector3d& eigenvalues, double given_delta) {
  checkDelta(given_delta);
  double delta = given_delta;
  Eigen::Vector3d l = checkedEigenvalues(eigenvalues);
  if (l[2] == 0.0) return 0.0;
  if (!std::isfinite(delta * delta)) {
    // delta^2 overflows (delta > 1.3e154), and d2 - l3 z^2 would be inf - inf: the probability depends
    // on delta^2 / l only, so scale both by a power of two (exact) to delta ~ 1.
    const int e = std::ilogb(delta);
    delta = std::ldexp(delta, -e);
    for (int i = 0; i < 3; ++i) l[i] = std::ldexp(l[i], -2 * e);
    if (l[2] == 0.0) return 0.0;
  }
  const double d2 = delta * delta;
  // P(l1 z1^2 + l2 z2^2 > c) for c > 0.
  auto planar = [&](double c) {
    if (c <= 0.0) return 1.0;
    if (l[1] == 0.0) return 0.0;
    auto f = [&](double psi) {
      const double cs = std::cos(psi), sn = std::sin(psi);
      const double g = l[0] * cs * cs + l[1] * sn * sn;
      return g > 0.0 ? std::exp(-c / (2.0 * g)) : 0.0;
    };
    return 2.0 / kPi * gauss_kronrod<double, 31>::integrate(f, 0.0, kPi / 2.0, kMaxDepth, kQuadratureTol);
  };
  // Condition on z3 (the largest eigenvalue): |z3| > delta / sqrt(l3) fails regardless.
  const double edge = delta / std::sqrt(l[2]);
  auto f = [&](double z) { return normalPdf(z) * planar(d2 - l[2] * z * z); };
  const double inside = gauss_kronrod<double, 31>::integrate(f, 0.0, edge, kMaxDepth, kQuadratureTol);
  return std::min(1.0, 2.0 * normalSf(edge) + 2.0 * inside);
}

ArmReliability analyzeArmReliability(const ArmModel& model, const RandomModel& random,
                                     const Eigen::VectorXd& q, double delta) {
  checkDelta(delta);
  ArmReliability r;
  r.delta = delta;
  r.error = firstOrderError(model, random, q);
  r.mean_error_mm = expectedErrorNorm(r.error.eigenvalues);
  const double second_moment = r.error.eigenvalues.sum();  // E|e|^2 = trace C
  const double variance = std::max(0.0, second_moment - r.mean_error_mm * r.mean_error_mm);

  r.fosm.mu_rho = delta - r.mean_error_mm;
  r.fosm.sigma_rho = std::sqrt(variance);
  if (r.fosm.sigma_rho > 0.0) {
    r.fosm.beta = r.fosm.mu_rho / r.fosm.sigma_rho;  // Eq. 8
    r.fosm.pf = normalCdf(-r.fosm.beta);             // Eq. 9
  } else {
    // No randomness: eps = 0 < delta with certainty.
    r.fosm.beta = std::numeric_limits<double>::infinity();
    r.fosm.pf = 0.0;
  }

  r.linear_exact.mu_rho = r.fosm.mu_rho;
  r.linear_exact.sigma_rho = r.fosm.sigma_rho;
  r.linear_exact.pf = errorNormExceedance(r.error.eigenvalues, delta);
  // Generalized reliability index: beta = -Phi^-1(Pf), +-inf at Pf = 0 or 1.
  if (r.linear_exact.pf <= 0.0) {
    r.linear_exact.beta = std::numeric_limits<double>::infinity();
  } else if (r.linear_exact.pf >= 1.0) {
    r.linear_exact.beta = -std::numeric_limits<double>::infinity();
  } else {
    r.linear_exact.beta = normalSfQuantile(r.linear_exact.pf);
  }
  return r;
}

}  // namespace mmrel
