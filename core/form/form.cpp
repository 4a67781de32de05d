#include "mmrel/core/form/form.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/improved_bounds.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/form/detail/form_evaluator.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/core/normal/trivariate_normal.hpp"

namespace mmrel {

using form_detail::checkLimitState;
using form_detail::checkOptions;
using form_detail::checkPoint;
using form_detail::evaluateGradient;
using form_detail::FormEvaluator;
using form_detail::indexed;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Armijo backtracking of the improved HL-RF: the step lambda = 2^-k is accepted once the merit function
// falls by at least this fraction of its first-order prediction lambda (grad m . d).
constexpr double kArmijoFraction = 0.5;
constexpr int kMaxStepHalvings = 40;
// The merit weight c must exceed |u| / |grad g| for the HL-RF direction to descend on m (Zhang and Der
// Kiureghian); this factor keeps it safely above.
constexpr double kMeritWeightFactor = 2.0;
// An iterate this far out has left every region of non-negligible probability (Phi(-1000) = 0).
constexpr double kDivergedNorm = 1e3;
// A unit normal given to halfSpaceUnionProbability may be off unit length by this much (rounding).
constexpr double kUnitTolerance = 1e-8;

}  // namespace

Validation FormOptions::validationError() const {
  auto positiveFinite = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (max_iterations < 1)
    return ValidationError{"max_iterations", "must be >= 1", std::to_string(max_iterations)};
  if (!positiveFinite(step_tolerance))
    return ValidationError{"step_tolerance", "must be finite and > 0", formatValue(step_tolerance)};
  if (!positiveFinite(value_tolerance))
    return ValidationError{"value_tolerance", "must be finite and > 0", formatValue(value_tolerance)};
  if (!positiveFinite(difference_step))
    return ValidationError{"difference_step", "must be finite and > 0", formatValue(difference_step)};
  if (!positiveFinite(hessian_step))
    return ValidationError{"hessian_step", "must be finite and > 0", formatValue(hessian_step)};
  if (!positiveFinite(distinct_tolerance))
    return ValidationError{"distinct_tolerance", "must be finite and > 0", formatValue(distinct_tolerance)};
  if (max_design_points < 1)
    return ValidationError{"max_design_points", "must be >= 1", std::to_string(max_design_points)};
  return std::nullopt;
}

namespace {

// HL-RF step from v: the point of the linearized surface g + grad g . (w - v) = 0 closest to the origin,
// minus v.
Eigen::VectorXd hlrfDirection(const Eigen::VectorXd& v, double g_v, const Eigen::VectorXd& grad) {
  return Eigen::VectorXd((grad.dot(v) - g_v) / grad.squaredNorm() * grad - v);
}

// One HL-RF iterate and what the line search learnt about it.
struct Iterate {
  Eigen::VectorXd u;
  double g = 0.0;
  Eigen::VectorXd gradient;  ///< at u, when the line search needed it (else empty)
};

// Armijo line search along the HL-RF direction on the merit m(v) = |v|^2 / 2 + c |g(v)| with
// c > |u| / |grad g|, on which the direction descends: grad m . d <= -|u_perp|^2 - |g| (c - |u| / |grad g|)
// < 0 (Zhang and Der Kiureghian, "Two improved algorithms for reliability analysis", Proc. 6th IFIP
// WG 7.5 Working Conference, 1995). Empty when no step decreases it.
std::optional<Iterate> lineSearch(const FormEvaluator& limit_state, const FormOptions& options,
                                  const Iterate& at, const Eigen::VectorXd& direction, double noise_floor) {
  const Eigen::VectorXd& u = at.u;
  const double g = at.g, gradient_norm = at.gradient.norm(), direction_norm = direction.norm();
  const double weight = kMeritWeightFactor * (u.norm() + direction_norm) / gradient_norm;
  const double gradient_along = at.gradient.dot(direction);
  const double abs_g_slope = g > 0.0 ? gradient_along : g < 0.0 ? -gradient_along : std::fabs(gradient_along);
  const double slope = u.dot(direction) + weight * abs_g_slope;
  double step = 1.0;
  for (int halving = 0; halving <= kMaxStepHalvings; ++halving, step *= 0.5) {
    Iterate trial{u + step * direction, 0.0, {}};
    trial.g = limit_state.value(trial.u);
    if (!std::isfinite(trial.g)) continue;
    if (std::fabs(g) <= noise_floor && std::fabs(trial.g) <= noise_floor) {
      // On the surface to within the value tolerance, the noise of g (times c) can exceed the change
      // of the merit left to detect (|u_perp|^2), either way. The trial is judged by the HL-RF residual
      // instead, which the gradient gives accurately: it must shrink. (It does for a full step at a
      // local minimum with |beta kappa_i| < 1, and for a short enough step wherever 1 + beta kappa_i > 0;
      // it cannot at a maximum of |u|, which is unstable.)
      Eigen::VectorXd trial_gradient = evaluateGradient(limit_state, trial.u, options);
      if (trial_gradient.allFinite() && trial_gradient.norm() > 0.0 &&
          hlrfDirection(trial.u, trial.g, trial_gradient).norm() < direction_norm) {
        trial.gradient = std::move(trial_gradient);
        return trial;
      }
    } else {
      // m(trial) - m(u) as a difference, |u + s d|^2 - |u|^2 = s d . (2 u + s d): near convergence the
      // decrease is far below the rounding of m itself.
      const double merit_change = 0.5 * step * direction.dot(2.0 * u + step * direction) +
                                  weight * (std::fabs(trial.g) - std::fabs(g));
      if (merit_change <= kArmijoFraction * step * slope) return trial;
    }
  }
  return std::nullopt;
}

// beta, alpha, the FORM probability and (converged) SORM of the point the search ended at.
void finishDesignPoint(const FormEvaluator& limit_state, const FormOptions& options, DesignPoint& dp) {
  const double gradient_norm = dp.gradient.norm();
  dp.alpha = gradient_norm > 0.0 ? Eigen::VectorXd(-dp.gradient / gradient_norm)
                                 : Eigen::VectorXd::Zero(limit_state.dimension);
  // At convergence u = beta alpha, and alpha . u carries the sign (negative when the origin fails).
  dp.beta = gradient_norm > 0.0 ? dp.alpha.dot(dp.u) : dp.u.norm();
  dp.pf_form = normalSf(dp.beta);
  if (dp.converged && options.compute_sorm) {
    dp.sorm = sormProbabilities(dp.beta,
                                form_detail::principalCurvaturesOn(limit_state, dp.u, dp.gradient, options));
    // Second-order condition of min |u|^2 / 2 subject to g = 0: the tangential Hessian of the Lagrangian,
    // I + beta K, is positive definite.
    dp.local_minimum = ((1.0 + dp.beta * dp.sorm.curvatures.array()) > 0.0).all();
  } else {
    dp.sorm.breitung = dp.sorm.hohenbichler = dp.sorm.tvedt = kNan;
    dp.sorm.note = dp.converged ? "SORM not requested" : "not converged: no SORM";
  }
}

}  // namespace

static DesignPoint designPointOn(const FormEvaluator& limit_state, const Eigen::VectorXd& start,
                                 const FormOptions& options) {
  checkLimitState(limit_state);
  checkOptions(options);
  checkPoint(limit_state, start, "start");
  const int n = limit_state.dimension;
  const double g_origin = limit_state.value(Eigen::VectorXd::Zero(n));
  const double value_scale = std::isfinite(g_origin) && g_origin != 0.0 ? std::fabs(g_origin) : 1.0;
  const double noise_floor = options.value_tolerance * value_scale;

  DesignPoint dp;
  Iterate at{start, limit_state.value(start), {}};
  Eigen::VectorXd next_gradient;  // the gradient at the accepted trial, when the line search needed it
  for (dp.iterations = 0;; ++dp.iterations) {
    at.gradient = next_gradient.size() == n ? next_gradient : evaluateGradient(limit_state, at.u, options);
    next_gradient.resize(0);
    if (!std::isfinite(at.g) || !at.gradient.allFinite()) {
      dp.note = "limit state or gradient not finite at iteration " + std::to_string(dp.iterations);
      break;
    }
    if (!(at.gradient.norm() > 0.0)) {
      dp.note = "zero gradient at iteration " + std::to_string(dp.iterations);
      break;
    }
    const Eigen::VectorXd direction = hlrfDirection(at.u, at.g, at.gradient);
    if (std::fabs(at.g) <= noise_floor &&
        direction.norm() <= options.step_tolerance * std::max(1.0, at.u.norm())) {
      dp.converged = true;
      break;
    }
    if (dp.iterations == options.max_iterations) {
      dp.note = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
      break;
    }
    std::optional<Iterate> trial = lineSearch(limit_state, options, at, direction, noise_floor);
    if (!trial) {
      dp.note =
          "line search found no decrease of the merit function at iteration " + std::to_string(dp.iterations);
      break;
    }
    at.u = std::move(trial->u);
    at.g = trial->g;
    next_gradient = std::move(trial->gradient);
    if (at.u.norm() > kDivergedNorm) {
      dp.note = "diverged: |u| > " + formatValue(kDivergedNorm);
      break;
    }
  }
  dp.u = at.u;
  dp.g_value = at.g;
  dp.gradient = at.gradient.size() == n ? at.gradient : evaluateGradient(limit_state, at.u, options);
  finishDesignPoint(limit_state, options, dp);
  return dp;
}

HalfSpaceUnion halfSpaceUnionProbability(const Eigen::VectorXd& betas, const Eigen::MatrixXd& alphas) {
  const Eigen::Index k = betas.size();
  if (k == 0) throw InputError("betas: no half-space given");
  if (alphas.cols() != k) {
    throw InputError("alphas: expected " + std::to_string(k) + " columns (one per beta), got " +
                     std::to_string(alphas.cols()));
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    if (!std::isfinite(betas[i])) {
      throw InputError(indexed("betas", i) + ": must be finite, got " + formatValue(betas[i]));
    }
    const double norm = alphas.col(i).norm();
    if (!(std::fabs(norm - 1.0) <= kUnitTolerance)) {
      throw InputError(indexed("alphas", i) + ": must be a unit vector, got norm " + formatValue(norm));
    }
  }
  HalfSpaceUnion result;
  // The alpha_k . u are standard normals with correlations R_kl = alpha_k . alpha_l, and so are the
  // -alpha_k . u of the events {alpha_k . u >= beta_k} = {-alpha_k . u <= -beta_k}.
  result.correlation = (alphas.transpose() * alphas).cwiseMax(-1.0).cwiseMin(1.0);
  result.correlation.diagonal().setOnes();
  result.pair.resize(k, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    result.pair(i, i) = normalSf(betas[i]);
    for (Eigen::Index j = 0; j < i; ++j) {
      // R = -1 (mirror images) gives P(b_i <= x <= -b_j), exactly 0 when b_i + b_j >= 0.
      result.pair(i, j) = result.pair(j, i) =
          bivariateNormalCdf(-betas[i], -betas[j], result.correlation(i, j));
    }
  }
  const Eigen::VectorXd single = result.pair.diagonal();
  const double largest = single.maxCoeff();
  const double sum = single.sum();
  if (k <= 3) {
    // Inclusion-exclusion on the events themselves, not on their complements: every term is of the size
    // of the result, so results of 1e-10 keep their relative accuracy.
    double p = sum;
    for (Eigen::Index i = 0; i < k; ++i) {
      for (Eigen::Index j = 0; j < i; ++j) p -= result.pair(i, j);
    }
    if (k == 3) {
      const Eigen::MatrixXd& r = result.correlation;
      p += trivariateNormalCdf(-betas[0], -betas[1], -betas[2], r(0, 1), r(0, 2), r(1, 2));
    }
    // Rounding may leave p a few ulp outside [max P_k, min(1, sum P_k)], which holds exactly.
    result.probability = result.lower = std::clamp(p, largest, std::min(1.0, sum));
    return result;
  }
  // K > 3: no K-variate normal CDF here; bound the union with the pairwise information.
  ComponentProbabilities components;
  components.pf = single;
  components.pf_pair = result.pair;
  components.nonnegative_correlation = (result.correlation.array() >= 0.0).all();
  result.probability = hunterUpper(components);
  result.lower = std::min(result.probability, ditlevsenBestOrder(components).bounds.lower);
  result.is_upper_bound = true;
  return result;
}

static FormResult formOn(const FormEvaluator& limit_state, const std::vector<Eigen::VectorXd>& starts,
                         const FormOptions& options) {
  checkLimitState(limit_state);
  checkOptions(options);
  if (starts.empty()) throw InputError("starts: at least one start point is needed, got 0");
  for (std::size_t i = 0; i < starts.size(); ++i) {
    checkPoint(limit_state, starts[i], indexed("starts", static_cast<Eigen::Index>(i)));
  }
  FormResult result;
  auto appendNote = [&](const std::string& text) { result.note += (result.note.empty() ? "" : "; ") + text; };
  std::deque<Eigen::VectorXd> queue(starts.begin(), starts.end());
  while (!queue.empty() && static_cast<int>(result.design_points.size()) < options.max_design_points) {
    const Eigen::VectorXd start = queue.front();
    queue.pop_front();
    DesignPoint dp = designPointOn(limit_state, start, options);
    ++result.searches;
    if (!dp.converged) {
      ++result.failed_searches;
      continue;
    }
    const bool duplicate =
        std::any_of(result.design_points.begin(), result.design_points.end(), [&](const DesignPoint& known) {
          const double scale = std::max(std::fabs(known.beta), std::fabs(dp.beta));
          return (known.u - dp.u).norm() <= options.distinct_tolerance * scale;
        });
    if (duplicate) continue;
    queue.push_front(-dp.u);  // search its mirror image next: a second design point often lies opposite
    result.design_points.push_back(std::move(dp));
  }
  if (!queue.empty()) {
    appendNote("stopped at max_design_points = " + std::to_string(options.max_design_points) + " with " +
               std::to_string(queue.size()) + " start(s) left");
  }
  std::stable_sort(result.design_points.begin(), result.design_points.end(),
                   [](const DesignPoint& a, const DesignPoint& b) { return a.beta < b.beta; });
  if (result.design_points.empty()) {
    result.pf_single = result.pf_multi = result.pf_multi_lower = kNan;
    result.sorm_multi_breitung = result.sorm_multi_hohenbichler = result.sorm_multi_tvedt = kNan;
    appendNote("no search converged");
    return result;
  }
  for (std::size_t i = 0; i < result.design_points.size(); ++i) {
    if (result.design_points[i].local_minimum) result.union_points.push_back(static_cast<int>(i));
  }
  if (result.union_points.empty()) {
    // Only saddles or maxima of |u| were found (or their curvatures misjudged): combine them all.
    result.union_points.resize(result.design_points.size());
    std::iota(result.union_points.begin(), result.union_points.end(), 0);
    appendNote("no converged point is a local minimum of |u|; all are combined");
  }
  result.pf_single = result.design_points.front().pf_form;

  const Eigen::Index k = static_cast<Eigen::Index>(result.union_points.size());
  Eigen::VectorXd betas(k);
  Eigen::MatrixXd alphas(limit_state.dimension, k);
  double excess_breitung = 0.0, excess_hohenbichler = 0.0, excess_tvedt = 0.0;  // sum (SORM_k - FORM_k)
  for (Eigen::Index i = 0; i < k; ++i) {
    const DesignPoint& dp = result.design_points[static_cast<std::size_t>(result.union_points[i])];
    betas[i] = dp.beta;
    alphas.col(i) = dp.alpha;
    excess_breitung += dp.sorm.breitung - dp.pf_form;  // NaN propagates where a formula is undefined
    excess_hohenbichler += dp.sorm.hohenbichler - dp.pf_form;
    excess_tvedt += dp.sorm.tvedt - dp.pf_form;
  }
  result.union_detail = halfSpaceUnionProbability(betas, alphas);
  result.pf_multi = result.union_detail.probability;
  result.pf_multi_lower = result.union_detail.lower;
  result.multi_is_upper_bound = result.union_detail.is_upper_bound;
  if (!std::isfinite(result.pf_multi))  // a report must never show null without saying why
    appendNote("the union of the " + std::to_string(k) +
               " design points' half-spaces has no finite probability");
  result.sorm_multi_breitung = result.pf_multi + excess_breitung;
  result.sorm_multi_hohenbichler = result.pf_multi + excess_hohenbichler;
  result.sorm_multi_tvedt = result.pf_multi + excess_tvedt;
  const std::vector<std::string> outside = result.sormOutsideUnitInterval();
  if (!outside.empty()) {
    std::string methods;
    for (const std::string& name : outside) methods += (methods.empty() ? "" : ", ") + name;
    char beta[32];
    std::snprintf(beta, sizeof beta, "%.3g", betas.minCoeff());
    appendNote("multi-point SORM outside [0, 1] (" + methods +
               "): the asymptotic formula does not hold at beta = " + beta +
               " with these curvatures; not a probability");
  }
  return result;
}

std::vector<double> FormResult::importanceFactors() const {
  std::vector<double> factors;
  if (design_points.empty()) return factors;
  for (double a : design_points[0].alpha) factors.push_back(a * a);
  return factors;
}

std::vector<std::string> FormResult::sormOutsideUnitInterval() const {
  std::vector<std::string> names;
  const std::pair<const char*, double> values[] = {{"breitung", sorm_multi_breitung},
                                                   {"hohenbichler", sorm_multi_hohenbichler},
                                                   {"tvedt", sorm_multi_tvedt}};
  for (const auto& [name, value] : values) {
    if (std::isfinite(value) && (value < 0.0 || value > 1.0)) names.emplace_back(name);
  }
  return names;
}

DesignPoint designPoint(const LimitState& limit_state, const Eigen::VectorXd& start,
                        const FormOptions& options) {
  return designPointOn(FormEvaluator(limit_state), start, options);
}

FormResult form(const LimitState& limit_state, const std::vector<Eigen::VectorXd>& starts,
                const FormOptions& options) {
  return formOn(FormEvaluator(limit_state), starts, options);
}

}  // namespace mmrel
