#include "mmrel/core/first_order/arm_reliability.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>
#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/normal/normal.hpp"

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

namespace {

// The chi-square density with 3 degrees of freedom: sqrt(x / (2 pi)) exp(-x / 2).
double chiSquare3Density(double x) {
  if (!(x > 0.0) || std::isinf(x)) return 0.0;
  return std::sqrt(x / (2.0 * kPi)) * std::exp(-x / 2.0);
}

// The average over directions u of the unit sphere of kernel(q, cos phi, sin phi, w), q = u' L u, with
// the eigenvalues l ascending: over an octant, u = (sqrt(1-w^2) cos phi, sqrt(1-w^2) sin phi, w),
// dA = dw dphi, area pi/2. The largest eigenvalue sits on the pole w = 1, where a tail integrand peaks.
template <class Kernel>
double sphereAverage(const Eigen::Vector3d& l, double d2, const Kernel& kernel) {
  auto inner = [&](double phi) {
    const double c = std::cos(phi), s = std::sin(phi);
    const double equator = l[0] * c * c + l[1] * s * s;
    auto f = [&](double w) {
      const double q = equator * (1.0 - w * w) + l[2] * w * w;
      return q > 0.0 ? kernel(q, c, s, w) : 0.0;
    };
    // Split near the pole, where the mass concentrates as Pf gets small.
    const double split = 1.0 - std::min(0.5, 4.0 * l[2] / d2);
    return gauss_kronrod<double, 31>::integrate(f, 0.0, split, kMaxDepth, kQuadratureTol) +
           gauss_kronrod<double, 31>::integrate(f, split, 1.0, kMaxDepth, kQuadratureTol);
  };
  return gauss_kronrod<double, 31>::integrate(inner, 0.0, kPi / 2.0, kMaxDepth, kQuadratureTol) * 2.0 / kPi;
}

}  // namespace

double errorNormExceedance(const Eigen::Vector3d& eigenvalues, double delta) {
  checkDelta(delta);
  const Eigen::Vector3d l = checkedEigenvalues(eigenvalues);
  if (l[2] == 0.0) return 0.0;
  const double d2 = delta * delta;
  // |e|^2 = R^2 u' L u with R^2 ~ chi^2_3 independent of the direction u: P = E_u[Q(d2 / u' L u)].
  const double total =
      sphereAverage(l, d2, [d2](double q, double, double, double) { return chiSquare3Survival(d2 / q); });
  return std::min(1.0, total);
}

Eigen::Vector3d errorNormExceedanceGradient(const Eigen::Vector3d& eigenvalues, double delta) {
  checkDelta(delta);
  checkedEigenvalues(eigenvalues);
  // The eigenvalues ascending, and where each came from.
  std::array<int, 3> order = {0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return eigenvalues[a] < eigenvalues[b]; });
  Eigen::Vector3d l;
  for (int i = 0; i < 3; ++i) l[i] = std::max(0.0, eigenvalues[order[static_cast<std::size_t>(i)]]);
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  if (l[2] == 0.0) return gradient;
  const double d2 = delta * delta;
  // d/dl_i Q(d2 / q) = f(d2 / q) d2 u_i^2 / q^2 (f the chi^2_3 density): positive, so the relative
  // accuracy holds in the tail as for Pf itself.
  for (int i = 0; i < 3; ++i) {
    gradient[order[static_cast<std::size_t>(i)]] =
        sphereAverage(l, d2, [d2, i](double q, double c, double s, double w) {
          const double u2[3] = {(1.0 - w * w) * c * c, (1.0 - w * w) * s * s, w * w};  // u_i^2
          return chiSquare3Density(d2 / q) * d2 * u2[i] / (q * q);
        });
  }
  return gradient;
}

SensitivityInUnits inScenarioUnits(const InputSensitivity& sensitivity, int dof) {
  if (sensitivity.input < 2 * dof) return {sensitivity.sigma, sensitivity.dpf_dsigma, "mm"};
  const double degrees_per_radian = radToDeg(1.0);
  return {sensitivity.sigma * degrees_per_radian, sensitivity.dpf_dsigma / degrees_per_radian, "deg"};
}

std::string randomInputName(int input, int dof) {
  static const char* const kinds[3] = {"a", "d", "clearance"};
  return std::string(kinds[input / dof]) + std::to_string(input % dof + 1);
}

std::vector<InputSensitivity> linearExactSensitivities(const FirstOrderError& error,
                                                       const RandomModel& random, double delta, double pf) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(error.covariance);
  const Eigen::Vector3d dpf_dl = errorNormExceedanceGradient(solver.eigenvalues().cwiseMax(0.0), delta);
  const Eigen::Matrix3d g = solver.eigenvectors() * dpf_dl.asDiagonal() * solver.eigenvectors().transpose();
  const Eigen::VectorXd sigma = random.stackedSigma();
  const int dof = static_cast<int>(sigma.size() / 3);
  std::vector<InputSensitivity> out;
  for (int k = 0; k < sigma.size(); ++k) {
    if (!(sigma[k] > 0.0)) continue;
    InputSensitivity s;
    s.input = k;
    s.name = randomInputName(k, dof);
    s.sigma = sigma[k];
    const Eigen::Vector3d column = error.jacobian.col(k);
    s.dpf_dsigma = 2.0 * sigma[k] * column.dot(g * column);
    s.elasticity = pf > 0.0 ? sigma[k] / pf * s.dpf_dsigma : 0.0;
    out.push_back(s);
  }
  return out;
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
  return reliabilityOfError(firstOrderError(model, random, q), delta);
}

ArmReliability reliabilityOfError(FirstOrderError error, double delta) {
  checkDelta(delta);
  ArmReliability r;
  r.delta = delta;
  r.error = std::move(error);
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
