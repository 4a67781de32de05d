#include "mmrel/core/first_order/detail/laplace_inversion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "mmrel/core/base/detail/parallel.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"

namespace mmrel::detail {
namespace {

using Complex = std::complex<double>;
using Profile = std::vector<std::pair<double, double>>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kBulk = 1e-3;  // above this probability every block goes to the distribution side
constexpr double kImplied =
    10.0;  // dropping a block changes the probability by less: its constraint is implied
constexpr double kCancellation = 1e4;    // the integrand's value on the contour over the saddle's, at most
constexpr double kConditioning = 1e-10;  // the covariance's eigenvalue ratio, at least
constexpr int kMaxPeriods = 64;
constexpr int kMaxDistributionPeriods = 8;
constexpr int kTiltSteps = 6;      // survival real parts tried: the saddle's, scaled down to 10 % of it
constexpr int kProfileSteps = 24;  // Chernoff bounds: tilts between the contour and the singularity

double logDet(const Eigen::LLT<Eigen::MatrixXd>& llt) {
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

Eigen::MatrixXd subCovariance(const Eigen::MatrixXd& covariance, const std::vector<int>& keep) {
  const auto n = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd sub(3 * n, 3 * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      sub.block<3, 3>(3 * i, 3 * j) = covariance.block<3, 3>(3 * keep[static_cast<std::size_t>(i)],
                                                             3 * keep[static_cast<std::size_t>(j)]);
  return sub;
}

// The bound log(e^{c_b T} P(thresholds a + T e_b) / P) <= min over the profile of (g - t T): Chernoff at
// the tilts c + t e_b.
double plusAliasBound(const Profile& profile, double period) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [t, g] : profile) best = std::min(best, g - t * period);
  return best;
}

}  // namespace

OrthantProblem::OrthantProblem(const Eigen::MatrixXd& covariance, double threshold,
                               std::vector<bool> distribution_side)
    : k_(static_cast<int>(covariance.rows() / 3)),
      a_(threshold),
      distribution_(std::move(distribution_side)),
      covariance_(covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  precision_ = llt.solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
  precision_ = 0.5 * (precision_ + precision_.transpose()).eval();
  log_det_precision_ = -logDet(llt);
}

OrthantProblem OrthantProblem::withoutBlock(int b) const {
  std::vector<int> keep;
  std::vector<bool> sides;
  for (int d = 0; d < k_; ++d)
    if (d != b) {
      keep.push_back(d);
      sides.push_back(distribution_[static_cast<std::size_t>(d)]);
    }
  return OrthantProblem(subCovariance(covariance_, keep), a_, sides);
}

// log of the integrand at real s = c: log M(c) - c.a - sum_b log|c_b|, M(c) = det(I - 2 Sigma C)^(-1/2);
// its gradient and Hessian in c. False where c is off its sides or M(c) diverges.
bool OrthantProblem::logIntegrand(const Vector& c, double& value, Vector* gradient,
                                  Eigen::MatrixXd* hessian) const {
  for (int b = 0; b < k_; ++b)
    if (!(sign(b) * c[b] > 0.0)) return false;
  Eigen::MatrixXd h = precision_;
  for (int b = 0; b < k_; ++b) h.diagonal().segment(3 * b, 3).array() -= 2.0 * c[b];
  const Eigen::LLT<Eigen::MatrixXd> llt(h);
  if (llt.info() != Eigen::Success) return false;
  value = -0.5 * (logDet(llt) - log_det_precision_);
  for (int b = 0; b < k_; ++b) value -= c[b] * a_ + std::log(std::abs(c[b]));
  if (gradient != nullptr || hessian != nullptr) {
    const Eigen::MatrixXd w = llt.solve(Eigen::MatrixXd::Identity(h.rows(), h.cols()));
    if (gradient != nullptr) {
      gradient->resize(k_);
      for (int b = 0; b < k_; ++b) (*gradient)[b] = w.block<3, 3>(3 * b, 3 * b).trace() - a_ - 1.0 / c[b];
    }
    if (hessian != nullptr) {
      hessian->resize(k_, k_);
      for (int b = 0; b < k_; ++b)
        for (int d = 0; d < k_; ++d)
          (*hessian)(b, d) =
              2.0 * w.block<3, 3>(3 * b, 3 * d).squaredNorm() + (b == d ? 1.0 / (c[b] * c[b]) : 0.0);
    }
  }
  return std::isfinite(value);
}

double OrthantProblem::logMgf(const Vector& c) const {
  double value = 0.0;
  if (!logIntegrand(c, value, nullptr, nullptr)) return std::numeric_limits<double>::infinity();
  for (int b = 0; b < k_; ++b) value += c[b] * a_ + std::log(std::abs(c[b]));
  return value;
}

// Damped Newton on the convex log integrand; the estimate is the saddle-point (Gaussian) approximation of
// the inversion integral.
std::optional<std::pair<OrthantProblem::Vector, double>> OrthantProblem::saddle() const {
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(precision_, Eigen::EigenvaluesOnly).eigenvalues()[0];
  Vector c(k_);
  for (int b = 0; b < k_; ++b)
    c[b] = distribution_[static_cast<std::size_t>(b)] ? -1.0 / a_ : 0.25 * smallest;
  double value = 0.0;
  Vector gradient;
  Eigen::MatrixXd hessian;
  if (!logIntegrand(c, value, &gradient, &hessian)) return std::nullopt;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const Vector step = -hessian.ldlt().solve(gradient);
    Vector next = c;
    double next_value = 0.0, t = 1.0;
    bool descended = false;
    for (int halving = 0; halving < 60 && !descended; ++halving, t *= 0.5) {
      next = c + t * step;
      descended = logIntegrand(next, next_value, nullptr, nullptr) &&
                  next_value <= value + 1e-4 * t * gradient.dot(step);
    }
    if (!descended) break;
    c = next;
    logIntegrand(c, value, &gradient, &hessian);
    if ((gradient.array() * c.array()).abs().maxCoeff() < 1e-10) break;
  }
  const double log_estimate = value - 0.5 * k_ * std::log(2.0 * kPi) - 0.5 * std::log(hessian.determinant());
  if (!std::isfinite(log_estimate)) return std::nullopt;
  return std::pair{c, log_estimate};
}

// (t, log bound) for tilts c + t e_b from t = 0 toward the singularity of M along e_b.
Profile OrthantProblem::chernoffProfile(const Vector& c, int b, double log_probability) const {
  auto feasible = [&](double t) {
    Vector x = c;
    x[b] += t;
    return std::isfinite(logMgf(x));
  };
  double low = 0.0, high = 1e-6 / covariance_.diagonal().maxCoeff();
  for (int doubling = 0; doubling < 200 && feasible(high); ++doubling) high *= 2.0;
  for (int halving = 0; halving < 50; ++halving) {
    const double middle = 0.5 * (low + high);
    (feasible(middle) ? low : high) = middle;
  }
  Profile profile;
  for (int i = 0; i < kProfileSteps; ++i) {
    const double t = low * i / kProfileSteps;
    Vector x = c;
    x[b] += t;
    profile.emplace_back(t, logMgf(x) - x.sum() * a_ - log_probability);
  }
  return profile;
}

// The cheapest contour: distribution blocks share a period l and take the real part that keeps their
// +1 alias small; survival blocks try real parts from the saddle's down to 10 % of it, each with the
// shortest period whose -1 alias (the block's constraint dropped) and +1 alias (Chernoff) are small.
std::optional<OrthantProblem::Contour> OrthantProblem::contourWithin(const Vector& saddle_point,
                                                                     double log_probability, double log_alias,
                                                                     const Vector& log_dropped) const {
  double saddle_value = 0.0;
  logIntegrand(saddle_point, saddle_value, nullptr, nullptr);
  std::vector<int> survival;
  for (int b = 0; b < k_; ++b)
    if (!distribution_[static_cast<std::size_t>(b)]) survival.push_back(b);
  const int distribution_blocks = k_ - static_cast<int>(survival.size());
  int combinations = 1;
  for (std::size_t i = 0; i < survival.size(); ++i) combinations *= kTiltSteps;
  std::optional<Contour> best;
  double best_cost = 0.0;
  for (int shared = 1; shared <= (distribution_blocks > 0 ? kMaxDistributionPeriods : 1); ++shared) {
    if (best && best_cost <= std::pow(shared, distribution_blocks)) break;  // no longer period is cheaper
    Vector base = saddle_point;
    for (int b = 0; b < k_; ++b)
      if (distribution_[static_cast<std::size_t>(b)])
        base[b] = -std::max(std::abs(saddle_point[b]),
                            (log_dropped[b] - log_probability + log_alias) / (2.0 * shared * a_));
    for (int combination = 0; combination < combinations; ++combination) {
      Contour candidate{base, std::vector<int>(static_cast<std::size_t>(k_), shared)};
      int rest = combination;
      for (int b : survival) {
        candidate.real_parts[b] = saddle_point[b] * (1.0 - 0.9 * (rest % kTiltSteps) / (kTiltSteps - 1.0));
        rest /= kTiltSteps;
      }
      double value = 0.0;
      if (!logIntegrand(candidate.real_parts, value, nullptr, nullptr) ||
          value - saddle_value > std::log(kCancellation))
        continue;
      double cost = std::pow(shared, distribution_blocks);
      for (int b : survival) {
        const Profile profile = chernoffProfile(candidate.real_parts, b, log_probability);
        const double minimum =
            (log_dropped[b] - log_probability + log_alias) / (2.0 * candidate.real_parts[b] * a_);
        int l = static_cast<int>(std::clamp(std::ceil(minimum), 1.0, kMaxPeriods + 1.0));
        while (l <= kMaxPeriods && plusAliasBound(profile, 2.0 * l * a_) > -log_alias) ++l;
        if (l > kMaxPeriods) {
          cost = std::numeric_limits<double>::infinity();
          break;
        }
        candidate.periods[static_cast<std::size_t>(b)] = l;
        cost *= l;
      }
      if (std::isfinite(cost) && (!best || cost < best_cost)) {
        best = candidate;
        best_cost = cost;
      }
    }
  }
  return best;
}

std::optional<OrthantProblem::Contour> OrthantProblem::contour(const InversionLevel& level,
                                                               double log_target) const {
  const auto point = saddle();
  if (!point) return std::nullopt;
  const double log_alias = -std::log(level.alias) + std::max(0.0, point->second - log_target);
  Vector log_dropped = Vector::Zero(k_);
  if (k_ > 1)
    for (int b = 0; b < k_; ++b) {
      const auto dropped = withoutBlock(b).saddle();
      if (!dropped) return std::nullopt;
      log_dropped[b] = std::min(dropped->second, 0.0);
    }
  return contourWithin(point->first, point->second, log_alias, log_dropped);
}

std::size_t OrthantProblem::evaluations(const Contour& contour, const InversionLevel& level) {
  std::size_t count = 1;
  const auto per_class = static_cast<std::size_t>(level.terms + level.average + 1);
  for (std::size_t d = 0; d < contour.periods.size(); ++d)
    count *= 1 + (d == 0 ? 1 : 2) * static_cast<std::size_t>(contour.periods[d]) * per_class;
  return count;
}

struct OrthantProblem::Sum {
  const Contour& contour;
  const InversionLevel& level;
  std::vector<double> binomial;  // C(average, q) / 2^average
};

// One node of dimension d: block d's diagonal shifted by -2 i omega, its three pivots eliminated (the
// lower triangle holds the matrix), then the inner dimensions, or the integrand at the last.
std::complex<double> OrthantProblem::node(int d, double omega, const ComplexMatrix& schur,
                                          std::complex<double> log_factor, const Sum& sum) const {
  const Complex s(sum.contour.real_parts[d], omega);
  ComplexMatrix m = schur;
  for (int i = 0; i < 3; ++i) m(i, i) -= Complex(0.0, 2.0 * omega);
  log_factor -= s * a_ + std::log(sign(d) * s);
  const auto n = m.rows();
  for (Eigen::Index j = 0; j < 3; ++j) {
    const Complex pivot = m(j, j);  // Re > 0: the principal root is the continuous one
    log_factor -= 0.5 * std::log(pivot);
    for (Eigen::Index r = j + 1; r < n; ++r) {
      const Complex multiplier = m(r, j) / pivot;
      for (Eigen::Index q = j + 1; q <= r; ++q) m(r, q) -= multiplier * m(q, j);
    }
  }
  if (d + 1 == k_) return std::exp(log_factor);
  return sumFrom(d + 1, m.bottomRightCorner(n - 3, n - 3), log_factor, sum);
}

// Dimension d's trapezoid sum, h / 2 pi times: the centre node, then each side in l residue classes of
// alternating terms, each Euler-summed. Dimension 0 uses conjugate symmetry (its real part is taken), and
// its nodes (each a whole inner sum) run in parallel into slots combined in order: the same bits on any
// thread count.
std::complex<double> OrthantProblem::sumFrom(int d, const ComplexMatrix& schur,
                                             std::complex<double> log_factor, const Sum& sum) const {
  const int l = sum.contour.periods[static_cast<std::size_t>(d)];
  const double step = kPi / (l * a_);
  const int terms = sum.level.terms, per_class = sum.level.terms + sum.level.average + 1;
  const int sides = d == 0 ? 1 : 2;
  auto omegaOf = [&](int index) {  // index 0: the centre; then side, residue class, term
    if (index == 0) return 0.0;
    const int i = index - 1, m = i % per_class, j = (i / per_class) % l + 1;
    return (i / (per_class * l) == 0 ? 1.0 : -1.0) * (j + l * m) * step;
  };
  const int nodes = 1 + sides * l * per_class;
  std::vector<Complex> parallel_values;
  if (d == 0) {
    parallel_values.resize(static_cast<std::size_t>(nodes));
    detail::parallelFor(nodes, [&](int index) {
      parallel_values[static_cast<std::size_t>(index)] = node(d, omegaOf(index), schur, log_factor, sum);
    });
  }
  auto value = [&](int index) {
    return d == 0 ? parallel_values[static_cast<std::size_t>(index)]
                  : node(d, omegaOf(index), schur, log_factor, sum);
  };
  Complex total = value(0);
  const double weight = d == 0 ? 2.0 : 1.0;
  for (int index = 1; index < nodes; index += per_class) {  // one Euler sum per side and residue class
    Complex partial = 0.0, averaged = 0.0;
    for (int m = 0; m < per_class; ++m) {
      partial += value(index + m);
      if (m >= terms) averaged += sum.binomial[static_cast<std::size_t>(m - terms)] * partial;
    }
    total += weight * averaged;
  }
  return total * (step / (2.0 * kPi));
}

double OrthantProblem::integrate(const Contour& contour, const InversionLevel& level) const {
  Sum sum{contour, level, std::vector<double>(static_cast<std::size_t>(level.average + 1))};
  sum.binomial[0] = std::ldexp(1.0, -level.average);
  for (int q = 1; q <= level.average; ++q)
    sum.binomial[static_cast<std::size_t>(q)] =
        sum.binomial[static_cast<std::size_t>(q - 1)] * (level.average - q + 1) / q;
  Eigen::MatrixXd h = precision_;
  for (int b = 0; b < k_; ++b) h.diagonal().segment(3 * b, 3).array() -= 2.0 * contour.real_parts[b];
  const ComplexMatrix start = h.cast<Complex>();
  return sumFrom(0, start, Complex(0.5 * log_det_precision_, 0.0), sum).real();
}

std::optional<JointSurvivalInversion> JointSurvivalInversion::make(const Eigen::MatrixXd& covariance,
                                                                   double delta) {
  const int k = static_cast<int>(covariance.rows() / 3);
  const Eigen::VectorXd eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(covariance, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(eigenvalues[0] > kConditioning * eigenvalues[eigenvalues.size() - 1])) return std::nullopt;
  const double a = delta * delta;
  const OrthantProblem all(covariance, a, std::vector<bool>(static_cast<std::size_t>(k), false));
  const auto point = all.saddle();
  if (!point) return std::nullopt;
  // Sides: in the bulk every block goes to the distribution side. In the tail the largest set D of blocks
  // whose constraints are almost implied by the others' goes there: the inclusion-exclusion's largest
  // term, the survival of the other blocks, stays within kImplied of the probability.
  std::vector<int> distribution;
  if (point->second > std::log(kBulk)) {
    for (int b = 0; b < k; ++b) distribution.push_back(b);
  } else {
    double best_ratio = std::numeric_limits<double>::infinity();
    for (unsigned set = 1; set + 1 < (1u << k); ++set) {  // proper, non-empty subsets
      std::vector<int> others, members;
      for (int b = 0; b < k; ++b) ((set >> b) & 1u ? members : others).push_back(b);
      double log_others = 0.0;
      if (others.size() == 1) {
        const Eigen::Matrix3d block = covariance.block<3, 3>(3 * others[0], 3 * others[0]);
        log_others = std::log(
            errorNormExceedance(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(block).eigenvalues(), delta));
      } else {
        const auto estimate =
            OrthantProblem(subCovariance(covariance, others), a, std::vector<bool>(others.size(), false))
                .saddle();
        if (!estimate) return std::nullopt;
        log_others = estimate->second;
      }
      const double log_ratio = log_others - point->second;
      const bool larger = members.size() > distribution.size();
      if (log_ratio < std::log(kImplied) &&
          (larger || (members.size() == distribution.size() && log_ratio < best_ratio))) {
        distribution = members;
        best_ratio = log_ratio;
      }
    }
  }
  JointSurvivalInversion inversion;
  inversion.log_estimate_ = point->second;
  // 1{Q_b > a} = 1 - 1{Q_b <= a} on the distribution side: a term per subset of those blocks.
  for (unsigned subset = 0; subset < (1u << distribution.size()); ++subset) {
    std::vector<int> keep;
    std::vector<bool> sides;
    Term term;
    for (int b = 0; b < k; ++b) {
      const auto at = std::find(distribution.begin(), distribution.end(), b);
      const bool on_distribution_side = at != distribution.end();
      if (on_distribution_side && !((subset >> (at - distribution.begin())) & 1u)) continue;  // dropped
      keep.push_back(b);
      sides.push_back(on_distribution_side);
      if (on_distribution_side) term.sign = -term.sign;
    }
    if (keep.size() == 1) {
      const Eigen::Matrix3d block = covariance.block<3, 3>(3 * keep[0], 3 * keep[0]);
      const double p =
          errorNormExceedance(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(block).eigenvalues(), delta);
      term.closed_form = sides[0] ? 1.0 - p : p;
    } else if (keep.size() > 1) {
      term.problem.emplace(subCovariance(covariance, keep), a, sides);
    }
    inversion.terms_.push_back(std::move(term));
  }
  return inversion;
}

const std::vector<InversionLevel>& JointSurvivalInversion::levels() {
  static const std::vector<InversionLevel> kLevels = {
      {8, 11, 1e-10}, {12, 12, 1e-11}, {16, 12, 1e-12}, {20, 13, 1e-12}, {28, 14, 1e-12}};
  return kLevels;
}

std::optional<JointSurvivalInversion::Plan> JointSurvivalInversion::plan(const InversionLevel& level) const {
  Plan plan;
  for (const Term& term : terms_) {
    if (!term.problem) continue;
    auto contour = term.problem->contour(level, log_estimate_);
    if (!contour) return std::nullopt;
    plan.evaluations += OrthantProblem::evaluations(*contour, level);
    plan.contours.push_back(std::move(*contour));
  }
  return plan;
}

std::optional<double> JointSurvivalInversion::integrate(const Plan& plan, const InversionLevel& level) const {
  double value = 0.0;
  std::size_t next = 0;
  for (const Term& term : terms_)
    value +=
        term.sign * (term.problem ? term.problem->integrate(plan.contours[next++], level) : term.closed_form);
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace mmrel::detail
