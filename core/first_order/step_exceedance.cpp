#include "mmrel/core/first_order/step_exceedance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/detail/shifted_sobol.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

Validation StepPairOptions::validationError() const {
  if (qmc_points < 1024)
    return ValidationError{"qmc_points", "must be at least 1024", std::to_string(qmc_points)};
  return std::nullopt;
}

double chiSquareSurvival(int r, double x) {
  if (r < 1 || r > 6) throw InputError("chiSquareSurvival: r must lie in 1..6, got " + std::to_string(r));
  if (!(x > 0.0)) return 1.0;
  const double h = 0.5 * x, e = std::exp(-h);
  // Q_{k+2} = Q_k + t_k with t_k = h^(k/2) e^-h / Gamma(k/2 + 1), t_{k+2} = t_k h / (k/2 + 1).
  int k = 2 - r % 2;
  double q = k == 1 ? std::erfc(std::sqrt(h)) : e;
  double t = k == 1 ? std::sqrt(h) * e * (2.0 / std::sqrt(std::numbers::pi)) : h * e;
  for (; k < r; k += 2) {
    q += t;
    t *= h / (0.5 * k + 1.0);
  }
  return q;
}

Eigen::Matrix<double, 6, 6> stepPairCovariance(const FirstOrderError& earlier, const FirstOrderError& later,
                                               double clearance_correlation) {
  const Eigen::Index n = earlier.scaled_jacobian.cols();
  if (later.scaled_jacobian.cols() != n)
    throw InputError("stepPairCovariance: the two steps have different input counts");
  const Eigen::Index dimensions = 2 * n / 3;  // a_1..a_n, d_1..d_n, then the clearances
  const auto& a = earlier.scaled_jacobian;
  const auto& b = later.scaled_jacobian;
  Eigen::Matrix3d cross = a.leftCols(dimensions) * b.leftCols(dimensions).transpose();
  cross += clearance_correlation * (a.rightCols(n - dimensions) * b.rightCols(n - dimensions).transpose());
  Eigen::Matrix<double, 6, 6> c;
  c << a * a.transpose(), cross, cross.transpose(), b * b.transpose();
  return c;
}

namespace {

using Direction = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using Loading = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 6>;

// The rank-r factor (u, w) = L y of the covariance, and the later step's design point y* in y.
struct StepFactor {
  int rank = 0;
  Loading earlier, later;
  Direction design;
};

StepFactor factorOf(const Eigen::Matrix<double, 6, 6>& c, double delta) {
  if (!c.allFinite() || (c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + c.cwiseAbs().maxCoeff()))
    throw InputError("stepPairExceedance: the covariance must be finite and symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(c);
  const double top = eig.eigenvalues()[5];
  if (eig.eigenvalues()[0] < -1e-9 * std::max(top, 1e-300))
    throw InputError("stepPairExceedance: the covariance is not positive semi-definite (eigenvalue " +
                     formatValue(eig.eigenvalues()[0]) + ")");
  StepFactor f;
  int first = 0;  // eigenvalues below this one are numerically zero
  while (first < 6 && !(eig.eigenvalues()[first] > 1e-13 * top)) ++first;
  f.rank = 6 - first;
  if (f.rank == 0) return f;
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> l = eig.eigenvectors().rightCols(f.rank);
  for (int j = 0; j < f.rank; ++j) l.col(j) *= std::sqrt(eig.eigenvalues()[first + j]);
  f.earlier = l.topRows<3>();
  f.later = l.bottomRows<3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> w(f.later.transpose() * f.later);
  const double top_w = std::max(w.eigenvalues()[f.rank - 1], 1e-300);
  f.design = w.eigenvectors().col(f.rank - 1) * (delta / std::sqrt(top_w));
  return f;
}

// M_k(t) = int_0^inf x^k exp(-(x - t)^2 / 2) dx: M_0 = sqrt(2 pi) Phi(t), M_1 = t M_0 + exp(-t^2 / 2),
// M_k = t M_(k-1) + (k - 1) M_(k-2). The direction theta of y ~ N(mu, I_r) has density
// exp(-(|mu|^2 - t^2) / 2) M_(r-1)(t) / (2 pi)^(r/2) per unit area of the sphere, t = mu'theta.
double truncatedMoment(int k, double t) {
  double previous = std::sqrt(2.0 * std::numbers::pi) * normalCdf(t);
  if (k == 0) return previous;
  double current = t * previous + std::exp(-0.5 * t * t);
  for (int j = 2; j <= k; ++j) {
    const double next = t * current + (j - 1) * previous;
    previous = current;
    current = next;
  }
  return current;
}

// The mixture's weights: a tenth on N(0, I), the rest on the later step's design point and its mirror.
constexpr std::array<double, StepPairIntegrator::kMixture> kMixtureWeights = {0.1, 0.45, 0.45};

std::size_t pointsOf(std::size_t per_replicate, int c) {
  return static_cast<std::size_t>(
      std::ceil(kMixtureWeights[static_cast<std::size_t>(c)] * static_cast<double>(per_replicate)));
}

}  // namespace

StepPairIntegrator::StepPairIntegrator(const StepPairOptions& options) {
  if (const Validation e = options.validationError()) throw InputError(e->within("step_pairs"));
  per_replicate_ = std::max<std::size_t>(64, options.qmc_points / kReplicates);
  for (int r = 1; r <= 6; ++r) {
    std::vector<double>& points = points_.emplace_back();
    Direction z(r);
    for (int rep = 0; rep < kReplicates; ++rep)
      for (int c = 0; c < kMixture; ++c) {
        detail::ShiftedSobolNormals sequence(r, 0xbb67ae8584caa73bULL, static_cast<std::uint64_t>(rep),
                                             static_cast<std::uint64_t>(c));
        for (std::size_t i = 0; i < pointsOf(per_replicate_, c); ++i) {
          sequence.next(z);
          points.insert(points.end(), z.data(), z.data() + r);
        }
      }
  }
}

StepPairExceedance StepPairIntegrator::operator()(const Eigen::Matrix<double, 6, 6>& covariance,
                                                  double delta) const {
  if (!(delta > 0.0) || !std::isfinite(delta))
    throw InputError("stepPairExceedance: delta must be positive and finite, got " + formatValue(delta));
  const StepFactor f = factorOf(covariance, delta);
  StepPairExceedance result;
  result.rank = f.rank;
  if (f.rank == 0) return result;
  const int r = f.rank;
  const double d2 = delta * delta;
  std::array<double, kMixture> fractions{};
  std::size_t all = 0;
  for (int c = 0; c < kMixture; ++c) all += pointsOf(per_replicate_, c);
  for (int c = 0; c < kMixture; ++c)
    fractions[static_cast<std::size_t>(c)] =
        static_cast<double>(pointsOf(per_replicate_, c)) / static_cast<double>(all);
  const double shift2 = f.design.squaredNorm(), uniform = truncatedMoment(r - 1, 0.0);
  // The density of the direction of N(+-y*, I) relative to the uniform one, at t = +-y*'theta.
  auto ratio = [&](double t) {
    return std::exp(-0.5 * (shift2 - t * t)) * truncatedMoment(r - 1, t) / uniform;
  };
  std::array<double, kReplicates> only{}, both{};
  const double* z = points_[static_cast<std::size_t>(r - 1)].data();
  for (int rep = 0; rep < kReplicates; ++rep) {
    double sum_only = 0.0, sum_both = 0.0;
    for (int c = 0; c < kMixture; ++c) {
      const double sign = c == 0 ? 0.0 : (c == 1 ? 1.0 : -1.0);
      for (std::size_t i = 0; i < pointsOf(per_replicate_, c); ++i, z += r) {
        const Direction y = sign * f.design + Eigen::Map<const Direction>(z, r);
        const double t = f.design.dot(y) / y.norm();
        // Uniform over mixture density of the direction: only the direction carries the integrand.
        const double weight = 1.0 / (fractions[0] + fractions[1] * ratio(t) + fractions[2] * ratio(-t));
        const double norm2 = y.squaredNorm();
        const double su2 = (f.earlier * y).squaredNorm() / norm2, sw2 = (f.later * y).squaredNorm() / norm2;
        const double qu = su2 > 0.0 ? chiSquareSurvival(r, d2 / su2) : 0.0;
        const double qw = sw2 > 0.0 ? chiSquareSurvival(r, d2 / sw2) : 0.0;
        sum_only += std::max(0.0, qw - qu) * weight;
        sum_both += std::min(qu, qw) * weight;
      }
    }
    only[static_cast<std::size_t>(rep)] = sum_only / static_cast<double>(all);
    both[static_cast<std::size_t>(rep)] = sum_both / static_cast<double>(all);
  }
  std::tie(result.only_later, result.only_later_error) = detail::replicateMean(only);
  std::tie(result.both, result.both_error) = detail::replicateMean(both);
  return result;
}

StepPairExceedance stepPairExceedance(const Eigen::Matrix<double, 6, 6>& covariance, double delta,
                                      const StepPairOptions& options) {
  return StepPairIntegrator(options)(covariance, delta);
}

}  // namespace mmrel
