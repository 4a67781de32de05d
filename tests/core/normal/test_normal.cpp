#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

using test::expectInputError;
using test::kInf;
using test::kNan;
using test::relativeError;

// ---------------------------------------------------------------------------------------------------
// Univariate. References: mpmath at 40 digits, at the exact double arguments.

TEST(Normal, CdfFarInTheLowerTail) {
  struct Case {
    double x, cdf;
  };
  const Case cases[] = {{-37.0, 5.7255712225245768227e-300}, {-30.0, 4.9067139271481870595e-198},
                        {-20.0, 2.7536241186062336951e-89},  {-10.0, 7.619853024160526066e-24},
                        {-3.0564, 0.0011200609497218897291}, {-1.5, 0.066807201268858066004},
                        {0.5, 0.69146246127401310364},       {3.0, 0.99865010196836990547}};
  for (const Case& c : cases) {
    EXPECT_LT(relativeError(normalCdf(c.x), c.cdf), 1e-12) << c.x;
    EXPECT_LT(relativeError(normalSf(-c.x), c.cdf), 1e-12) << c.x;
  }
  // The paper's Pf1 = Phi(-beta_1), printed 1.120e-3.
  EXPECT_NEAR(normalCdf(-3.0564), 1.120e-3, 0.0005e-3);
}

TEST(Normal, CdfAtMinus38IsTheNearestSubnormal) {
  // Phi(-38) = 2.885e-316 is below the normal range: the best a double holds is the nearest subnormal.
  const double v = normalCdf(-38.0);
  EXPECT_GT(v, 0.0);
  EXPECT_LE(std::fabs(v - 2.8854283600687843084e-316), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(normalSf(38.0), v);
}

TEST(Normal, CdfLimitsAndMedian) {
  EXPECT_EQ(normalCdf(-kInf), 0.0);
  EXPECT_EQ(normalCdf(kInf), 1.0);
  EXPECT_EQ(normalSf(-kInf), 1.0);
  EXPECT_EQ(normalSf(kInf), 0.0);
  EXPECT_EQ(normalCdf(0.0), 0.5);
  EXPECT_EQ(normalCdf(-1e300), 0.0);
  EXPECT_EQ(normalCdf(1e300), 1.0);
  // The upper tail keeps its digits where 1 - Phi(x) would round to 0 or to a multiple of 2^-53.
  EXPECT_LT(relativeError(normalSf(8.25), 7.919726314642477341e-17), 1e-14);
}

TEST(Normal, Pdf) {
  EXPECT_LT(relativeError(normalPdf(-37.0), 2.1200065515246056269e-298), 1e-13);
  EXPECT_LT(relativeError(normalPdf(-3.0564), 0.0037360401450706904941), 1e-14);
  EXPECT_LT(relativeError(normalPdf(8.25), 6.6271374559687515356e-16), 1e-14);
  EXPECT_EQ(normalPdf(-3.0564), normalPdf(3.0564));
  EXPECT_EQ(normalPdf(kInf), 0.0);
  EXPECT_EQ(normalPdf(-kInf), 0.0);
}

TEST(Normal, QuantileReferenceValues) {
  struct Case {
    double p, x;
  };
  const Case cases[] = {{1e-300, -37.047096299361199237},
                        {1e-20, -9.2623400897984075796},
                        {0.3, -0.52440051270804081597},
                        {0.7, 0.52440051270804065631},
                        {1.0 - 1e-10, 6.3613408896974218642},
                        {1.0 - 1e-16, 8.2095361516013868556}};  // 1 - p = 2^-53 (1e-16 rounds to it)
  for (const Case& c : cases) {
    EXPECT_LT(relativeError(normalQuantile(c.p), c.x), 1e-14) << c.p;
    EXPECT_LT(relativeError(normalSfQuantile(c.p), -c.x), 1e-14) << c.p;
  }
  EXPECT_EQ(normalQuantile(0.5), 0.0);
  EXPECT_EQ(normalSfQuantile(0.5), 0.0);
}

TEST(Normal, QuantileRoundTrips) {
  // Phi(Phi^-1(p)) = p, and in the upper tail 1 - Phi(Phi^-1(p)) = 1 - p. Near x the round trip
  // amplifies the quantile's rounding by |x| phi(x) / Phi(x) ~ x^2, hence the tolerance.
  const double lower[] = {1e-300, 1e-200, 1e-100, 1e-50, 1e-20, 1e-5, 0.01, 0.2, 0.25, 0.3, 0.4999};
  for (double p : lower) {
    const double x = normalQuantile(p);
    EXPECT_LT(relativeError(normalCdf(x), p), 4e-16 * std::max(1.0, x * x)) << p;
    EXPECT_EQ(normalSfQuantile(p), -x) << p;
  }
  const double upper_tail[] = {1e-16, 1e-12, 1e-5, 0.1, 0.25, 0.3};  // 1 - p
  for (double q : upper_tail) {
    const double p = 1.0 - q;
    const double x = normalQuantile(p);
    EXPECT_LT(relativeError(normalSf(x), 1.0 - p), 4e-16 * std::max(1.0, x * x)) << q;
  }
  // q far below 2^-53, where 1 - q is 1: only the survival quantile reaches it.
  for (double q : {1e-20, 1e-100, 1e-300}) {
    const double x = normalSfQuantile(q);
    EXPECT_LT(relativeError(normalSf(x), q), 4e-16 * x * x) << q;
  }
  EXPECT_LT(relativeError(normalQuantile(std::numeric_limits<double>::min()), -37.519379347144499821), 1e-14);
}

TEST(Normal, BadInputsThrowNamingTheValue) {
  for (double p : {0.0, 1.0, -0.25, 1.5, kNan, kInf}) {
    expectInputError([p] { normalQuantile(p); }, {"normalQuantile", "p ", formatValue(p)});
    expectInputError([p] { normalSfQuantile(p); }, {"normalSfQuantile", "q ", formatValue(p)});
  }
  expectInputError([] { normalCdf(kNan); }, {"normalCdf", "x", "nan"});
  expectInputError([] { normalSf(kNan); }, {"normalSf", "x", "nan"});
  expectInputError([] { normalPdf(kNan); }, {"normalPdf", "x", "nan"});
}

// ---------------------------------------------------------------------------------------------------
// Bivariate.

struct Reference {
  double h, k, rho, value;
};

std::vector<Reference> readReferenceTable() {
  std::vector<Reference> rows;
  for (const std::vector<double>& v :
       test::readReferenceCsv("bvn_reference.csv", "h,k,rho,value", "generate_bvn_reference.py")) {
    EXPECT_EQ(v.size(), 4u);
    if (v.size() == 4) rows.push_back({v[0], v[1], v[2], v[3]});
  }
  return rows;
}

TEST(BivariateNormal, ReferenceTable) {
  const std::vector<Reference> rows = readReferenceTable();
  ASSERT_GT(rows.size(), 1800u);
  double max_abs = 0.0, max_rel = 0.0;
  const Reference* worst_abs = &rows[0];
  const Reference* worst_rel = &rows[0];
  for (const Reference& r : rows) {
    const double v = bivariateNormalCdf(r.h, r.k, r.rho);
    const double abs_error = std::fabs(v - r.value);
    EXPECT_LE(abs_error, 1e-15) << r.h << " " << r.k << " " << r.rho;
    if (abs_error > max_abs) max_abs = abs_error, worst_abs = &r;
    if (r.value > 1e-300) {
      const double rel_error = abs_error / r.value;
      EXPECT_LE(rel_error, 1e-10) << r.h << " " << r.k << " " << r.rho << ": " << v << " vs " << r.value;
      if (rel_error > max_rel) max_rel = rel_error, worst_rel = &r;
    }
  }
  std::printf(
      "bvn_reference.csv: %zu rows, max abs error %.3g at (%g, %g, %g), max rel error %.3g at (%g, %g, %g)\n",
      rows.size(), max_abs, worst_abs->h, worst_abs->k, worst_abs->rho, max_rel, worst_rel->h, worst_rel->k,
      worst_rel->rho);
  RecordProperty("max_abs_error", formatValue(max_abs));
  RecordProperty("max_rel_error", formatValue(max_rel));
}

TEST(BivariateNormal, Symmetric) {
  for (const Reference& r : readReferenceTable()) {
    EXPECT_EQ(bivariateNormalCdf(r.k, r.h, r.rho), bivariateNormalCdf(r.h, r.k, r.rho))
        << r.h << " " << r.k << " " << r.rho;
  }
}

TEST(BivariateNormal, BothLimitsAtMinus8) {
  // Genz's formula alone loses relative accuracy here; mpmath reference.
  EXPECT_LT(relativeError(bivariateNormalCdf(-8.0, -8.0, 0.999), 5.32428413142931276694750637393e-16), 1e-10);
  EXPECT_GT(bivariateNormalCdf(-37.0, -37.0, 0.999), 2.3e-300);
}

TEST(BivariateNormal, PerfectCorrelationAndIndependenceAreExact) {
  const double limits[] = {-40.0, -37.0, -8.0, -3.0564, -0.5, 0.0, 0.1, 2.0, 8.0};
  for (double h : limits) {
    for (double k : limits) {
      EXPECT_EQ(bivariateNormalCdf(h, k, 1.0), normalCdf(std::min(h, k))) << h << " " << k;
      EXPECT_EQ(bivariateNormalCdf(h, k, 0.0), normalCdf(h) * normalCdf(k)) << h << " " << k;
      if (h <= -k) {
        EXPECT_EQ(bivariateNormalCdf(h, k, -1.0), 0.0) << h << " " << k;
      }
    }
  }
  // rho = -1: P(-k <= X <= h), relative accuracy also for short intervals in a tail (mpmath).
  struct Case {
    double lo, hi, p;
  };
  const Case cases[] = {
      {-0.5, 1.0, 0.53280720734255605222},       {-3.2, -3.0, 0.00066276009371424649503},
      {-20.1, -20.0, 2.3846560322340947396e-89}, {-0.1, 0.1, 0.079655674554057967338},
      {2.0, 2.5, 0.016540466622403072033},       {-37.25, -37.0, 5.7250414336465840958e-300}};
  for (const Case& c : cases) {
    EXPECT_LT(relativeError(bivariateNormalCdf(c.hi, -c.lo, -1.0), c.p), 1e-13) << c.lo << " " << c.hi;
  }
}

TEST(BivariateNormal, InfiniteLimits) {
  EXPECT_EQ(bivariateNormalCdf(-kInf, 3.0, 0.5), 0.0);
  EXPECT_EQ(bivariateNormalCdf(3.0, -kInf, -0.5), 0.0);
  EXPECT_EQ(bivariateNormalCdf(kInf, 1.5, 0.3), normalCdf(1.5));
  EXPECT_EQ(bivariateNormalCdf(-2.5, kInf, -0.9), normalCdf(-2.5));
  EXPECT_EQ(bivariateNormalCdf(kInf, kInf, 0.7), 1.0);
  EXPECT_EQ(bivariateNormalCdf(kInf, -kInf, 0.7), 0.0);
}

TEST(BivariateNormal, BadInputsThrowNamingTheValue) {
  expectInputError([] { bivariateNormalCdf(kNan, 0.0, 0.5); }, {"h ", "nan"});
  expectInputError([] { bivariateNormalCdf(0.0, kNan, 0.5); }, {"k ", "nan"});
  expectInputError([] { bivariateNormalCdf(0.0, 0.0, kNan); }, {"rho", "nan"});
  expectInputError([] { bivariateNormalCdf(0.0, 0.0, 1.5); }, {"rho", "1.5"});
  expectInputError([] { bivariateNormalCdf(0.0, 0.0, -1.0000001); }, {"rho", formatValue(-1.0000001)});
}

TEST(BivariateNormal, PaperJointFailureProbabilities) {
  // Eq. 28 with beta = [3.0564, 3.1241, 3.0124] and rho = 0.8, and P_f23' of the follower.
  const double beta[] = {3.0564, 3.1241, 3.0124};
  auto joint = [&](int i, int j) { return bivariateNormalCdf(-beta[i], -beta[j], 0.8); };
  EXPECT_LT(relativeError(joint(0, 1), 2.6255e-4), 1e-4);
  EXPECT_LT(relativeError(joint(0, 2), 3.2606e-4), 1e-4);
  EXPECT_LT(relativeError(joint(1, 2), 2.8413e-4), 1e-4);
  EXPECT_LT(relativeError(bivariateNormalCdf(-3.1534, -3.0426, 0.8), 2.5329e-4), 1e-4);
}

}  // namespace
}  // namespace mmrel
