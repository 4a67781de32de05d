#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/form/form.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

using test::expectInputError;
using test::relativeError;

// Reference normal functions written independently of the library (std::erfc is accurate to a few ulp).
double upperTail(double x) {
  return 0.5 * std::erfc(x / std::sqrt(2.0));
}
double density(double x) {
  return std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi);
}

FunctionLimitState linearLimitState(const Eigen::VectorXd& a, double beta, bool with_gradient) {
  FunctionLimitState::Gradient gradient;
  if (with_gradient) gradient = [a](const Eigen::VectorXd&) { return Eigen::VectorXd(-a); };
  return FunctionLimitState(
      static_cast<int>(a.size()), [a, beta](const Eigen::VectorXd& u) { return beta - a.dot(u); }, gradient);
}

// g = beta - u_n + 0.5 sum kappa_i u_i^2 (Breitung's paraboloid), i < n.
FunctionLimitState paraboloid(const Eigen::VectorXd& kappa, double beta, bool with_gradient) {
  const int n = static_cast<int>(kappa.size()) + 1;
  FunctionLimitState::Gradient gradient;
  if (with_gradient) {
    gradient = [kappa, n](const Eigen::VectorXd& u) {
      Eigen::VectorXd g(n);
      g.head(n - 1) = kappa.cwiseProduct(u.head(n - 1));
      g[n - 1] = -1.0;
      return g;
    };
  }
  return FunctionLimitState(
      n,
      [kappa, beta, n](const Eigen::VectorXd& u) {
        return beta - u[n - 1] + 0.5 * (kappa.array() * u.head(n - 1).array().square()).sum();
      },
      gradient);
}

// sign * (|u - c e_1| - r): sign = +1 fails inside the ball, -1 outside.
FunctionLimitState ball(int n, double c, double r, double sign) {
  return FunctionLimitState(
      n,
      [c, r, sign](const Eigen::VectorXd& u) {
        Eigen::VectorXd x = u;
        x[0] -= c;
        return sign * (x.norm() - r);
      },
      [c, sign](const Eigen::VectorXd& u) {
        Eigen::VectorXd x = u;
        x[0] -= c;
        return Eigen::VectorXd(sign * x / x.norm());
      });
}

Eigen::VectorXd unitX(int n, double length) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  e[0] = length;
  return e;
}

TEST(Form, LinearLimitStateIsExact) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z;
  Eigen::VectorXd a(5);
  for (int i = 0; i < 5; ++i) a[i] = z(rng);
  a.normalize();
  const double beta = 3.7;
  for (bool with_gradient : {true, false}) {
    const FunctionLimitState ls = linearLimitState(a, beta, with_gradient);
    const Eigen::VectorXd start = Eigen::VectorXd::Constant(5, 0.3);
    const DesignPoint dp = designPoint(ls, start);
    ASSERT_TRUE(dp.converged) << dp.note;
    EXPECT_LT(relativeError(dp.pf_form, upperTail(beta)), 1e-12) << with_gradient;
    EXPECT_NEAR(dp.beta, beta, 1e-12);
    EXPECT_LT((dp.alpha - a).norm(), 1e-9);
    EXPECT_LT((dp.u - beta * a).norm(), 1e-9);
    ASSERT_EQ(dp.sorm.curvatures.size(), 4);
    // Exactly 0 with the analytic gradient; rounding of second differences of values otherwise.
    EXPECT_LT(dp.sorm.curvatures.cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_TRUE(dp.sorm.valid) << dp.sorm.note;
    for (double p : {dp.sorm.breitung, dp.sorm.hohenbichler, dp.sorm.tvedt}) {
      EXPECT_LT(relativeError(p, upperTail(beta)), 1e-5);
    }
    EXPECT_TRUE(dp.local_minimum);

    // The mirror restart converges back to the same point: one design point.
    const FormResult r = form(ls, {start});
    ASSERT_EQ(r.design_points.size(), 1u);
    EXPECT_EQ(r.searches, 2);
    EXPECT_LT(relativeError(r.pf_single, upperTail(beta)), 1e-12);
    EXPECT_LT(relativeError(r.pf_multi, upperTail(beta)), 1e-12);
    EXPECT_FALSE(r.multi_is_upper_bound);
  }
}

TEST(Form, OriginInTheFailureDomainGivesANegativeBeta) {
  const Eigen::VectorXd a = Eigen::Vector3d(0, 0.6, 0.8);
  const DesignPoint dp = designPoint(linearLimitState(a, -1.2, true), Eigen::Vector3d(1, 1, 1));
  ASSERT_TRUE(dp.converged);
  EXPECT_NEAR(dp.beta, -1.2, 1e-12);
  EXPECT_LT((dp.alpha - a).norm(), 1e-12);
  EXPECT_LT(relativeError(dp.pf_form, upperTail(-1.2)), 1e-13);
}

TEST(Form, ParaboloidCurvaturesAreRecovered) {
  const Eigen::VectorXd kappa = Eigen::Vector3d(0.3, -0.1, 0.05);
  const double beta = 3.0;
  for (bool with_gradient : {true, false}) {
    const DesignPoint dp =
        designPoint(paraboloid(kappa, beta, with_gradient), Eigen::Vector4d(0.4, -0.3, 0.2, 1.0));
    ASSERT_TRUE(dp.converged) << dp.note;
    EXPECT_NEAR(dp.beta, beta, 1e-9);
    const Eigen::VectorXd expected = Eigen::Vector3d(-0.1, 0.05, 0.3);  // ascending
    ASSERT_EQ(dp.sorm.curvatures.size(), 3);
    EXPECT_LT((dp.sorm.curvatures - expected).cwiseAbs().maxCoeff(), 1e-5) << dp.sorm.curvatures.transpose();

    double breitung = upperTail(beta), hohenbichler = upperTail(beta);
    const double psi = density(beta) / upperTail(beta);
    for (double k : {0.3, -0.1, 0.05}) {
      breitung /= std::sqrt(1 + beta * k);
      hohenbichler /= std::sqrt(1 + psi * k);
    }
    EXPECT_LT(relativeError(dp.sorm.breitung, breitung), 1e-5);
    EXPECT_LT(relativeError(dp.sorm.hohenbichler, hohenbichler), 1e-5);
  }
}

// Tvedt's formula written directly with complex arithmetic (long double), as it is usually printed.
long double tvedtDirect(long double b, const std::vector<long double>& kappa) {
  const long double phi = std::exp(-0.5L * b * b) / std::sqrt(2.0L * 3.14159265358979323846264L);
  const long double tail = 0.5L * std::erfc(b / std::sqrt(2.0L));
  long double p1 = 1, p2 = 1;
  std::complex<long double> p3 = 1;
  for (long double k : kappa) {
    p1 /= std::sqrt(1 + b * k);
    p2 /= std::sqrt(1 + (b + 1) * k);
    p3 /= std::sqrt(std::complex<long double>(1 + b * k, k));
  }
  const long double t = b * tail - phi;
  return tail * p1 + t * (p1 - p2) + (b + 1) * t * (p1 - p3.real());
}

TEST(Sorm, TvedtMatchesTheDirectComplexFormula) {
  const std::vector<std::vector<long double>> curvature_sets = {
      {0.2}, {-0.1, 0.3}, {0.05, 0.05, -0.02, 0.4}, {1.5, -0.05}};
  for (double b : {1.0, 2.5, 3.9, 4.1, 6.0, 10.0}) {
    for (const auto& set : curvature_sets) {
      Eigen::VectorXd k(static_cast<Eigen::Index>(set.size()));
      for (std::size_t i = 0; i < set.size(); ++i)
        k[static_cast<Eigen::Index>(i)] = static_cast<double>(set[i]);
      if (((1.0 + b * k.array()) <= 0.0).any() || ((1.0 + (b + 1) * k.array()) <= 0.0).any()) continue;
      const SormResult s = sormProbabilities(b, k);
      const double direct = static_cast<double>(tvedtDirect(b, set));
      // The long double direct form loses ~log10(b^2 / curvature) digits to cancellation, still < 1e-12.
      EXPECT_LT(relativeError(s.tvedt, direct), 1e-11) << "beta " << b << " kappa " << k.transpose();
    }
  }
}

// P(u_2 >= b + k u_1^2 / 2) = int phi(x) Phi(-(b + k x^2 / 2)) dx, the exact paraboloid probability.
double paraboloidExact(double b, double k) {
  auto f = [&](double x) { return density(x) * upperTail(b + 0.5 * k * x * x); };
  const double inf = std::numeric_limits<double>::infinity();
  return boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, -inf, inf, 15, 1e-13);
}

TEST(Sorm, TvedtIsCloserThanBreitungOnAParabola) {
  for (double b : {2.0, 3.0, 4.0}) {
    for (double k : {-0.1, 0.1, 0.3, 1.0}) {
      const double exact = paraboloidExact(b, k);
      const DesignPoint dp =
          designPoint(paraboloid(Eigen::VectorXd::Constant(1, k), b, false), Eigen::Vector2d(0.5, 1));
      ASSERT_TRUE(dp.converged);
      ASSERT_TRUE(dp.sorm.valid) << dp.sorm.note;
      EXPECT_LT(relativeError(dp.sorm.tvedt, exact), relativeError(dp.sorm.breitung, exact)) << b << " " << k;
      EXPECT_LT(relativeError(dp.sorm.tvedt, exact), 0.02) << b << " " << k;  // Tvedt: ~1 % at most here
      EXPECT_LT(relativeError(dp.sorm.breitung, exact), relativeError(dp.pf_form, exact)) << b << " " << k;
    }
  }
}

TEST(Sorm, FailureInsideABall) {
  // The ball |u - c e_1| <= r: design point (c - r) e_1, curvatures +1/r (it bends away from the origin).
  const double c = 5.0, r = 2.0, beta = c - r;
  for (int n = 3; n <= 6; ++n) {
    const FunctionLimitState ls = ball(n, c, r, 1.0);
    Eigen::VectorXd start = Eigen::VectorXd::Constant(n, 0.7);
    start[0] = 2.0;
    const FormResult result = form(ls, {start});
    ASSERT_EQ(result.design_points.size(), 1u) << n;  // the mirror restart returns to the same point
    const DesignPoint& dp = result.design_points[0];
    EXPECT_LT((dp.u - unitX(n, beta)).norm(), 1e-8);
    EXPECT_NEAR(dp.beta, beta, 1e-10);
    EXPECT_LT((dp.sorm.curvatures.array() - 1.0 / r).abs().maxCoeff(), 1e-6)
        << dp.sorm.curvatures.transpose();
    ASSERT_TRUE(dp.sorm.valid);
    // P(noncentral chi-square_n(c^2) <= r^2).
    const double exact = boost::math::cdf(boost::math::non_central_chi_squared(n, c * c), r * r);
    // Positive curvatures: Breitung and Hohenbichler-Rackwitz (psi > beta) overestimate, by O(1 / beta)
    // relative; Tvedt's correction terms are negative; FORM is farthest.
    EXPECT_GT(dp.sorm.breitung, dp.sorm.hohenbichler);
    EXPECT_GT(dp.sorm.hohenbichler, dp.sorm.tvedt);
    EXPECT_GT(dp.sorm.tvedt, exact);
    EXPECT_LT(relativeError(dp.sorm.tvedt, exact), 0.3);
    EXPECT_LT(relativeError(dp.sorm.breitung, exact), relativeError(dp.pf_form, exact));
    EXPECT_NEAR(dp.sorm.breitung, upperTail(beta) * std::pow(1 + beta / r, -0.5 * (n - 1)), 1e-6 * exact);
  }
  // Breitung's relative error falls as beta grows (asymptotic in beta): c = 10 gives beta = 8.
  const int n = 4;
  const double exact_far = boost::math::cdf(boost::math::non_central_chi_squared(n, 100.0), r * r);
  const double exact_near = boost::math::cdf(boost::math::non_central_chi_squared(n, c * c), r * r);
  const SormResult far = sormProbabilities(8.0, Eigen::VectorXd::Constant(n - 1, 1.0 / r));
  const SormResult near = sormProbabilities(beta, Eigen::VectorXd::Constant(n - 1, 1.0 / r));
  EXPECT_LT(relativeError(far.breitung, exact_far), relativeError(near.breitung, exact_near));
}

TEST(Sorm, FailureOutsideABall) {
  // Failure outside |u - c e_1| = r with the origin inside: the near point -(r - c) e_1 is the design
  // point (curvatures -1/r), the far point (r + c) e_1 a maximum of |u| on the sphere, where
  // 1 + beta kappa = -c / r < 0.
  const double c = 2.0, r = 5.0;
  for (int n = 3; n <= 6; ++n) {
    const FunctionLimitState ls = ball(n, c, r, -1.0);
    // From a start on the axis every iterate stays on it, so the mirror restart reaches the far point (a
    // maximum repels the iteration from any other start).
    const FormResult result = form(ls, {unitX(n, -2.0)});
    ASSERT_EQ(result.design_points.size(), 2u) << n;
    const DesignPoint& near = result.design_points[0];
    const DesignPoint& far = result.design_points[1];
    EXPECT_LT((near.u - unitX(n, -(r - c))).norm(), 1e-12);
    EXPECT_LT((far.u - unitX(n, r + c)).norm(), 1e-12);
    EXPECT_LT((near.sorm.curvatures.array() + 1.0 / r).abs().maxCoeff(), 1e-6);
    EXPECT_LT((far.sorm.curvatures.array() + 1.0 / r).abs().maxCoeff(), 1e-6);
    EXPECT_TRUE(near.local_minimum);
    EXPECT_TRUE(near.sorm.valid) << near.sorm.note;
    EXPECT_FALSE(far.local_minimum);
    EXPECT_FALSE(far.sorm.valid);
    EXPECT_TRUE(std::isnan(far.sorm.breitung));
    EXPECT_TRUE(std::isnan(far.sorm.tvedt));
    EXPECT_NE(far.sorm.note.find("1 + beta kappa"), std::string::npos) << far.sorm.note;
    // Only the local minimum enters the multi-point estimates.
    ASSERT_EQ(result.union_points, std::vector<int>{0});
    EXPECT_EQ(result.pf_multi, near.pf_form);
    const double exact =
        boost::math::cdf(boost::math::complement(boost::math::non_central_chi_squared(n, c * c), r * r));
    EXPECT_LT(relativeError(near.sorm.tvedt, exact), relativeError(near.pf_form, exact)) << n;
    EXPECT_LT(relativeError(near.sorm.breitung, exact), relativeError(near.pf_form, exact)) << n;
    EXPECT_LT(relativeError(result.sorm_multi_tvedt, exact), relativeError(result.pf_multi, exact)) << n;

    // From off the axis: the same design point; the search from its mirror image does not settle on the
    // maximum.
    Eigen::VectorXd start = Eigen::VectorXd::Constant(n, 0.4);
    start[0] = -2.0;
    const FormResult off_axis = form(ls, {start});
    ASSERT_GE(off_axis.design_points.size(), 1u);
    EXPECT_LT((off_axis.design_points[0].u - unitX(n, -(r - c))).norm(), 1e-8);
    EXPECT_EQ(off_axis.union_points, std::vector<int>{0});
    EXPECT_EQ(off_axis.pf_multi, off_axis.pf_single);
  }
}

TEST(Sorm, InvalidFormulasAreNanWithANote) {
  const SormResult s = sormProbabilities(3.0, Eigen::Vector2d(-0.5, 0.1));  // 1 + 3 (-0.5) < 0
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(std::isnan(s.breitung));
  EXPECT_TRUE(std::isnan(s.tvedt));
  EXPECT_TRUE(std::isnan(s.hohenbichler));  // psi > beta: 1 + psi (-0.5) < 0 too
  EXPECT_NE(s.note.find("Breitung"), std::string::npos);
  EXPECT_NE(s.note.find("Hohenbichler"), std::string::npos);
  // Only Tvedt's second term fails: 1 + 3 k > 0 but 1 + 4 k = 0.
  const SormResult t = sormProbabilities(3.0, Eigen::VectorXd::Constant(1, -0.25));
  EXPECT_FALSE(std::isnan(t.breitung));
  EXPECT_TRUE(std::isnan(t.tvedt));
  EXPECT_NE(t.note.find("Tvedt"), std::string::npos);
  expectInputError([] { sormProbabilities(std::nan(""), Eigen::VectorXd()); }, {"beta"});
  expectInputError([] { sormProbabilities(1.0, Eigen::Vector2d(0.0, INFINITY)); }, {"curvatures[1]", "inf"});
}

TEST(Form, TwoMirroredDesignPoints) {
  // g = beta - |u_1|: failure beyond +-beta along u_1; the union is exactly 2 Phi(-beta).
  const double beta = 6.5;  // Phi(-6.5) = 4e-11: relative accuracy of tiny unions
  const FunctionLimitState ls(3, [beta](const Eigen::VectorXd& u) { return beta - std::fabs(u[0]); });
  const FormResult r = form(ls, {Eigen::Vector3d(1.0, 0.3, -0.2)});
  ASSERT_EQ(r.design_points.size(), 2u);
  EXPECT_LT((r.design_points[0].u + r.design_points[1].u).norm(), 1e-8);
  EXPECT_NEAR(std::fabs(r.design_points[0].u[0]), beta, 1e-9);
  EXPECT_EQ(r.union_points.size(), 2u);
  EXPECT_NEAR(r.union_detail.correlation(0, 1), -1.0, 1e-12);
  EXPECT_LT(relativeError(r.pf_single, upperTail(beta)), 1e-12);
  EXPECT_LT(relativeError(r.pf_multi, 2 * upperTail(beta)), 1e-12);
  EXPECT_FALSE(r.multi_is_upper_bound);
  EXPECT_LT(relativeError(r.sorm_multi_tvedt, 2 * upperTail(beta)), 1e-5);  // flat: SORM = FORM
}

TEST(HalfSpaceUnion, ExactForUpToThreeAndBoundsBeyond) {
  // Orthogonal normals: independent events, P(union) = 1 - prod (1 - P_k).
  const Eigen::Vector4d betas(6.2, 6.0, 6.4, 5.9);
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(6, 4);
  for (int k = 1; k <= 4; ++k) {
    double log_none = 0.0;
    for (int i = 0; i < k; ++i) log_none += std::log1p(-upperTail(betas[i]));
    const double exact = -std::expm1(log_none);
    const HalfSpaceUnion u = halfSpaceUnionProbability(betas.head(k), identity.leftCols(k));
    if (k <= 3) {
      EXPECT_FALSE(u.is_upper_bound);
      EXPECT_LT(relativeError(u.probability, exact), 1e-12) << k;
    } else {
      EXPECT_TRUE(u.is_upper_bound);
      EXPECT_GE(u.probability, exact * (1 - 1e-12));
      EXPECT_LE(u.lower, exact * (1 + 1e-12));
      EXPECT_LT(relativeError(u.probability, exact), 1e-9);  // pairwise terms ~1e-20: tight
    }
  }
  // Two mirrored pairs (K = 4) at 60 degrees: the Hunter bound drops the overlaps of the near pairs.
  Eigen::MatrixXd alphas(2, 4);
  alphas << 1, -1, 0.5, -0.5, 0, 0, std::sqrt(0.75), -std::sqrt(0.75);
  const HalfSpaceUnion u = halfSpaceUnionProbability(Eigen::Vector4d(3, 3, 3, 3), alphas);
  EXPECT_TRUE(u.is_upper_bound);
  EXPECT_LE(u.lower, u.probability);
  EXPECT_LT(u.probability, 4 * upperTail(3));
  // Three events exactly: a mirrored pair plus an orthogonal one, 1 - (1 - 2 P)(1 - P).
  Eigen::MatrixXd three(2, 3);
  three << 1, -1, 0, 0, 0, 1;
  const double p = upperTail(4.5);
  EXPECT_LT(relativeError(halfSpaceUnionProbability(Eigen::Vector3d(4.5, 4.5, 4.5), three).probability,
                          3 * p - 2 * p * p),
            1e-12);
  expectInputError([&] { halfSpaceUnionProbability(Eigen::Vector2d(1, 2), three); }, {"alphas", "3"});
  expectInputError(
      [] { halfSpaceUnionProbability(Eigen::VectorXd::Constant(1, 2.0), Eigen::Vector2d(1, 1)); },
      {"alphas[0]", "unit"});
}

TEST(FormOptions, ValidationNamesTheOptionAndValue) {
  EXPECT_FALSE(FormOptions{}.validationError());
  struct Case {
    FormOptions options;
    std::string name, value;
  };
  std::vector<Case> cases(7);
  cases[0].options.max_iterations = 0, cases[0].name = "max_iterations", cases[0].value = "0";
  cases[1].options.step_tolerance = -1e-3, cases[1].name = "step_tolerance", cases[1].value = "-0.001";
  cases[2].options.value_tolerance = std::nan(""), cases[2].name = "value_tolerance", cases[2].value = "nan";
  cases[3].options.difference_step = 0, cases[3].name = "difference_step", cases[3].value = "0";
  cases[4].options.hessian_step = INFINITY, cases[4].name = "hessian_step", cases[4].value = "inf";
  cases[5].options.distinct_tolerance = -2, cases[5].name = "distinct_tolerance", cases[5].value = "-2";
  cases[6].options.max_design_points = -4, cases[6].name = "max_design_points", cases[6].value = "-4";
  const FunctionLimitState ls = linearLimitState(Eigen::Vector2d(1, 0), 2.0, true);
  for (const Case& c : cases) {
    const Validation violation = c.options.validationError();
    ASSERT_TRUE(violation) << c.name;
    EXPECT_EQ(violation->field, c.name);
    EXPECT_EQ(violation->value, c.value);
    expectInputError([&] { designPoint(ls, Eigen::Vector2d(1, 1), c.options); }, {c.name, c.value});
    expectInputError([&] { form(ls, {Eigen::Vector2d(1, 1)}, c.options); }, {c.name, c.value});
  }
  expectInputError([&] { form(ls, {}); }, {"starts", "0"});
  expectInputError([&] { designPoint(ls, Eigen::Vector3d(1, 1, 1)); }, {"start", "2", "3"});
  expectInputError(
      [&] {
        form(ls, {Eigen::Vector2d(1, 1), Eigen::Vector2d(1, NAN)});
      },
      {"starts[1][1]", "nan"});
  expectInputError([&] { designPoint(FunctionLimitState(2, {}), Eigen::Vector2d(1, 1)); },
                   {"limit_state.value"});
  expectInputError([&] { FunctionLimitState(0, [](const Eigen::VectorXd&) { return 1.0; }); },
                   {"limit_state.dimension", "0"});
  const FunctionLimitState wrong_gradient(
      2, [](const Eigen::VectorXd& u) { return 1.0 - u[0]; },
      [](const Eigen::VectorXd&) { return Eigen::VectorXd(Eigen::Vector3d(1, 0, 0)); });
  expectInputError([&] { designPoint(wrong_gradient, Eigen::Vector2d(1, 1)); },
                   {"limit_state.gradient", "3"});
}

TEST(Form, NonConvergenceIsReportedNotThrown) {
  // g = 1 + |u|^2 never vanishes: no design point.
  const FunctionLimitState ls(2, [](const Eigen::VectorXd& u) { return 1.0 + u.squaredNorm(); });
  FormOptions options;
  options.max_iterations = 20;
  const DesignPoint dp = designPoint(ls, Eigen::Vector2d(1, 1), options);
  EXPECT_FALSE(dp.converged);
  EXPECT_FALSE(dp.note.empty());
  const FormResult r = form(ls, {Eigen::Vector2d(1, 1)}, options);
  EXPECT_TRUE(r.design_points.empty());
  EXPECT_EQ(r.failed_searches, 1);
  EXPECT_TRUE(std::isnan(r.pf_single));
}

}  // namespace
}  // namespace mmrel
