#include "mmrel/core/first_order/joint_exceedance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>

#include <cubature.h>
#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <Eigen/Eigenvalues>

#include "mmrel/core/base/detail/parallel.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/detail/block_polar_pair.hpp"
#include "mmrel/core/first_order/detail/laplace_inversion.hpp"
#include "mmrel/core/normal/detail/shifted_sobol.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

Validation JointExceedanceOptions::validationError() const {
  if (!(relative_tolerance >= 1e-12 && relative_tolerance <= 0.1))
    return ValidationError{"relative_tolerance", "must lie in [1e-12, 0.1]", formatValue(relative_tolerance)};
  if (max_evaluations < 1000)
    return ValidationError{"max_evaluations", "must be at least 1000", std::to_string(max_evaluations)};
  if (max_triple_evaluations < 1000)
    return ValidationError{"max_triple_evaluations", "must be at least 1000",
                           std::to_string(max_triple_evaluations)};
  if (qmc_points < 4096)
    return ValidationError{"qmc_points", "must be at least 4096", std::to_string(qmc_points)};
  return std::nullopt;
}

namespace {

using boost::math::quadrature::gauss_kronrod;

// Tolerance and depth of the radial Gauss-Kronrod rule inside the cubature over directions: a hundredth
// of the default cubature tolerance, so that the radial error stays out of the cubature's estimate.
constexpr double kRadialTol = 1e-8;
constexpr unsigned kRadialDepth = 8;

Eigen::Vector3d blockEigenvalues(const Eigen::MatrixXd& covariance, int b) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance.block<3, 3>(3 * b, 3 * b));
  return solver.eigenvalues().cwiseMax(0.0);
}

// P(|mu + sigma Z| > delta) for Z ~ N(0, I_3), |mu| = a, in units r = delta / sigma, x = a / sigma: the
// noncentral chi survival Q(r - x) + Q(r + x) + phi(r - x) (1 - exp(-2 r x)) / x, every term positive
// (expm1 keeps the last one exact for small x; its limit at x = 0 is 2 r phi(r)).
double isotropicExceedance(double r, double x) {
  const double ring = x > 0.0 ? normalPdf(r - x) * -std::expm1(-2.0 * r * x) / x : 2.0 * r * normalPdf(r);
  return normalSf(r - x) + normalSf(r + x) + ring;
}

// A correlated group of k blocks split as e = g + h: g ~ N(0, sigma_b^2 I_3 per block) independent
// isotropic noise and h ~ N(0, R), R = Sigma - D >= 0. Given h the blocks are independent and each
// P(|h_b + g_b| > delta) is isotropicExceedance, so P = E_h[prod_b isotropicExceedance]. D = gamma D0 with
// D0 = diag(lambda_min(C_b) I_3) and gamma the largest value keeping R >= 0 (the smallest eigenvalue of
// D0^-1/2 Sigma D0^-1/2), which removes at least one dimension from h: R = L L', L with r <= 3k - 1
// columns. h = L y is integrated in polar coordinates y = rho u: the direction u over the sphere S^(r-1)
// in hyperspherical angles by adaptive cubature, and for each direction the radius by adaptive
// Gauss-Kronrod, split where each block's smoothed step sits (rho |L_b u| = delta). Every integrand is
// positive and the one over the sphere is smooth, so the relative accuracy holds far into the tail.
struct IsotropicSplit {
  int blocks = 0, rank = 0;
  Eigen::MatrixXd loading;  // L: 3k x r
  std::array<double, 3> sigma{};
  double delta = 0.0, log_normalization = 0.0;
  std::size_t evaluations = 0;

  IsotropicSplit(const Eigen::MatrixXd& covariance, double threshold)
      : blocks(static_cast<int>(covariance.rows() / 3)), delta(threshold) {
    Eigen::VectorXd d0(3 * blocks);
    for (int b = 0; b < blocks; ++b) d0.segment<3>(3 * b).setConstant(blockEigenvalues(covariance, b)[0]);
    const Eigen::VectorXd root = d0.cwiseSqrt();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(root.cwiseInverse().asDiagonal() * covariance *
                                                             root.cwiseInverse().asDiagonal());
    const double gamma = eig.eigenvalues()[0];
    if (!(gamma > 1e-12)) {
      // Some combination of the blocks' errors has no variance of its own, as when one component
      // repeats another's configuration: there is no isotropic noise to split off.
      throw InputError(
          "joint exceedance: the blocks' errors are exactly dependent (their joint covariance is singular "
          "where every block's is not, e.g. one arm twice at the same configuration)");
    }
    for (int b = 0; b < blocks; ++b) sigma[static_cast<std::size_t>(b)] = std::sqrt(gamma * d0[3 * b]);
    const Eigen::VectorXd excess = (eig.eigenvalues().array() - gamma).cwiseMax(0.0).matrix();
    const double cut = 1e-13 * excess.maxCoeff();
    for (Eigen::Index j = 0; j < excess.size(); ++j) rank += excess[j] > cut ? 1 : 0;  // ascending: the last
    loading =
        root.asDiagonal() * eig.eigenvectors().rightCols(rank) * excess.tail(rank).cwiseSqrt().asDiagonal();
    // log of 2 / area(S^(r-1)) / (2^(r/2 - 1) Gamma(r/2)): the uniform direction on the half sphere
    // (u -> -u leaves the integrand unchanged) and the chi_r density of the radius.
    log_normalization = -0.5 * rank * std::log(kPi) + (1.0 - 0.5 * rank) * std::log(2.0);
  }

  // The angles: x[0..r-3] in [0, pi], x[r-2] in [0, pi) (the half sphere); none for r = 1.
  unsigned angles() const { return static_cast<unsigned>(rank - 1); }

  double operator()(const double* x) const {
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1> u(rank);
    double measure = 1.0, running = 1.0;  // the product of sines so far
    for (int j = 0; j + 1 < rank; ++j) {
      u[j] = running * std::cos(x[j]);
      const double sine = std::sin(x[j]);
      if (j + 2 < rank) measure *= std::pow(std::abs(sine), rank - 2 - j);
      running *= sine;
    }
    u[rank - 1] = running;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1> h = loading * u;
    std::array<double, 3> norm{};
    for (int b = 0; b < blocks; ++b) norm[static_cast<std::size_t>(b)] = h.segment<3>(3 * b).norm();
    return measure * radialIntegral(norm);
  }

  // int_0^inf rho^(r-1) exp(-rho^2 / 2 + log_normalization) prod_b isotropicExceedance(.., rho n_b) drho.
  double radialIntegral(const std::array<double, 3>& n) const {
    auto f = [&](double rho) {
      if (!(rho > 0.0)) return 0.0;
      double product = std::exp(log_normalization + (rank - 1) * std::log(rho) - 0.5 * rho * rho);
      for (int b = 0; b < blocks && product > 0.0; ++b) {
        const double s = sigma[static_cast<std::size_t>(b)];
        product *= isotropicExceedance(delta / s, rho * n[static_cast<std::size_t>(b)] / s);
      }
      return product;
    };
    std::array<double, 5> knots{};
    int count = 0;
    knots[static_cast<std::size_t>(count++)] = 0.0;
    for (int b = 0; b < blocks; ++b)
      if (n[static_cast<std::size_t>(b)] > 0.0 && delta / n[static_cast<std::size_t>(b)] < 40.0)
        knots[static_cast<std::size_t>(count++)] = delta / n[static_cast<std::size_t>(b)];
    for (int i = 1; i < count; ++i)  // at most four knots: an insertion sort
      for (int j = i; j > 0 && knots[static_cast<std::size_t>(j)] < knots[static_cast<std::size_t>(j - 1)];
           --j)
        std::swap(knots[static_cast<std::size_t>(j)], knots[static_cast<std::size_t>(j - 1)]);
    double total = 0.0;
    for (int i = 0; i + 1 < count; ++i)
      total += gauss_kronrod<double, 15>::integrate(f, knots[static_cast<std::size_t>(i)],
                                                    knots[static_cast<std::size_t>(i + 1)], kRadialDepth,
                                                    kRadialTol);
    return total + gauss_kronrod<double, 15>::integrate(f, knots[static_cast<std::size_t>(count - 1)],
                                                        std::numeric_limits<double>::infinity(), kRadialDepth,
                                                        kRadialTol);
  }
};

// The same expectation E_h[prod_b isotropicExceedance] by randomized quasi-Monte Carlo with the
// Gaussian y (h = L y) shifted to the integrand's peaks: a deterministic mixture (balance heuristic) of
// N(mu_s, I) over the local maxima mu_s of psi(y) = log prod_b p_b(L y) - |y|^2 / 2 (one search per sign
// pattern of the blocks, and each mirrored, the integrand being even) and N(0, I), the points of each
// from a Sobol sequence under a random digital shift. kReplicates independent shifts (fixed seeds) give
// the estimate and its standard error: deterministic, and unbiased for any shift.
class ShiftedQmc {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1>;
  static constexpr int kReplicates = 16;

  explicit ShiftedQmc(const IsotropicSplit& split) : split_(split), r_(split.rank) { findPeaks(); }

  // {estimate, standard error} from `points` points in all.
  std::pair<double, double> estimate(std::size_t points) const {
    const std::size_t per = std::max<std::size_t>(64, points / kReplicates);
    // Points per component, and the mixture's actual fractions (the balance heuristic's weights).
    std::vector<std::size_t> counts;
    std::size_t all = 0;
    for (double w : weights_)
      all += counts.emplace_back(static_cast<std::size_t>(std::ceil(w * static_cast<double>(per))));
    std::vector<double> fractions;
    for (std::size_t n : counts) fractions.push_back(static_cast<double>(n) / static_cast<double>(all));
    // Each replicate is a sum in a fixed order over its own points: the same for any thread count.
    std::array<double, kReplicates> totals{};
    detail::parallelFor(kReplicates, [&](int rep) {
      double total = 0.0;
      for (std::size_t c = 0; c < shifts_.size(); ++c) {
        detail::ShiftedSobolNormals sequence(r_, 0x6a09e667f3bcc909ULL, static_cast<std::uint64_t>(rep), c);
        Vector z(r_), y(r_);
        for (std::size_t i = 0; i < counts[c]; ++i) {
          sequence.next(z);
          for (int d = 0; d < r_; ++d) y[d] = shifts_[c][d] + z[d];
          total += integrand(y) * mixtureWeight(y, fractions);
        }
      }
      totals[static_cast<std::size_t>(rep)] = total / static_cast<double>(all);
    });
    return detail::replicateMean(totals);
  }

 private:
  double logIntegrand(const Vector& y) const {
    const Vector h = split_.loading * y;
    double log_p = 0.0;
    for (int b = 0; b < split_.blocks; ++b) {
      const double s = split_.sigma[static_cast<std::size_t>(b)];
      log_p += std::log(isotropicExceedance(split_.delta / s, h.template segment<3>(3 * b).norm() / s));
    }
    return log_p;
  }
  double integrand(const Vector& y) const { return std::exp(logIntegrand(y)); }

  // phi(y) / sum_c w_c phi(y - mu_c): the likelihood ratio of the standard normal to the mixture.
  double mixtureWeight(const Vector& y, const std::vector<double>& fractions) const {
    double q = 0.0;
    for (std::size_t c = 0; c < shifts_.size(); ++c)
      q += fractions[c] * std::exp(shifts_[c].dot(y) - 0.5 * shifts_[c].squaredNorm());
    return 1.0 / q;
  }

  // Gradient ascent of psi with central differences and backtracking.
  Vector ascend(Vector y) const {
    auto psi = [&](const Vector& v) { return logIntegrand(v) - 0.5 * v.squaredNorm(); };
    double value = psi(y);
    for (int iteration = 0; iteration < 300; ++iteration) {
      Eigen::VectorXd g =
          Eigen::VectorXd::Zero(r_);  // not a hot path (and GCC 12 misreads the fixed-capacity form)
      for (int d = 0; d < r_; ++d) {
        const double step = 1e-5 * (1.0 + std::abs(y[d]));
        Vector a = y, b = y;
        a[d] += step;
        b[d] -= step;
        g[d] = (psi(a) - psi(b)) / (2.0 * step);
      }
      if (!g.allFinite() || g.norm() < 1e-9) break;
      double t = 1.0;
      Vector next = y + t * g;
      while (t > 1e-12 && !(psi(next) > value)) next = y + (t *= 0.5) * g;
      if (t <= 1e-12) break;
      y = next;
      value = psi(y);
    }
    return y;
  }

  void findPeaks() {
    std::vector<Vector> tops;  // per block: the direction of y that moves |L_b y| fastest, at the threshold
    for (int b = 0; b < split_.blocks; ++b) {
      const Eigen::MatrixXd lb = split_.loading.middleRows(3 * b, 3);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(lb.transpose() * lb);
      const double top = std::sqrt(std::max(1e-300, eig.eigenvalues()[r_ - 1]));
      tops.push_back(eig.eigenvectors().col(r_ - 1) * (split_.delta / top));
    }
    std::vector<Vector> peaks;
    std::vector<double> values;
    for (int pattern = 0; pattern < (1 << (split_.blocks - 1)); ++pattern) {
      Vector start = Vector::Zero(r_);
      for (int b = 0; b < split_.blocks; ++b)
        start += ((b > 0 && (pattern >> (b - 1)) & 1) ? -1.0 : 1.0) * tops[static_cast<std::size_t>(b)];
      const Vector peak = ascend(start);
      const double value = logIntegrand(peak) - 0.5 * peak.squaredNorm();
      if (!std::isfinite(value)) continue;
      bool known = false;
      for (const Vector& p : peaks)
        known = known || (p - peak).norm() < 1e-3 * (1.0 + p.norm()) ||
                (p + peak).norm() < 1e-3 * (1.0 + p.norm());
      if (known) continue;
      peaks.push_back(peak);
      values.push_back(value);
    }
    // Weights proportional to each peak's height (each mirrored), and a tenth on N(0, I).
    const double best = values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
    double total = 0.0;
    for (double v : values) total += 2.0 * std::exp(v - best);
    shifts_.push_back(Vector::Zero(r_));
    weights_.push_back(0.1);
    for (std::size_t i = 0; i < peaks.size(); ++i)
      for (double sign : {1.0, -1.0}) {
        shifts_.push_back(sign * peaks[i]);
        weights_.push_back(0.9 * std::exp(values[i] - best) / total);
      }
  }

  const IsotropicSplit& split_;
  int r_;
  std::vector<Vector> shifts_;
  std::vector<double> weights_;
};

// A group's result from its estimate and that estimate's absolute error: the status by the tolerance.
JointExceedance groupResult(double value, double error, std::size_t evaluations, JointExceedanceMethod method,
                            const JointExceedanceOptions& options) {
  JointExceedance result;
  result.probability = std::clamp(value, 0.0, 1.0);
  result.relative_error = value > 0.0 ? error / value : 0.0;
  result.evaluations = evaluations;
  result.method = method;
  if (result.relative_error > options.relative_tolerance)
    result.status = JointExceedanceStatus::kNotConverged;
  return result;
}

// A refinable rule at rising levels, until the last two differences between levels are both within the
// relative tolerance; the error stated is the larger of them. One difference alone can vanish by chance (two
// coarse levels agreeing), two in a row do not; each overstates the finest level's error, whose value is
// kept. The first `always` levels run whatever their cost; a further level runs while the evaluations so
// far plus its cost stay within the budget. cost(i): level i's evaluations (nullopt: it cannot be run);
// run(i): its value and evaluations (nullopt: not finite). nullopt if fewer than two levels ran (then the
// caller integrates otherwise).
template <class Cost, class Run>
std::optional<JointExceedance> refineByLevels(std::size_t levels, const Cost& cost, const Run& run,
                                              int always, std::size_t budget, JointExceedanceMethod method,
                                              const JointExceedanceOptions& options) {
  constexpr double kUnknown = std::numeric_limits<double>::infinity();
  double value = 0.0, last = kUnknown, error = kUnknown;
  std::size_t evaluations = 0;
  int done = 0;
  for (std::size_t i = 0; i < levels; ++i) {
    const std::optional<double> level_cost = cost(i);
    const bool affordable = level_cost && (done < always || static_cast<double>(evaluations) + *level_cost <=
                                                                static_cast<double>(budget));
    const auto level = affordable ? run(i) : std::nullopt;
    if (!level) {
      if (done >= 2) break;
      return std::nullopt;
    }
    const auto [p, n] = *level;
    evaluations += n;
    const double difference = done++ > 0 ? std::abs(p - value) : kUnknown;
    error = std::max(difference, last);
    last = difference;
    value = p;
    if (error <= options.relative_tolerance * value) break;
  }
  if (!std::isfinite(error)) error = last;  // two levels only: their one difference
  return groupResult(value, error, evaluations, method, options);
}

// A pair by BlockPolarPair's product rules (levels: Gauss nodes per hemisphere); the first two levels,
// about 6,000 evaluations, always run.
std::optional<JointExceedance> productRulePair(const detail::BlockPolarPair& pair,
                                               const JointExceedanceOptions& options) {
  const auto& levels = detail::BlockPolarPair::levels();
  return refineByLevels(
      levels.size(),
      [&](std::size_t i) { return std::optional{detail::BlockPolarPair::evaluationsAt(levels[i])}; },
      [&](std::size_t i) -> std::optional<std::pair<double, std::size_t>> {
        const auto result = pair.integrate(levels[i]);
        if (!std::isfinite(result.first)) return std::nullopt;
        return result;
      },
      2, options.max_evaluations, JointExceedanceMethod::kProductRule, options);
}

// Three blocks by JointSurvivalInversion (levels: Euler terms and aliasing). Each level's contours are
// placed once, for its cost and its run. A budget below the first two levels' cost leaves the triple to the
// caller's quasi-Monte Carlo.
std::optional<JointExceedance> inversionGroup(const detail::JointSurvivalInversion& inversion,
                                              const JointExceedanceOptions& options) {
  const auto& levels = detail::JointSurvivalInversion::levels();
  std::optional<detail::JointSurvivalInversion::Plan> plan;
  return refineByLevels(
      levels.size(),
      [&](std::size_t i) -> std::optional<double> {
        plan = inversion.plan(levels[i]);
        if (!plan) return std::nullopt;
        return static_cast<double>(plan->evaluations);
      },
      [&](std::size_t i) -> std::optional<std::pair<double, std::size_t>> {
        const auto value = inversion.integrate(*plan, levels[i]);
        if (!value) return std::nullopt;
        return std::pair{*value, plan->evaluations};
      },
      0, options.max_triple_evaluations, JointExceedanceMethod::kLaplaceInversion, options);
}

// The covariance of the blocks `group` of `covariance`.
Eigen::MatrixXd groupCovariance(const Eigen::MatrixXd& covariance, const std::vector<int>& group) {
  const int k = static_cast<int>(group.size());
  Eigen::MatrixXd sub(3 * k, 3 * k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      sub.block<3, 3>(3 * a, 3 * b) = covariance.block<3, 3>(3 * group[static_cast<std::size_t>(a)],
                                                             3 * group[static_cast<std::size_t>(b)]);
  return sub;
}

// One group of mutually correlated blocks (`sub`, its covariance): a pair with a joint density by
// productRulePair, three blocks with one by inversionGroup, else by IsotropicSplit.
JointExceedance correlatedGroup(const Eigen::MatrixXd& sub, double delta,
                                const JointExceedanceOptions& options) {
  const int k = static_cast<int>(sub.rows() / 3);
  for (int a = 0; a < k; ++a)
    if (!(blockEigenvalues(sub, a)[0] > 0.0)) {
      // A rank-deficient block: its noise part would vanish. Not yet supported by the split.
      throw InputError("joint exceedance: block " + std::to_string(a) +
                       " has a singular error covariance (fewer than 3 independent error directions)");
    }
  // The joint probability is at most the least marginal; where that underflows (P below about 1e-308) it
  // is 0, as the product of the marginals would be.
  double least = 1.0;
  for (int a = 0; a < k; ++a) least = std::min(least, errorNormExceedance(blockEigenvalues(sub, a), delta));
  if (least == 0.0)
    return groupResult(
        0.0, 0.0, 0, k == 2 ? JointExceedanceMethod::kProductRule : JointExceedanceMethod::kLaplaceInversion,
        options);
  if (k == 2)
    if (const auto pair = detail::BlockPolarPair::make(sub, delta))
      if (const auto result = productRulePair(*pair, options)) return *result;
  if (k == 3)
    if (const auto inversion = detail::JointSurvivalInversion::make(sub, delta))
      if (const auto result = inversionGroup(*inversion, options)) return *result;
  IsotropicSplit split(sub, delta);
  if (split.rank == 0) {
    JointExceedance result;
    result.probability = 1.0;
    for (int b = 0; b < k; ++b)
      result.probability *= isotropicExceedance(delta / split.sigma[static_cast<std::size_t>(b)], 0.0);
    return result;
  }
  if (k == 3) {  // 7 or 8 dimensions: beyond the cubature's reach
    const ShiftedQmc qmc(split);
    const auto [mean, se] = qmc.estimate(options.qmc_points);
    return groupResult(mean, se, options.qmc_points, JointExceedanceMethod::kQuasiMonteCarlo, options);
  }
  const unsigned dim = split.angles();
  std::vector<double> lower(dim, 0.0), upper(dim, kPi);
  double value = 0.0, error = 0.0;
  if (dim == 0) {  // one direction (and its opposite)
    value = split(nullptr);
    split.evaluations = 1;
  } else {
    hcubature(
        1,
        [](unsigned, const double* x, void* data, unsigned, double* f) {
          auto& split = *static_cast<IsotropicSplit*>(data);
          ++split.evaluations;
          *f = split(x);
          return 0;
        },
        &split, dim, lower.data(), upper.data(), options.max_evaluations, 0.0, options.relative_tolerance,
        ERROR_INDIVIDUAL, &value, &error);
  }
  return groupResult(value, error, split.evaluations, JointExceedanceMethod::kCubature, options);
}

void checkCovariance(const Eigen::MatrixXd& covariance) {
  const Eigen::Index n = covariance.rows();
  if (n != covariance.cols() || n % 3 != 0 || n < 3 || n > 9)
    throw InputError("covariance: must be 3k x 3k with k = 1, 2 or 3 blocks, got " + std::to_string(n) +
                     " x " + std::to_string(covariance.cols()));
  if (!covariance.allFinite()) throw InputError("covariance: must be finite");
  const double size = covariance.cwiseAbs().maxCoeff();
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-12 * size)
    throw InputError("covariance: must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
  if (solver.eigenvalues().minCoeff() < -1e-10 * size)
    throw InputError("covariance: must be positive semi-definite, smallest eigenvalue " +
                     formatValue(solver.eigenvalues().minCoeff()));
}

}  // namespace

std::vector<double> JointExceedanceMemo::keyOf(const Eigen::MatrixXd& covariance, double delta) {
  std::vector<double> key(covariance.data(), covariance.data() + covariance.size());
  key.push_back(delta);
  return key;
}

std::optional<JointExceedance> JointExceedanceMemo::find(const Eigen::MatrixXd& covariance,
                                                         double delta) const {
  const std::vector<double> key = keyOf(covariance, delta);
  const std::lock_guard lock(mutex_);
  const auto at = results_.find(key);
  if (at == results_.end()) return std::nullopt;
  return at->second;
}

void JointExceedanceMemo::insert(const Eigen::MatrixXd& covariance, double delta,
                                 const JointExceedance& result) {
  std::vector<double> key = keyOf(covariance, delta);
  const std::lock_guard lock(mutex_);
  results_.emplace(std::move(key), result);
}

JointExceedance jointErrorNormExceedance(const Eigen::MatrixXd& covariance, double delta,
                                         const JointExceedanceOptions& options, JointExceedanceMemo* memo) {
  if (const Validation e = options.validationError()) throw InputError(e->within("joint_exceedance"));
  if (!std::isfinite(delta) || !(delta > 0.0))
    throw InputError("delta: must be finite and > 0, got " + formatValue(delta));
  checkCovariance(covariance);
  const int k = static_cast<int>(covariance.rows() / 3);
  // Groups of blocks connected by a non-zero cross-covariance (k <= 3: a union of neighbours suffices).
  std::vector<int> group_of(static_cast<std::size_t>(k));
  for (int b = 0; b < k; ++b) group_of[static_cast<std::size_t>(b)] = b;
  for (int pass = 0; pass < k; ++pass)
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        if (a != b && covariance.block<3, 3>(3 * a, 3 * b).cwiseAbs().maxCoeff() > 0.0) {
          const int g =
              std::min(group_of[static_cast<std::size_t>(a)], group_of[static_cast<std::size_t>(b)]);
          group_of[static_cast<std::size_t>(a)] = group_of[static_cast<std::size_t>(b)] = g;
        }
  JointExceedance total;
  total.probability = 1.0;
  for (int g = 0; g < k; ++g) {
    std::vector<int> group;
    for (int b = 0; b < k; ++b)
      if (group_of[static_cast<std::size_t>(b)] == g) group.push_back(b);
    if (group.empty()) continue;
    if (group.size() == 1) {
      total.probability *= errorNormExceedance(blockEigenvalues(covariance, group[0]), delta);
      continue;
    }
    const Eigen::MatrixXd sub = groupCovariance(covariance, group);
    std::optional<JointExceedance> known = memo != nullptr ? memo->find(sub, delta) : std::nullopt;
    if (!known) {
      known = correlatedGroup(sub, delta, options);
      if (memo != nullptr) memo->insert(sub, delta, *known);
    }
    const JointExceedance& part = *known;
    total.method = part.method;
    total.probability *= part.probability;
    total.relative_error += part.relative_error;
    total.evaluations += part.evaluations;
    if (static_cast<int>(part.status) > static_cast<int>(total.status)) total.status = part.status;
  }
  return total;
}

Eigen::MatrixXd jointErrorCovariance(const std::vector<const FirstOrderError*>& errors,
                                     const std::vector<int>& arm_of, double coupling) {
  const int k = static_cast<int>(errors.size());
  Eigen::MatrixXd covariance(3 * k, 3 * k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) {
      const auto& ja = errors[static_cast<std::size_t>(a)]->scaled_jacobian;
      const auto& jb = errors[static_cast<std::size_t>(b)]->scaled_jacobian;
      const bool same_arm = arm_of[static_cast<std::size_t>(a)] == arm_of[static_cast<std::size_t>(b)];
      const Eigen::Index shared = std::min(ja.cols(), jb.cols());
      covariance.block<3, 3>(3 * a, 3 * b) =
          same_arm ? Eigen::Matrix3d(ja * jb.transpose())
                   : Eigen::Matrix3d(coupling * ja.leftCols(shared) * jb.leftCols(shared).transpose());
    }
  return covariance;
}

}  // namespace mmrel
