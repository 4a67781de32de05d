#include "mmrel/core/normal/bivariate_normal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <utility>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/detail/adaptive_kronrod.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel {

namespace {

constexpr double kTwoPi = 6.28318530717958647692528676655900577;
constexpr double kSqrtTwoPi = 2.50662827463100050241576528481104525;
constexpr double kLogSqrtTwoPi = 0.918938533204672741780329736405617640;

// Beyond +-50 a limit decides the value: Phi(-50) = 2e-545 is 0 in double.
constexpr double kDecidedLimit = 50.0;
// Genz's formula is accurate to ~1e-16 absolute, so to 1e-13 relative at and above this value.
constexpr double kGenzFloor = 1e-3;

// ---------------------------------------------------------------------------------------------------
// Genz's Drezner-Wesolowsky formula (absolute accuracy).

// Gauss-Legendre rules on [-1, 1]: the positive nodes and their weights (each node is used as +-x).
struct NodeWeight {
  double x, w;
};
constexpr std::array<NodeWeight, 3> kLegendre6 = {{{0.93246951420315202781, 0.17132449237917034504},
                                                   {0.66120938646626451366, 0.36076157304813860757},
                                                   {0.23861918608319690863, 0.46791393457269104739}}};
constexpr std::array<NodeWeight, 6> kLegendre12 = {{{0.98156063424671925069, 0.047175336386511827195},
                                                    {0.90411725637047485668, 0.10693932599531843096},
                                                    {0.76990267419430468704, 0.16007832854334622633},
                                                    {0.58731795428661744730, 0.20316742672306592175},
                                                    {0.36783149899818019375, 0.23349253653835480876},
                                                    {0.12523340851146891547, 0.24914704581340278500}}};
constexpr std::array<NodeWeight, 10> kLegendre20 = {{{0.99312859918509492479, 0.017614007139152118312},
                                                     {0.96397192727791379127, 0.040601429800386941331},
                                                     {0.91223442825132590587, 0.062672048334109063570},
                                                     {0.83911697182221882339, 0.083276741576704748725},
                                                     {0.74633190646015079261, 0.10193011981724043504},
                                                     {0.63605368072651502545, 0.11819453196151841731},
                                                     {0.51086700195082709800, 0.13168863844917662690},
                                                     {0.37370608871541956067, 0.14209610931838205133},
                                                     {0.22778585114164507808, 0.14917298647260374679},
                                                     {0.076526521133497333755, 0.15275338713072585070}}};

std::span<const NodeWeight> legendreRule(double abs_rho) {
  if (abs_rho < 0.3) return kLegendre6;
  if (abs_rho < 0.75) return kLegendre12;
  return kLegendre20;
}

// P(X > dh, Y > dk) for finite dh, dk and 0 < |r| < 1, after Genz's BVND.
double genzUpperOrthant(double dh, double dk, double r) {
  const std::span<const NodeWeight> rule = legendreRule(std::fabs(r));
  double h = dh, k = dk, hk = h * k;
  if (std::fabs(r) < 0.925) {
    // Phi2 = Phi(-h) Phi(-k) + 1/(2 pi) int_0^{asin r} exp(-(h^2 - 2 h k sin t + k^2) / (2 cos^2 t)) dt.
    const double hs = 0.5 * (h * h + k * k);
    const double half_angle = 0.5 * std::asin(r);
    double sum = 0.0;
    for (const NodeWeight& node : rule) {
      for (double t : {1.0 - node.x, 1.0 + node.x}) {
        const double sn = std::sin(half_angle * t);
        sum += node.w * std::exp((sn * hk - hs) / ((1.0 - sn) * (1.0 + sn)));
      }
    }
    return sum * half_angle / kTwoPi + normalCdf(-h) * normalCdf(-k);
  }
  // |r| near 1: Drezner-Wesolowsky's expansion about r = +-1 with Genz's correction integral.
  if (r < 0.0) {
    k = -k;
    hk = -hk;
  }
  const double as = (1.0 - r) * (1.0 + r);
  double a = std::sqrt(as);
  const double bs = (h - k) * (h - k);
  const double c = (4.0 - hk) / 8.0;
  const double d = (12.0 - hk) / 16.0;
  double bvn = 0.0;
  const double exponent = -0.5 * (bs / as + hk);
  if (exponent > -100.0) {
    bvn = a * std::exp(exponent) * (1.0 - c * (bs - as) * (1.0 - d * bs / 5.0) / 3.0 + c * d * as * as / 5.0);
  }
  if (hk > -100.0) {
    const double b = std::sqrt(bs);
    bvn -= std::exp(-0.5 * hk) * kSqrtTwoPi * normalCdf(-b / a) * b *
           (1.0 - c * bs * (1.0 - d * bs / 5.0) / 3.0);
  }
  a *= 0.5;
  for (const NodeWeight& node : rule) {
    for (double t : {1.0 - node.x, 1.0 + node.x}) {
      const double xs = (a * t) * (a * t);
      const double e = -0.5 * (bs / xs + hk);
      if (e > -100.0) {
        const double rs = std::sqrt(1.0 - xs);
        const double sp = 1.0 + c * xs * (1.0 + d * xs);
        const double ep = std::exp(-0.5 * hk * xs / ((1.0 + rs) * (1.0 + rs))) / rs;
        bvn += a * node.w * std::exp(e) * (ep - sp);
      }
    }
  }
  bvn = -bvn / kTwoPi;
  if (r > 0.0) return bvn + normalCdf(-std::max(h, k));
  bvn = -bvn;
  if (k > h) bvn += h < 0.0 ? normalCdf(k) - normalCdf(h) : normalCdf(-h) - normalCdf(-k);
  return bvn;
}

// ---------------------------------------------------------------------------------------------------
// The conditional form (relative accuracy).

// Pieces of the adaptive quadrature (adaptive_kronrod.hpp): 1344 evaluations at most; typical use needs 2 to
// 12 pieces.
constexpr std::size_t kMaxKronrodPieces = 64;

// Relative tolerance on the Kronrod error estimates: above the rounding noise of the integrands (1e-14),
// and as |K21 - G10| overstates the error of K21 by orders of magnitude, the results are ~1e-15.
constexpr double kQuadratureTolerance = 1e-12;

// Phi(z) = phi(z) / |z| * (1 + s) for z <= -35: s, the asymptotic series sum_n (-1)^n (2n-1)!! / z^(2n)
// (its 11th term is below 1e-21 at |z| = 35).
constexpr double kSeriesLimit = -35.0;
double millsSeriesRest(double z) {
  const double t = 1.0 / (z * z);
  double term = 1.0, sum = 0.0;
  for (int n = 1; n <= 10; ++n) {
    term *= -(2.0 * n - 1.0) * t;
    sum += term;
  }
  return sum;
}

// log Phi(z) to ~1e-16 absolute (relative to max(1, z^2)) for every finite z.
double logPhi(double z) {
  if (z > 0.0) return std::log1p(-normalCdf(-z));
  if (z > kSeriesLimit) return std::log(normalCdf(z));
  return -0.5 * z * z - std::log(-z) - kLogSqrtTwoPi + std::log1p(millsSeriesRest(z));
}

// M(z) = phi(z) / Phi(z) = d log Phi / dz, and z + M(z) (> 0), for the peak search.
struct Mills {
  double m, z_plus_m;
};
Mills inverseMills(double z) {
  if (z > kSeriesLimit) {
    const double m = normalPdf(z) / normalCdf(z);
    return {m, z + m};
  }
  // M = -z / (1 + s), z + M = -z s / (1 + s) without cancellation.
  const double s = millsSeriesRest(z);
  return {-z / (1.0 + s), -z * s / (1.0 + s)};
}

// Phi(z0 + dz) / Phi(z0) with the digits kept: a quotient of Phi values in the normal range, and in the
// far tail the difference of the logs written out, (z^2 - z0^2) / 2 as dz (2 z0 + dz) / 2.
class PhiRatio {
 public:
  explicit PhiRatio(double z0)
      : z0_(z0),
        tail_(z0 <= kSeriesLimit),
        phi0_(tail_ ? 0.0 : normalCdf(z0)),
        log_phi0_(logPhi(z0)),
        log1p_s0_(tail_ ? std::log1p(millsSeriesRest(z0)) : 0.0) {}

  double operator()(double dz) const {
    const double z = z0_ + dz;
    const bool tail = z <= kSeriesLimit;
    if (!tail && !tail_) return normalCdf(z) / phi0_;
    if (tail && tail_) {
      return std::exp(-0.5 * dz * (2.0 * z0_ + dz) - std::log1p(dz / z0_) + std::log1p(millsSeriesRest(z)) -
                      log1p_s0_);
    }
    return std::exp(logPhi(z) - log_phi0_);
  }

  /// Phi(z0) itself.
  double phi0() const { return tail_ ? std::exp(log_phi0_) : phi0_; }

 private:
  double z0_;
  bool tail_;
  double phi0_, log_phi0_, log1p_s0_;
};

// Phi2(m, n; rho) for m <= n, 0 < |rho| < 1, |m|, |n| < 50, as int_{-inf}^{m} f with
// f(x) = phi(x) Phi(z(x)), z(x) = (n - rho x) / s. L = log f is concave with L'' <= -1, so f has one peak
// x0 (at m or left of it) and L(x0 - d) <= L(x0) - d^2 / 2. The integral is taken over the region where
// L > L(x0) - kDrop, of f(x) / f(x0) (formed from x - x0 so no digits cancel), and multiplied by f(x0);
// the part left out is below exp(-kDrop) of the whole.
double conditionalIntegral(double m, double n, double rho) {
  constexpr double kDrop = 46.0;  // exp(-46) = 1e-20
  const double s = std::sqrt((1.0 - rho) * (1.0 + rho));
  const double a = n / s, b = rho / s;  // z(x) = a - b x
  auto z = [&](double x) { return std::fma(-b, x, a); };
  auto slope = [&](double x, const Mills& mills) { return -x - b * mills.m; };
  auto curvature = [&](const Mills& mills) { return -1.0 - b * b * mills.m * mills.z_plus_m; };

  // The peak x0: L'(m) >= 0 puts it at m; else L' has its root in [m + L'(m), m] (L'' <= -1).
  double x0 = m;
  Mills mills = inverseMills(z(m));
  double g = slope(m, mills);
  double width = 1.0 / std::sqrt(-curvature(mills));
  if (g < 0.0) {
    double lo = m + g, hi = m;
    for (int iter = 0; iter < 60; ++iter) {
      if (g > 0.0) {
        lo = x0;
      } else {
        hi = x0;
      }
      const double c = curvature(mills);
      width = 1.0 / std::sqrt(-c);
      double next = x0 - g / c;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = std::fabs(next - x0) < 1e-3 * width || hi - lo < 1e-3 * width;
      x0 = next;
      if (done) break;
      mills = inverseMills(z(x0));
      g = slope(x0, mills);
    }
    g = 0.0;
  }
  // z(x0) in extended precision: in double, n - rho x0 can cancel and s carries a rounding, an error of
  // a few ulp of z0 that Phi(z0) would amplify by |z0| M(z0) ~ z0^2 (2e-13 at z0 = -30). The integrand
  // is relative to the double z0; Phi(z0) is corrected to first order for the rest.
  const long double s_long = std::sqrt((1.0L - rho) * (1.0L + rho));
  const long double z0_long = (n - static_cast<long double>(rho) * x0) / s_long;
  const double z0 = static_cast<double>(z0_long);
  const PhiRatio ratio(z0);
  const double phi_z0 = ratio.phi0() * (1.0 + inverseMills(z0).m * static_cast<double>(z0_long - z0));
  // f(x0 + d) / f(x0) as a function of the offset d: quadrature nodes in x near |x| = 37 would carry
  // rounding errors of 4e-15, which the integrand's slope of 37 would turn into 1e-13.
  auto relative = [&](double d) { return std::exp(-0.5 * d * (2.0 * x0 + d)) * ratio(-b * d); };

  // Where the integrand has fallen by kDrop: a step guessed from the local shape, doubled until it is
  // far enough; d = sqrt(2 kDrop) always is.
  const double max_step = std::sqrt(2.0 * kDrop);
  const double first_step = std::min(max_step, g > 0.0 ? std::min(kDrop / g, 6.0 * width) : 6.0 * width);
  auto reach = [&](double direction) {
    double d = first_step;
    while (d < max_step && relative(direction * d) > std::exp(-kDrop)) d = std::min(max_step, 2.0 * d);
    return direction * d;
  };
  // Pieces: the range, split at the peak and around the step of Phi(z(x)) (z = 0 at x = n / rho, over a
  // length s / |rho|), which for rho < 0 can cut the integrand off far from its peak.
  const double left = reach(-1.0), right = x0 < m ? std::min(m - x0, reach(1.0)) : 0.0;
  std::array<double, 8> points{left};
  std::size_t count = 1;
  auto add = [&](double p) {  // keeps points[0, count) ascending; p >= left
    std::size_t i = count++;
    for (; i > 0 && points[i - 1] > p; --i) points[i] = points[i - 1];
    points[i] = p;
  };
  add(0.0);
  add(right);
  const double step_at = n / rho - x0, step_length = s / std::fabs(rho);
  for (double c : {-8.0, -2.0, 0.0, 2.0, 8.0}) {
    const double p = step_at + c * step_length;
    if (p > left && p < right) add(p);
  }
  const double integral = detail::adaptiveKronrod<kMaxKronrodPieces>(
      relative, std::span<const double>(points.data(), count), kQuadratureTolerance);
  return normalPdf(x0) * phi_z0 * integral;
}

// P(lo < X <= hi) for lo < hi, without cancellation: a difference of tails when the interval is long,
// else the integral of phi over it relative to phi at its point c nearest 0, in the offset from c.
double intervalProbability(double lo, double hi) {
  if (hi - lo > 1.0) {
    if (lo >= 0.0) return normalSf(lo) - normalSf(hi);
    if (hi <= 0.0) return normalCdf(hi) - normalCdf(lo);
    return (1.0 - normalCdf(lo)) - normalSf(hi);  // at least P(0 < X < 1) = 0.34
  }
  const double c = lo > 0.0 ? lo : (hi < 0.0 ? hi : 0.0);
  auto relative = [c](double d) { return std::exp(-0.5 * d * (2.0 * c + d)); };  // phi(c + d) / phi(c)
  const std::array<double, 2> points{lo - c, hi - c};
  return normalPdf(c) * detail::adaptiveKronrod<kMaxKronrodPieces>(relative, points, kQuadratureTolerance);
}

void requireNotNan(double value, const char* name) {
  if (std::isnan(value)) {
    throw InputError(std::string("bivariateNormalCdf: ") + name + " must not be NaN, got " +
                     formatValue(value));
  }
}

}  // namespace

double bivariateNormalCdf(double h, double k, double rho) {
  requireNotNan(h, "h");
  requireNotNan(k, "k");
  requireNotNan(rho, "rho");
  if (std::fabs(rho) > 1.0) {
    throw InputError("bivariateNormalCdf: rho must be in [-1, 1], got " + formatValue(rho));
  }
  // Phi2 is symmetric; taking h <= k makes the computed value exactly symmetric too.
  if (h > k) std::swap(h, k);
  if (h <= -kDecidedLimit) return 0.0;
  if (k >= kDecidedLimit) return normalCdf(h);
  if (rho == 0.0) return normalCdf(h) * normalCdf(k);
  if (rho == 1.0) return normalCdf(h);
  if (rho == -1.0) return h <= -k ? 0.0 : intervalProbability(-k, h);  // P(-k <= X <= h)
  const double genz = std::clamp(genzUpperOrthant(-h, -k, rho), 0.0, 1.0);
  if (genz >= kGenzFloor) return genz;
  return conditionalIntegral(h, k, rho);
}

}  // namespace mmrel
