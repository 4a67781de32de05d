#include "mmrel/core/normal/trivariate_normal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <tuple>
#include <utility>

#include <Eigen/Eigenvalues>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/detail/adaptive_kronrod.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Beyond +-50 a limit decides the value: Phi(-50) = 2e-545 is 0 in double, and dropping a variable with
// h >= 50 changes the result by less than P(X > 50).
constexpr double kDecidedLimit = 50.0;
// The smallest eigenvalue a correlation matrix may have: the tolerance of the system bounds' check, so
// that every 3 x 3 principal submatrix of a matrix they accept is accepted here.
constexpr double kPsdTolerance = 1e-10;
// The integral is taken where the integrand is within exp(-kDrop) = 1e-20 of its peak.
constexpr double kDrop = 46.0;
// The peak search stops when the log of the integrand is within this of its maximum.
constexpr double kPeakTolerance = 0.01;
// Where phi(x) / phi(x0) <= kAbsoluteEnough G(x0), G(x) is evaluated to absolute accuracy only.
constexpr double kAbsoluteEnough = 10.0;
// Relative tolerance on the Kronrod error estimates; they overstate the error of the 21-point rule by
// orders of magnitude, and stay above the rounding noise of Phi2 (~1e-15 relative).
constexpr double kQuadratureTolerance = 1e-12;

// A correlation below this in magnitude is taken as 0: it changes the result by about |rho h_i h_j| <
// 2.5e-17 relative for |h| < kDecidedLimit, and a denormal one (1e-310) would overflow the features'
// c / d where the integrand changes fast.
constexpr double kNegligibleCorrelation = 1e-20;
double negligibleAsZero(double rho) {
  return std::fabs(rho) < kNegligibleCorrelation ? 0.0 : rho;
}

// ---------------------------------------------------------------------------------------------------
// Pieces of the adaptive quadrature (adaptive_kronrod.hpp): 2016 evaluations at most; typical use needs 4 to
// 20 pieces.
constexpr std::size_t kMaxKronrodPieces = 96;

// ---------------------------------------------------------------------------------------------------
// The conditional integrand phi(x) G(x), G(x) = Phi2(a(x), b(x); rho) or, with one factor, Phi(a(x)).

// u(x) = alpha - beta x.
struct Affine {
  double alpha = 0.0, beta = 0.0;
  double operator()(double x) const { return alpha - beta * x; }
  // The same function of the offset d = x - x0.
  Affine shifted(double x0) const { return {alpha - beta * x0, beta}; }
};

class Conditional {
 public:
  // G = Phi2(a(x), b(x); rho).
  Conditional(Affine a, Affine b, double rho)
      : a_(a), b_(b), two_(true), rho_(rho), sigma_(std::sqrt((1.0 - rho) * (1.0 + rho))) {}
  // G = Phi(a(x)).
  explicit Conditional(Affine a) : a_(a) {}

  /// The same integrand as a function of the offset d = x - x0 (its arguments formed from d, so that
  /// quadrature nodes near x0 carry no rounding of x0 + d).
  Conditional shifted(double x0) const {
    Conditional c = *this;
    c.a_ = a_.shifted(x0);
    c.b_ = b_.shifted(x0);
    return c;
  }

  double g(double x) const { return two_ ? bivariateNormalCdf(a_(x), b_(x), rho_) : normalCdf(a_(x)); }

  /// G(x) to ~2e-16 absolute only, faster where G is small: bivariateNormalCdf takes Genz's formula
  /// for results of at least 1e-3 and a slower relatively accurate integral below. Of the four
  /// quadrants around (a, b) this evaluates the one containing the origin, whose probability is at
  /// least Phi2(0, 0; +-rho) = 1/4 + asin(+-rho) / (2 pi) (above 1e-3 unless +-rho < -0.99998), and
  /// takes G from it and the margins.
  double gAbsolute(double x) const {
    const double a = a_(x);
    if (!two_) return normalCdf(a);
    const double b = b_(x);
    if (a >= 0.0 && b >= 0.0) return bivariateNormalCdf(a, b, rho_);
    if (a >= 0.0) return std::max(0.0, normalCdf(a) - bivariateNormalCdf(a, -b, -rho_));  // P(X <= a, Y > b)
    if (b >= 0.0) return std::max(0.0, normalCdf(b) - bivariateNormalCdf(-a, b, -rho_));  // P(X > a, Y <= b)
    return std::max(0.0, bivariateNormalCdf(-a, -b, rho_) - normalCdf(-a) + normalCdf(b));  // P(X > a, Y > b)
  }

  /// d log G / dx at x, given gx = G(x) > 0. dPhi2/da = phi(a) Phi((b - rho a) / sigma).
  double logSlope(double x, double gx) const {
    const double a = a_(x);
    if (!two_) return -a_.beta * normalPdf(a) / gx;
    const double b = b_(x);
    const double da = a_.beta * normalPdf(a) * conditionalCdf(b - rho_ * a);
    const double db = b_.beta * normalPdf(b) * conditionalCdf(a - rho_ * b);
    return -(da + db) / gx;
  }

  /// Calls add(center, width) for every place where G changes fast: where a, b (the steps of
  /// Phi(a), Phi(b)) and, with two factors, (b - rho a) / sigma and (a - rho b) / sigma (the kinks of
  /// Phi2 near |rho| = 1) change sign; width is the length over which each changes by 1 (0 for a step).
  template <class Add>
  void features(const Add& add) const {
    auto feature = [&](double c, double d, double scale) {  // u(x) = (c - d x) / scale
      if (d != 0.0) add(c / d, scale / std::fabs(d));
    };
    feature(a_.alpha, a_.beta, 1.0);
    if (!two_) return;
    feature(b_.alpha, b_.beta, 1.0);
    if (rho_ == 0.0) return;
    feature(b_.alpha - rho_ * a_.alpha, b_.beta - rho_ * a_.beta, sigma_);
    feature(a_.alpha - rho_ * b_.alpha, a_.beta - rho_ * b_.beta, sigma_);
  }

  /// A point of [lo, hi] (hi finite) where G is not small: where a, b >= 1 if there is one (there
  /// G >= Phi2(1, 1; -1) = 0.68), the one nearest 0; else where min(a, b) is largest.
  double start(double lo, double hi) const {
    double from = lo, to = hi;
    bool feasible = true;
    auto require = [&](const Affine& u) {  // u(x) >= 1
      if (u.beta > 0.0) {
        to = std::min(to, (u.alpha - 1.0) / u.beta);
      } else if (u.beta < 0.0) {
        from = std::max(from, (u.alpha - 1.0) / u.beta);
      } else if (u.alpha < 1.0) {
        feasible = false;
      }
    };
    require(a_);
    if (two_) require(b_);
    if (feasible && from <= to) return std::clamp(0.0, from, to);
    // min(a, b) is concave and piecewise linear: its maximum is at an end or where a = b.
    double best = hi;
    auto consider = [&](double x) {
      if (x >= lo && x <= hi && smallestArgument(x) > smallestArgument(best)) best = x;
    };
    if (std::isfinite(lo)) consider(lo);
    if (two_ && a_.beta != b_.beta) consider((a_.alpha - b_.alpha) / (a_.beta - b_.beta));
    return best;
  }

  /// min(a(x), b(x)): G(x) <= Phi(min(a(x), b(x))).
  double smallestArgument(double x) const { return two_ ? std::min(a_(x), b_(x)) : a_(x); }

 private:
  // Phi(num / sigma), its limit (a step) when rho = +-1.
  double conditionalCdf(double num) const {
    if (sigma_ > 0.0) return normalCdf(num / sigma_);
    return num > 0.0 ? 1.0 : (num < 0.0 ? 0.0 : 0.5);
  }

  Affine a_, b_;
  bool two_ = false;
  double rho_ = 0.0, sigma_ = 1.0;
};

// A point of the search for the peak of L = log(phi G): slope = L'(x), NaN where G underflows to 0.
struct Probe {
  double x = 0.0, g = 0.0, slope = kNan;
  bool known() const { return g > 0.0; }
  double logValue() const { return std::log(g) - 0.5 * x * x; }
};

Probe probe(const Conditional& f, double x) {
  const double g = f.g(x);
  return {x, g, g > 0.0 ? -x + f.logSlope(x, g) : kNan};
}

struct Peak {
  Probe at;
  double curvature = -1.0;  // an estimate of L'' (<= -1) near the peak
};

// The maximum of L over [lo, hi], from a start where G > 0. L is concave with L'' <= -1, so from any
// x the peak lies between x and x + L'(x), and L(peak) <= L(x) + |L'(x)| |peak - x|: a bracketed secant
// search on L' (bisecting when one end is kept twice, or where G underflows) stops when L at an end of
// the bracket is within kPeakTolerance of the maximum.
Peak findPeak(const Conditional& f, double lo, double hi, double start) {
  const Probe p = probe(f, start);
  if (p.slope == 0.0 || (p.slope < 0.0 && start <= lo) || (p.slope > 0.0 && start >= hi)) return {p};
  Probe left, right;
  if (p.slope < 0.0) {
    right = p;
    left = probe(f, std::max(lo, start + p.slope));
    if (left.known() && left.slope <= 0.0) return {left};  // at lo, L decreasing from there
  } else {
    left = p;
    right = probe(f, std::min(hi, start + p.slope));
    if (right.known() && right.slope >= 0.0) return {right};  // at hi, L increasing up to there
  }
  int kept_left = 0, kept_right = 0;  // how often in a row each end stayed
  for (int iter = 0; iter < 200; ++iter) {
    const double width = right.x - left.x;
    const bool both = left.known() && right.known();
    const double curvature = both ? std::min(-1.0, (right.slope - left.slope) / width) : -1.0;
    if (left.known() && left.slope * width < kPeakTolerance) return {left, curvature};
    if (right.known() && -right.slope * width < kPeakTolerance) return {right, curvature};
    double t = 0.5 * (left.x + right.x);
    if (both && kept_left < 2 && kept_right < 2) {
      t = left.x + width * (left.slope / (left.slope - right.slope));
      t = std::clamp(t, left.x + 1e-3 * width, right.x - 1e-3 * width);
    }
    if (!(t > left.x && t < right.x)) break;
    const Probe q = probe(f, t);
    if (!q.known()) {
      // L(t) = -inf < L at the known end: the peak is on the known end's side of t.
      if (!left.known()) {
        left = q;
      } else if (!right.known()) {
        right = q;
      } else {
        break;  // cannot happen for a log-concave G, short of rounding
      }
      continue;
    }
    if (q.slope == 0.0) return {q, curvature};
    if (q.slope > 0.0) {
      left = q;
      kept_right = kept_right + 1;
      kept_left = 0;
    } else {
      right = q;
      kept_left = kept_left + 1;
      kept_right = 0;
    }
  }
  if (!left.known()) return {right};
  if (!right.known()) return {left};
  return {left.logValue() >= right.logValue() ? left : right};
}

// int_lo^hi phi(x) G(x) dx for lo < hi, hi finite (lo may be -inf), accurate relative to the result.
double integrateConditional(const Conditional& f, double lo, double hi) {
  constexpr double kSmallest = std::numeric_limits<double>::min();  // results below are not normal doubles
  double start = f.start(lo, hi);
  if (!(f.g(start) > 0.0)) {
    // G underflows at the start. If the start makes min(a, b) the largest, G <= Phi(min(a, b)) bounds
    // the result; else G may have its support elsewhere (rho near -1): look for it on a grid.
    if (normalCdf(f.smallestArgument(start)) < kSmallest) return 0.0;
    double best_log = -kInf;
    const double from = std::max(lo, -kDecidedLimit);
    for (int i = 0; i <= 400; ++i) {
      const double x = from + (hi - from) * i / 400.0;
      const double g = f.g(x);
      if (g > 0.0 && std::log(g) - 0.5 * x * x > best_log) best_log = std::log(g) - 0.5 * x * x, start = x;
    }
    if (best_log == -kInf) return 0.0;
  }
  const Peak peak = findPeak(f, lo, hi, start);
  const double x0 = peak.at.x, g0 = peak.at.g;
  // The integrand is at most exp(kPeakTolerance) phi(x0) G(x0) exp(-(x - peak)^2 / 2): a result below
  // the normal range is returned as 0 (its digits would be lost anyway).
  if (std::exp(kPeakTolerance) * normalPdf(x0) * g0 * std::sqrt(2.0 * std::numbers::pi) < kSmallest)
    return 0.0;
  const Conditional around = f.shifted(x0);
  // phi(x0 + d) G(x0 + d) / (phi(x0) G(x0)), from the offset d. Where phi(x) / phi(x0) <= kAbsoluteEnough
  // G(x0), an absolute error of 2e-16 in G(x) is at most 2e-15 of the integrand's peak: there G need not
  // be relatively accurate.
  auto relative = [&](double d) {
    const double phi_ratio = std::exp(-0.5 * d * (2.0 * x0 + d));
    const double g = phi_ratio <= kAbsoluteEnough * g0 ? around.gAbsolute(d) : around.g(d);
    return phi_ratio * (g / g0);
  };

  // Where the integrand has fallen below exp(-kDrop) of its value at x0: by concavity and L'' <= -1,
  // within |L'(x0)| (the distance to the true peak at most) + sqrt(2 (kDrop + kPeakTolerance)); closer
  // by doubling a step guessed from the curvature, since past the peak L only decreases.
  const double max_step = std::fabs(peak.at.slope) + std::sqrt(2.0 * (kDrop + kPeakTolerance));
  const double first_step = std::min(max_step, 4.0 / std::sqrt(-peak.curvature));
  const double threshold = std::exp(-kDrop);
  auto reach = [&](double direction, double limit) {
    for (double d = first_step;; d = std::min(max_step, 2.0 * d)) {
      if (d >= limit) return limit;
      if (d >= max_step || relative(direction * d) < threshold) return d;
    }
  };
  const double left = -reach(-1.0, x0 - lo), right = reach(1.0, hi - x0);

  // Pieces: the range, split at the peak and around every fast change of G (at its centre and 2 and 8
  // widths either side) that is short against the range.
  std::array<double, 24> points{left, right};
  std::size_t count = 2;
  if (left < 0.0 && right > 0.0) points[count++] = 0.0;
  const double range = right - left;
  around.features([&](double centre, double width) {
    if (!(width < 0.25 * range)) return;
    for (double c : {-8.0, -2.0, 0.0, 2.0, 8.0}) {
      const double p = centre + c * width;
      if (p > left && p < right && count < points.size()) points[count++] = p;
    }
  });
  std::sort(points.begin(), points.begin() + count);
  const double integral = detail::adaptiveKronrod<kMaxKronrodPieces>(
      relative, std::span<const double>(points.data(), count), kQuadratureTolerance);
  return normalPdf(x0) * integral * g0;
}

// P(lo <= X <= hi), relatively accurate for short intervals in a tail.
double intervalProbability(double lo, double hi) {
  return lo < hi ? bivariateNormalCdf(hi, -lo, -1.0) : 0.0;
}

// ---------------------------------------------------------------------------------------------------
// Validation and reductions.

void requireNotNan(double value, const char* name) {
  if (std::isnan(value)) {
    throw InputError(std::string("trivariateNormalCdf: ") + name + " must not be NaN, got " +
                     formatValue(value));
  }
}

void requireCorrelation(double value, const char* name) {
  if (std::fabs(value) > 1.0) {
    throw InputError(std::string("trivariateNormalCdf: ") + name + " must be in [-1, 1], got " +
                     formatValue(value));
  }
}

void requirePositiveSemiDefinite(double r12, double r13, double r23) {
  Eigen::Matrix3d r;
  r << 1.0, r12, r13, r12, 1.0, r23, r13, r23, 1.0;
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(r, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (smallest < -kPsdTolerance) {
    throw InputError(
        "trivariateNormalCdf: the correlation matrix [[1, r12, r13], [r12, 1, r23], [r13, r23, 1]] is not "
        "positive semi-definite: r12 = " +
        formatValue(r12) + ", r13 = " + formatValue(r13) + ", r23 = " + formatValue(r23) +
        " (smallest eigenvalue " + formatValue(smallest) + ")");
  }
}

using Limits = std::array<double, 3>;
using Correlations = std::array<std::array<double, 3>, 3>;
constexpr std::array<std::pair<int, int>, 3> kPairs = {{{0, 1}, {0, 2}, {1, 2}}};

// The problem with its variables relabelled into a canonical order: of the six orders, the one whose
// (h1, h2, h3, r12, r13, r23) is lexicographically smallest. Every order of the same problem gives the
// same canonical problem (orders that tie give identical ones), so the result computed from it is the
// same for every order of the variables, to the last bit.
std::pair<Limits, Correlations> canonical(const Limits& h, const Correlations& c) {
  constexpr std::array<std::array<int, 3>, 6> kOrders = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  auto labels = [&](const std::array<int, 3>& p) {
    return std::make_tuple(h[p[0]], h[p[1]], h[p[2]], c[p[0]][p[1]], c[p[0]][p[2]], c[p[1]][p[2]]);
  };
  std::array<int, 3> best = kOrders[0];
  for (const auto& p : kOrders) {
    if (labels(p) < labels(best)) best = p;
  }
  std::pair<Limits, Correlations> out;
  for (int i = 0; i < 3; ++i) {
    out.first[i] = h[best[i]];
    for (int j = 0; j < 3; ++j) out.second[i][j] = c[best[i]][best[j]];
  }
  return out;
}

// Phi3 for finite limits in (-50, 50), in canonical order.
double threeVariables(const Limits& h, const Correlations& c) {
  // r_ij = 1: X_j = X_i, and r_ik = r_jk (their mean absorbs what the PSD tolerance lets through).
  for (const auto& [i, j] : kPairs) {
    if (c[i][j] == 1.0) {
      const int k = 3 - i - j;
      return bivariateNormalCdf(std::min(h[i], h[j]), h[k], 0.5 * (c[i][k] + c[j][k]));
    }
  }
  // r_ij = -1: X_j = -X_i, so the event is -h_j <= X_i <= h_i, X_k <= h_k, with corr(X_i, X_k) =
  // r_ik = -r_jk.
  for (const auto& [i, j] : kPairs) {
    if (c[i][j] == -1.0) {
      const int k = 3 - i - j;
      const double lo = -h[j], hi = h[i];
      if (!(lo < hi)) return 0.0;
      const double r = 0.5 * (c[i][k] - c[j][k]);
      if (r >= 1.0) return intervalProbability(lo, std::min(hi, h[k]));    // X_k = X_i
      if (r <= -1.0) return intervalProbability(std::max(lo, -h[k]), hi);  // X_k = -X_i
      const double s = std::sqrt((1.0 - r) * (1.0 + r));
      return integrateConditional(Conditional(Affine{h[k] / s, r / s}), lo, hi);
    }
  }
  // A variable independent of the other two: Phi(h_i) Phi2(h_j, h_k; r_jk).
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    if (c[i][j] == 0.0 && c[i][k] == 0.0) return normalCdf(h[i]) * bivariateNormalCdf(h[j], h[k], c[j][k]);
  }
  // Condition on the variable most correlated with the other two: the smallest (1 - r_ij^2)(1 - r_ik^2),
  // which makes 1 - rho^2 = det / ((1 - r_ij^2)(1 - r_ik^2)) the largest. Near a singular matrix a rho
  // near +-1 would cost accuracy over the whole range (the rounding of rho, amplified by
  // 1 / sqrt(1 - rho^2)), where small s_j only make a step of Phi2's argument short (its rounding then
  // moves the step by ~1e-16).
  auto key = [&](int i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    return ((1.0 - c[i][j]) * (1.0 + c[i][j])) * ((1.0 - c[i][k]) * (1.0 + c[i][k]));
  };
  int i = 0;
  for (int m = 1; m < 3; ++m) {
    if (key(m) < key(i)) i = m;
  }
  const int j = i == 0 ? 1 : 0, k = i == 2 ? 1 : 2;
  const double sj = std::sqrt((1.0 - c[i][j]) * (1.0 + c[i][j]));
  const double sk = std::sqrt((1.0 - c[i][k]) * (1.0 + c[i][k]));
  const double rho = std::clamp(std::fma(-c[i][j], c[i][k], c[j][k]) / (sj * sk), -1.0, 1.0);
  const Conditional f(Affine{h[j] / sj, c[i][j] / sj}, Affine{h[k] / sk, c[i][k] / sk}, rho);
  return integrateConditional(f, -kInf, h[i]);
}

}  // namespace

double trivariateNormalCdf(double h1, double h2, double h3, double r12, double r13, double r23) {
  requireNotNan(h1, "h1");
  requireNotNan(h2, "h2");
  requireNotNan(h3, "h3");
  requireNotNan(r12, "r12");
  requireNotNan(r13, "r13");
  requireNotNan(r23, "r23");
  requireCorrelation(r12, "r12");
  requireCorrelation(r13, "r13");
  requireCorrelation(r23, "r23");
  requirePositiveSemiDefinite(r12, r13, r23);
  // + 0.0 turns -0 into +0, so that the computation cannot depend on the sign of a zero.
  const Limits h = {h1 + 0.0, h2 + 0.0, h3 + 0.0};
  r12 = negligibleAsZero(r12);
  r13 = negligibleAsZero(r13);
  r23 = negligibleAsZero(r23);
  const Correlations c = {
      {{1.0, r12 + 0.0, r13 + 0.0}, {r12 + 0.0, 1.0, r23 + 0.0}, {r13 + 0.0, r23 + 0.0, 1.0}}};
  if (std::min({h[0], h[1], h[2]}) <= -kDecidedLimit) return 0.0;
  // Variables with h >= 50 (+inf) are dropped.
  std::array<int, 3> active{};
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    if (h[i] < kDecidedLimit) active[n++] = i;
  }
  if (n == 0) return 1.0;
  if (n == 1) return normalCdf(h[active[0]]);
  if (n == 2) return bivariateNormalCdf(h[active[0]], h[active[1]], c[active[0]][active[1]]);
  const auto [canonical_h, canonical_c] = canonical(h, c);
  return std::clamp(threeVariables(canonical_h, canonical_c), 0.0, 1.0);
}

}  // namespace mmrel
