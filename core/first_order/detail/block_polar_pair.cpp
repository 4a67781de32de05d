#include "mmrel/core/first_order/detail/block_polar_pair.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>

#include <boost/math/quadrature/gauss.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "mmrel/core/base/detail/parallel.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel::detail {

namespace {

// A Gauss-Legendre rule on [-1, 1] (Boost's abscissae and weights, mirrored).
struct GaussRule {
  std::vector<double> x, w;
};

template <unsigned N>
GaussRule makeGaussRule() {
  using G = boost::math::quadrature::gauss<double, N>;
  GaussRule rule;
  for (std::size_t i = 0; i < G::abscissa().size(); ++i) {
    const double x = G::abscissa()[i], w = G::weights()[i];
    rule.x.push_back(x);
    rule.w.push_back(w);
    if (x > 0.0) {
      rule.x.push_back(-x);
      rule.w.push_back(w);
    }
  }
  return rule;
}

// The rules in cos(theta) of the hemispheres, one per level.
const GaussRule& levelRule(int level) {
  static const std::array<GaussRule, 8> rules = {
      makeGaussRule<4>(),  makeGaussRule<6>(),  makeGaussRule<8>(),  makeGaussRule<12>(),
      makeGaussRule<16>(), makeGaussRule<20>(), makeGaussRule<24>(), makeGaussRule<32>()};
  const auto& levels = BlockPolarPair::levels();
  const auto at = std::find(levels.begin(), levels.end(), level);
  return rules[static_cast<std::size_t>(at - levels.begin())];
}

// The ray rule: 30 Gauss-Legendre nodes per panel, and the window's depth: rays whose exponent exceeds
// the smallest by more than kWindow carry less than e^-45 of the half's mass.
constexpr double kWindow = 45.0;
const GaussRule& rayRule() {
  static const GaussRule rule = makeGaussRule<30>();
  return rule;
}

// int over {rho_1 >= rho_2 >= 1} of rho_1^2 rho_2^2 exp(-(a rho_1^2 + 2 b rho_1 rho_2 + c rho_2^2) / 2).
// A ray rho_1 = t rho_2 meets the edge rho_2 = 1 at t >= 1; along it the radial integral is closed form,
// int_1^inf r^5 exp(-r^2 Q / 2) dr = (8 / Q^3) e^-x (1 + x + x^2 / 2) with x = Q(t) / 2, Q(t) = a t^2 +
// 2 b t + c. With t = t* + w tan(beta) (t* = -b / a, w = sqrt(det) / a) x = x* / cos^2(beta), x* = det /
// (2a), and the half is 8 a^2 det^-5/2 int (t* cos + w sin)^2 cos^2 e^-x (1 + x + x^2 / 2) dbeta over
// beta from the corner's atan((1 - t*) / w) to pi / 2: a smooth integrand (split at its peak beta = 0
// when that lies inside), cut where x exceeds its least value by kWindow.
double quadrantHalf(double a, double b, double c) {
  const double det = a * c - b * b, t_star = -b / a, w = std::sqrt(det) / a, x_star = 0.5 * det / a;
  const double corner = std::atan((1.0 - t_star) / w);
  const double x_least = corner > 0.0 ? x_star / (std::cos(corner) * std::cos(corner)) : x_star;
  const double end = std::acos(std::sqrt(x_star / (x_least + kWindow)));
  const GaussRule& rule = rayRule();
  auto panel = [&](double from, double to) {
    const double mid = 0.5 * (from + to), half = 0.5 * (to - from);
    double sum = 0.0;
    for (std::size_t i = 0; i < rule.x.size(); ++i) {
      const double beta = mid + half * rule.x[i], cosine = std::cos(beta);
      const double x = x_star / (cosine * cosine), u = t_star * cosine + w * std::sin(beta);
      sum += rule.w[i] * u * u * cosine * cosine * std::exp(-x) * (1.0 + x * (1.0 + 0.5 * x));
    }
    return sum * half;
  };
  const double sum = corner < 0.0 ? panel(corner, 0.0) + panel(0.0, end) : panel(corner, end);
  return 8.0 * a * a * std::pow(det, -2.5) * sum;
}

// An orthonormal pair spanning the plane normal to the unit vector n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> tangentBasis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d seed = std::abs(n[0]) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = (seed - seed.dot(n) * n).normalized();
  return {x, n.cross(x)};
}

}  // namespace

// A local maximum of a function on the sphere: its direction and log value, and the principal curvatures
// there (the eigenvalues of minus the Hessian in tangent coordinates, ascending, zero where not concave)
// with their tangent directions.
struct BlockPolarPair::Peak {
  Eigen::Vector3d direction;
  double log_value = -std::numeric_limits<double>::infinity();
  Eigen::Vector2d curvature = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector3d, 2> axes;
};

namespace {

using SphereFunction = std::function<double(const Eigen::Vector3d&)>;

// g near v in the tangent coordinates (s, t) of tangentBasis(v), by central differences of step h.
struct LocalQuadratic {
  Eigen::Vector2d gradient;
  Eigen::Matrix2d minus_hessian;
  std::pair<Eigen::Vector3d, Eigen::Vector3d> basis;
};
LocalQuadratic localQuadratic(const SphereFunction& g, const Eigen::Vector3d& v, double value, double h) {
  LocalQuadratic q;
  q.basis = tangentBasis(v);
  const Eigen::Vector3d& x = q.basis.first;  // not a structured binding: clang 14 cannot capture one
  const Eigen::Vector3d& y = q.basis.second;
  auto at = [&](double s, double t) { return g((v + s * x + t * y).normalized()); };
  const double px = at(h, 0), mx = at(-h, 0), py = at(0, h), my = at(0, -h);
  const double mixed = -(at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4 * h * h);
  q.gradient << (px - mx) / (2 * h), (py - my) / (2 * h);
  q.minus_hessian << -(px - 2 * value + mx) / (h * h), mixed, mixed, -(py - 2 * value + my) / (h * h);
  return q;
}

// Newton's method on the sphere with a finite-difference gradient and Hessian in tangent coordinates,
// the step bounded and backtracked; the difference step follows the peak's width.
template <class Peak>
Peak maximizeOnSphere(const SphereFunction& g, Eigen::Vector3d v) {
  double value = g(v), step = 0.05;
  LocalQuadratic q = localQuadratic(g, v, value, step);
  for (int iteration = 0; iteration < 12 && q.gradient.allFinite() && q.minus_hessian.allFinite();
       ++iteration) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(q.minus_hessian);
    Eigen::Vector2d move = eig.eigenvalues()[0] > 0.0
                               ? Eigen::Vector2d(q.minus_hessian.ldlt().solve(q.gradient))
                               : Eigen::Vector2d(q.gradient.normalized() * step);
    if (move.norm() > 0.5) move *= 0.5 / move.norm();
    const double width = 1.0 / std::sqrt(std::max(eig.eigenvalues()[1], 1e-6));
    step = std::clamp(0.3 * width, 1e-4, 0.05);
    double accepted = value;
    Eigen::Vector3d next = v;
    for (int halving = 0; halving < 6; ++halving, move *= 0.5) {
      next = (v + move[0] * q.basis.first + move[1] * q.basis.second).normalized();
      accepted = g(next);
      if (accepted > value) break;
    }
    if (!(accepted > value)) break;
    v = next;
    value = accepted;
    q = localQuadratic(g, v, value, step);
    if (move.norm() < 1e-3 * width) break;
  }
  Peak peak;
  peak.direction = v;
  peak.log_value = value;
  peak.axes = {q.basis.first, q.basis.second};
  if (q.minus_hessian.allFinite()) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(q.minus_hessian);
    peak.curvature = eig.eigenvalues().cwiseMax(0.0);
    for (int k = 0; k < 2; ++k)
      peak.axes[static_cast<std::size_t>(k)] =
          eig.eigenvectors()(0, k) * q.basis.first + eig.eigenvectors()(1, k) * q.basis.second;
  }
  return peak;
}

// A product rule on the hemisphere around `pole`, stretched along the tangent axes (x, y) by (tau_x,
// tau_y) <= 1 to draw its nodes toward a sharp peak at the pole. In stereographic coordinates from the
// pole, X = tan(theta / 2) (cos phi, sin phi) and the hemisphere is |X| <= 1, with d omega = 4 dX /
// (1 + |X|^2)^2. The rule takes X = (tau_x r' cos phi, tau_y r' sin phi): the trapezoid rule over 2 level
// azimuths phi and, along each, Gauss-Legendre over `level` nodes in u = cos(theta') = (1 - r'^2) / (1 +
// r'^2) up to the equator's r'; then d omega = tau_x tau_y (1 + r'^2)^2 / (1 + |X|^2)^2 du dphi. Equal
// stretches are a conformal dilation of the sphere, and no stretch is the plain product rule.
template <class Visit>
void hemisphereRule(int level, const Eigen::Vector3d& pole, const std::array<Eigen::Vector3d, 2>& axes,
                    const Eigen::Vector2d& tau, Visit&& visit) {
  const GaussRule& rule = levelRule(level);
  const int azimuths = 2 * level;
  for (int j = 0; j < azimuths; ++j) {
    const double phi = 2.0 * kPi * (j + 0.5) / azimuths, c = std::cos(phi), s = std::sin(phi);
    const double stretch = std::hypot(tau[0] * c, tau[1] * s);  // |X| = stretch r'
    const double edge = 1.0 / stretch, low = (1.0 - edge * edge) / (1.0 + edge * edge);
    const double mid = 0.5 * (1.0 + low), half = 0.5 * (1.0 - low);
    for (std::size_t i = 0; i < rule.x.size(); ++i) {
      const double u = mid + half * rule.x[i];
      const double r_prime2 = (1.0 - u) / (1.0 + u), x2 = stretch * stretch * r_prime2;
      const double weight = rule.w[i] * half * tau[0] * tau[1] * std::pow((1.0 + r_prime2) / (1.0 + x2), 2) *
                            2.0 * kPi / azimuths;
      // X = r' (tau_x c, tau_y s); the point is ((1 - |X|^2) pole + 2 X) / (1 + |X|^2).
      const double r_prime = std::sqrt(r_prime2);
      const Eigen::Vector3d tangent = r_prime * (tau[0] * c * axes[0] + tau[1] * s * axes[1]);
      visit(Eigen::Vector3d(((1.0 - x2) * pole + 2.0 * tangent) / (1.0 + x2)), weight);
    }
  }
}

// The peak's width along a tangent axis: a third of the distance (the larger of the two sides) at which
// log g has dropped by 4.5, which is the standard deviation for a Gaussian peak and wider for a peak
// with heavy flanks (an inner peak is a mixture over the outer radius of peaks of different widths).
double peakWidth(const SphereFunction& g, const Eigen::Vector3d& pole, double log_top,
                 const Eigen::Vector3d& axis, double curvature) {
  constexpr double kDrop = 4.5, kFar = 0.5 * kPi;
  double widest = 0.0;
  for (double side : {1.0, -1.0}) {
    auto dropped = [&](double t) {
      return !(g((pole + side * std::tan(t) * axis).normalized()) > log_top - kDrop);
    };
    double inside = 0.0, outside = std::min(kFar, curvature > 0.0 ? 3.0 / std::sqrt(curvature) : kFar);
    while (!dropped(outside) && outside < kFar) {
      inside = outside;
      outside = std::min(kFar, 2.0 * outside);
    }
    if (!dropped(outside)) return kFar;
    for (int i = 0; i < 6; ++i) {
      const double mid = 0.5 * (inside + outside);
      (dropped(mid) ? outside : inside) = mid;
    }
    widest = std::max(widest, outside);
  }
  return widest / 3.0;
}

// The stretch that gives a peak of width w a width of about 1 / kSpread in theta' (none for broad peaks).
constexpr double kSpread = 2.5;
Eigen::Vector2d dilations(const SphereFunction& g, const BlockPolarPair::Peak& peak) {
  Eigen::Vector2d tau;
  for (int k = 0; k < 2; ++k) {
    const double w = peakWidth(g, peak.direction, peak.log_value, peak.axes[static_cast<std::size_t>(k)],
                               peak.curvature[k]);
    tau[k] = std::min(1.0, kSpread * w);
  }
  return tau;
}

}  // namespace

const std::vector<int>& BlockPolarPair::levels() {
  static const std::vector<int> levels = {4, 6, 8, 12, 16, 20, 24, 32};
  return levels;
}

double BlockPolarPair::evaluationsAt(int level) {
  return 4.0 * std::pow(level, 4);
}

std::optional<BlockPolarPair> BlockPolarPair::make(const Eigen::MatrixXd& covariance, double delta) {
  BlockPolarPair pair;
  pair.delta_ = delta;
  pair.f1_ = Eigen::LLT<Eigen::Matrix3d>(covariance.block<3, 3>(0, 0)).matrixL();
  pair.f2_ = Eigen::LLT<Eigen::Matrix3d>(covariance.block<3, 3>(3, 3)).matrixL();
  pair.r_ = pair.f1_.triangularView<Eigen::Lower>().solve(
      pair.f2_.triangularView<Eigen::Lower>().solve(covariance.block<3, 3>(3, 0)).transpose());
  const Eigen::JacobiSVD<Eigen::Matrix3d> canonical(pair.r_);
  if (!(canonical.singularValues()[0] < 1.0 - 1e-6)) return std::nullopt;
  Eigen::Matrix<double, 6, 6> whitened = Eigen::Matrix<double, 6, 6>::Identity();
  whitened.topRightCorner<3, 3>() = pair.r_;
  whitened.bottomLeftCorner<3, 3>() = pair.r_.transpose();
  const Eigen::Matrix<double, 6, 6> inverse = whitened.inverse();
  pair.o11_ = inverse.topLeftCorner<3, 3>();
  pair.o12_ = inverse.topRightCorner<3, 3>();
  pair.o22_ = inverse.bottomRightCorner<3, 3>();
  // det W = prod_k (1 - s_k^2) over the canonical correlations s_k.
  const double det = (1.0 - canonical.singularValues().array().square()).prod();
  pair.prefactor_ = std::pow(2.0 * kPi, -3.0) / std::sqrt(det);
  pair.axis1_ = Eigen::JacobiSVD<Eigen::Matrix3d>(pair.f1_, Eigen::ComputeFullV).matrixV().col(0);
  pair.axis2_ = Eigen::JacobiSVD<Eigen::Matrix3d>(pair.f2_, Eigen::ComputeFullV).matrixV().col(0);
  pair.placeOuterRule();
  return pair;
}

// The density over S^2 x S^2 of the directions, integrated over the radii of the event: with d_b =
// delta / |F_b v_b| and K = D V' W^-1 V D (the quadrant scaled to [1, inf)^2), (2 pi)^-3 det(W)^-1/2
// (d_1 d_2)^3 times the two halves of the quadrant.
double BlockPolarPair::integrand(const Eigen::Vector3d& v1, const Eigen::Vector3d& v2) const {
  const double d1 = delta_ / (f1_ * v1).norm(), d2 = delta_ / (f2_ * v2).norm();
  const double a = d1 * d1 * v1.dot(o11_ * v1), b = d1 * d2 * v1.dot(o12_ * v2),
               c = d2 * d2 * v2.dot(o22_ * v2);
  return prefactor_ * std::pow(d1 * d2, 3) * (quadrantHalf(a, b, c) + quadrantHalf(c, b, a));
}

// The peak over v_2 given v_1: started from the conditional mean's direction R' v_1, its opposite and
// block 2's axis, whichever is highest.
BlockPolarPair::Peak BlockPolarPair::innerPeak(const Eigen::Vector3d& v1) const {
  const SphereFunction g = [&](const Eigen::Vector3d& v2) { return std::log(integrand(v1, v2)); };
  const Eigen::Vector3d mean = r_.transpose() * v1;
  Eigen::Vector3d start = axis2_;
  double best = g(start);
  for (const Eigen::Vector3d& candidate :
       {Eigen::Vector3d(mean), Eigen::Vector3d(-mean), Eigen::Vector3d(-axis2_)}) {
    if (!(candidate.norm() > 1e-12)) continue;
    const double value = g(candidate.normalized());
    if (value > best) {
      best = value;
      start = candidate.normalized();
    }
  }
  return maximizeOnSphere<Peak>(g, start);
}

// The Laplace estimate of the inner integral's log: log f(v_1, v_2*) - log det / 2.
double BlockPolarPair::profile(const Eigen::Vector3d& v1) const {
  const Peak inner = innerPeak(v1);
  const double det = inner.curvature.prod();
  return inner.log_value - (det > 0.0 ? 0.5 * std::log(det) : 0.0);
}

// The outer hemisphere around the profile's peak over v_1, stretched by that peak's widths.
void BlockPolarPair::placeOuterRule() {
  const SphereFunction g = [&](const Eigen::Vector3d& v1) { return profile(v1); };
  const Peak outer = maximizeOnSphere<Peak>(g, axis1_);
  outer_pole_ = outer.direction;
  outer_axes_ = outer.axes;
  outer_stretch_ = dilations(g, outer);
}

// The inner sphere as two hemispheres, around the peak and around its opposite, each with its own
// dilation: a pair with weak correlation has a second peak near the opposite direction (exactly there
// when independent), and a single dilated rule would leave it between sparse nodes.
double BlockPolarPair::innerIntegral(const Eigen::Vector3d& v1, int nodes, std::size_t& evaluations) const {
  const Peak peak = innerPeak(v1);
  const SphereFunction g = [&](const Eigen::Vector3d& v2) { return std::log(integrand(v1, v2)); };
  const Peak opposite = maximizeOnSphere<Peak>(g, -peak.direction);
  const bool near = opposite.direction.dot(-peak.direction) > std::cos(0.25 * kPi);
  double sum = 0.0;
  auto add = [&](const Eigen::Vector3d& v2, double w) {
    sum += w * integrand(v1, v2);
    ++evaluations;
  };
  hemisphereRule(nodes, peak.direction, peak.axes, dilations(g, peak), add);
  // The opposite hemisphere's pole is -peak: the opposite peak's axes are carried into its tangent plane.
  const Eigen::Vector3d pole = -peak.direction;
  if (!near) {
    const auto [x, y] = tangentBasis(pole);
    hemisphereRule(nodes, pole, {x, y}, Eigen::Vector2d(1.0, 1.0), add);
    return sum;
  }
  const Eigen::Vector3d x = (opposite.axes[0] - opposite.axes[0].dot(pole) * pole).normalized();
  hemisphereRule(nodes, pole, {x, pole.cross(x)}, dilations(g, opposite), add);
  return sum;
}

std::pair<double, std::size_t> BlockPolarPair::integrate(int nodes) const {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> weights;
  hemisphereRule(nodes, outer_pole_, outer_axes_, outer_stretch_, [&](const Eigen::Vector3d& v1, double w) {
    points.push_back(v1);
    weights.push_back(w);
  });
  std::vector<double> parts(points.size());
  std::vector<std::size_t> counts(points.size(), 0);
  detail::parallelFor(points.size(), [&](std::size_t i) {
    parts[i] = weights[i] * innerIntegral(points[i], nodes, counts[i]);
  });
  double total = 0.0;  // in node order: the same sum for any thread count
  std::size_t evaluations = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    total += parts[i];
    evaluations += counts[i];
  }
  return {2.0 * total, evaluations};  // two hemispheres
}

}  // namespace mmrel::detail
