// SORM: the principal curvatures at a design point and the three second-order formulas.
#include "mmrel/core/form/sorm.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/form/detail/form_evaluator.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

using form_detail::evaluateGradient;
using form_detail::FormEvaluator;
using form_detail::indexed;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Below this beta the direct forms phi(b) / Phi(-b) and b Phi(-b) - phi(b) lose at most two digits.
constexpr double kContinuedFractionFrom = 4.0;

// Hessian of g at u by central differences: of the gradient when the limit state has one (error
// O(h^2) + O(eps / h)), else of the values (O(h^2) + O(eps |g| / h^2)). Symmetrized.
Eigen::MatrixXd hessian(const FormEvaluator& limit_state, const Eigen::VectorXd& u,
                        const FormOptions& options) {
  const Eigen::Index n = u.size();
  const double h = options.hessian_step;
  Eigen::MatrixXd hess(n, n);
  Eigen::VectorXd shifted = u;
  if (limit_state.hasGradient()) {
    for (Eigen::Index i = 0; i < n; ++i) {
      shifted[i] = u[i] + h;
      const Eigen::VectorXd up = evaluateGradient(limit_state, shifted, options);
      shifted[i] = u[i] - h;
      const Eigen::VectorXd down = evaluateGradient(limit_state, shifted, options);
      shifted[i] = u[i];
      hess.col(i) = (up - down) / (2.0 * h);
    }
    return 0.5 * (hess + hess.transpose());
  }
  const double center = limit_state.value(u);
  auto at = [&](Eigen::Index i, double si, Eigen::Index j, double sj) {
    shifted[i] += si * h;
    shifted[j] += sj * h;
    const double v = limit_state.value(shifted);
    shifted[i] = u[i];
    shifted[j] = u[j];
    return v;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    shifted[i] = u[i] + h;
    const double up = limit_state.value(shifted);
    shifted[i] = u[i] - h;
    const double down = limit_state.value(shifted);
    shifted[i] = u[i];
    hess(i, i) = (up - 2.0 * center + down) / (h * h);
    for (Eigen::Index j = 0; j < i; ++j) {
      hess(i, j) = hess(j, i) =
          (at(i, 1, j, 1) - at(i, 1, j, -1) - at(i, -1, j, 1) + at(i, -1, j, -1)) / (4.0 * h * h);
    }
  }
  return hess;
}

// Laplace's continued fraction of Mills' ratio, Phi(-b) / phi(b) = 1 / (b + c) with
// c = 1 / (b + 2 / (b + 3 / (b + ...))), evaluated backwards; returns c. For b >= 4 its 200 terms are
// converged to rounding.
double millsContinuedFractionTail(double b) {
  double tail = 0.0;
  for (int k = 200; k >= 2; --k) tail = k / (b + tail);
  return 1.0 / (b + tail);
}

// psi = phi(b) / Phi(-b) of Hohenbichler-Rackwitz; b + c does not underflow for large b.
double inverseMillsRatio(double b) {
  if (b >= kContinuedFractionFrom) return b + millsContinuedFractionTail(b);
  return normalPdf(b) / normalSf(b);
}

// b Phi(-b) - phi(b) (< 0) of Tvedt's second and third terms. Directly it cancels for large b (it tends
// to -phi(b) / b^2); with Mills' ratio 1 / (b + c) it is exactly -Phi(-b) c, without cancellation.
double tvedtFactor(double b) {
  if (b >= kContinuedFractionFrom) return -normalSf(b) * millsContinuedFractionTail(b);
  return b * normalSf(b) - normalPdf(b);
}

std::string curvatureText(Eigen::Index i, double kappa) {
  return "kappa[" + std::to_string(i) + "] = " + formatValue(kappa);
}

}  // namespace

Eigen::VectorXd form_detail::principalCurvaturesOn(const FormEvaluator& limit_state, const Eigen::VectorXd& u,
                                                   const Eigen::VectorXd& gradient,
                                                   const FormOptions& options) {
  form_detail::checkLimitState(limit_state);
  form_detail::checkOptions(options);
  form_detail::checkPoint(limit_state, u, "u");
  form_detail::checkPoint(limit_state, gradient, "gradient");
  const Eigen::Index n = u.size();
  const double gradient_norm = gradient.norm();
  if (!(gradient_norm > 0.0)) throw InputError("gradient: must be non-zero at a design point, got norm 0");
  if (n == 1) return Eigen::VectorXd();
  // Columns 1..n-1 of the Householder Q of the normal are an orthonormal basis of the tangent plane.
  const Eigen::MatrixXd normal = gradient / gradient_norm;
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(normal).householderQ();
  const Eigen::MatrixXd tangent = q.rightCols(n - 1);
  // g / |grad g| = beta - u_n + 0.5 t^T (Q^T H Q / |grad g|) t + ... is Breitung's paraboloid, so the
  // curvatures are the eigenvalues of the tangential Hessian over |grad g| (+1/r at the near point of a
  // ball-shaped failure domain of radius r).
  Eigen::MatrixXd tangential =
      tangent.transpose() * hessian(limit_state, u, options) * tangent / gradient_norm;
  tangential = 0.5 * (tangential + tangential.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(tangential, Eigen::EigenvaluesOnly).eigenvalues();
}

SormResult sormProbabilities(double beta, const Eigen::VectorXd& curvatures) {
  if (!std::isfinite(beta)) throw InputError("beta: must be finite, got " + formatValue(beta));
  for (Eigen::Index i = 0; i < curvatures.size(); ++i) {
    if (!std::isfinite(curvatures[i])) {
      throw InputError(indexed("curvatures", i) + ": must be finite, got " + formatValue(curvatures[i]));
    }
  }
  SormResult r;
  r.curvatures = curvatures;
  const double pf_form = normalSf(beta);
  auto addNote = [&](const std::string& text) { r.note += (r.note.empty() ? "" : "; ") + text; };

  // Breitung, "Asymptotic approximations for multinormal integrals", J. Eng. Mech. 110(3), 1984:
  // Pf = Phi(-beta) prod (1 + beta kappa_i)^-1/2, as a sum of logarithms (finite for many kappa).
  double log_breitung = 0.0;  // sum log(1 + beta kappa_i)
  bool breitung_defined = true;
  for (Eigen::Index i = 0; i < curvatures.size() && breitung_defined; ++i) {
    const double factor = 1.0 + beta * curvatures[i];
    if (!(factor > 0.0)) {
      addNote("Breitung and Tvedt undefined: 1 + beta kappa = " + formatValue(factor) + " <= 0 for " +
              curvatureText(i, curvatures[i]) + " (not a local minimum of |u| on the limit surface)");
      breitung_defined = false;
    } else {
      log_breitung += std::log1p(beta * curvatures[i]);
    }
  }
  r.breitung = breitung_defined ? pf_form * std::exp(-0.5 * log_breitung) : kNan;

  // Hohenbichler and Rackwitz, "Improvement of second-order reliability estimates by importance
  // sampling", J. Eng. Mech. 114(12), 1988: Breitung's beta replaced by psi = phi(beta) / Phi(-beta).
  const double psi = inverseMillsRatio(beta);
  double log_hohenbichler = 0.0;
  bool hohenbichler_defined = true;
  for (Eigen::Index i = 0; i < curvatures.size() && hohenbichler_defined; ++i) {
    const double factor = 1.0 + psi * curvatures[i];
    if (!(factor > 0.0)) {
      addNote("Hohenbichler-Rackwitz undefined: 1 + psi kappa = " + formatValue(factor) + " <= 0 for " +
              curvatureText(i, curvatures[i]) + ", psi = " + formatValue(psi));
      hohenbichler_defined = false;
    } else {
      log_hohenbichler += std::log1p(psi * curvatures[i]);
    }
  }
  r.hohenbichler = hohenbichler_defined ? pf_form * std::exp(-0.5 * log_hohenbichler) : kNan;

  // Tvedt's three-term formula (L. Tvedt, "Two second-order approximations to the failure probability",
  // Veritas report RDIV/20-004-83, Det norske Veritas, 1983; also in Tvedt, "Distribution of quadratic
  // forms in normal space - application to structural reliability", J. Eng. Mech. 116(6), 1990):
  //   A1 = Phi(-b) prod (1 + b k_i)^-1/2                                        (Breitung)
  //   A2 = [b Phi(-b) - phi(b)] [prod (1 + b k_i)^-1/2 - prod (1 + (b + 1) k_i)^-1/2]
  //   A3 = (b + 1) [b Phi(-b) - phi(b)] [prod (1 + b k_i)^-1/2 - Re prod (1 + (b + i) k_i)^-1/2]
  //   Pf = A1 + A2 + A3,
  // i the imaginary unit and principal square roots (Re(1 + (b + i) k) = 1 + b k > 0). The brackets
  // cancel for small curvatures, so they are taken relative to p1 = prod (1 + b k_i)^-1/2, with
  // w_i = k_i / (1 + b k_i):
  //   p2 / p1 = prod (1 + w_i)^-1/2 = exp(x2),           x2 = -1/2 sum log1p(w_i),
  //   p3 / p1 = prod (1 + i w_i)^-1/2 = exp(x3 + i y3),  x3 = -1/4 sum log1p(w_i^2), y3 = -1/2 sum atan(w_i),
  //   p1 - p2 = -p1 expm1(x2),
  //   p1 - Re p3 = -p1 Re expm1(x3 + i y3) = -p1 (expm1(x3) - 2 e^x3 sin^2(y3 / 2)).
  bool tvedt_defined = breitung_defined;
  double x2 = 0.0, x3 = 0.0, y3 = 0.0;
  for (Eigen::Index i = 0; i < curvatures.size() && tvedt_defined; ++i) {
    const double w = curvatures[i] / (1.0 + beta * curvatures[i]);
    if (!(1.0 + w > 0.0)) {  // 1 + (b + 1) k <= 0: A2's real square root does not exist
      addNote("Tvedt undefined: 1 + (beta + 1) kappa = " + formatValue(1.0 + (beta + 1.0) * curvatures[i]) +
              " <= 0 for " + curvatureText(i, curvatures[i]));
      tvedt_defined = false;
    } else {
      x2 += -0.5 * std::log1p(w);
      x3 += -0.25 * std::log1p(w * w);
      y3 += -0.5 * std::atan(w);
    }
  }
  if (tvedt_defined) {
    const double p1 = std::exp(-0.5 * log_breitung);
    const double t = tvedtFactor(beta);
    const double p1_minus_p2 = -p1 * std::expm1(x2);
    const double half_sin = std::sin(0.5 * y3);
    const double p1_minus_re_p3 = -p1 * (std::expm1(x3) - 2.0 * std::exp(x3) * half_sin * half_sin);
    r.tvedt = pf_form * p1 + t * p1_minus_p2 + (beta + 1.0) * t * p1_minus_re_p3;
  } else {
    r.tvedt = kNan;
  }
  r.valid = breitung_defined && hohenbichler_defined && tvedt_defined;
  return r;
}

Eigen::VectorXd principalCurvatures(const LimitState& limit_state, const Eigen::VectorXd& u,
                                    const Eigen::VectorXd& gradient, const FormOptions& options) {
  return form_detail::principalCurvaturesOn(FormEvaluator(limit_state), u, gradient, options);
}

}  // namespace mmrel
