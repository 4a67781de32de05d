#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/core/normal/trivariate_normal.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

using test::expectInputError;
using test::kInf;
using test::kNan;
using test::relativeError;

struct Reference {
  std::array<double, 3> h;
  double r12, r13, r23, value;
};

std::vector<Reference> readReferenceTable() {
  std::vector<Reference> rows;
  for (const std::vector<double>& v : test::readReferenceCsv(
           "tvn_reference.csv", "h1,h2,h3,r12,r13,r23,value", "generate_tvn_reference.py")) {
    EXPECT_EQ(v.size(), 7u);
    if (v.size() == 7) rows.push_back({{v[0], v[1], v[2]}, v[3], v[4], v[5], v[6]});
  }
  return rows;
}

double phi3(const Reference& r) {
  return trivariateNormalCdf(r.h[0], r.h[1], r.h[2], r.r12, r.r13, r.r23);
}

std::string describe(const Reference& r) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer, "h = (%g, %g, %g), r = (%g, %g, %g)", r.h[0], r.h[1], r.h[2], r.r12,
                r.r13, r.r23);
  return buffer;
}

// A grid of limits and a set of valid correlation matrices (r12, r13, r23) for the identities below.
constexpr double kLimits[] = {-6.0, -3.0564, -1.5, -0.5, 0.0, 0.7, 2.5};
constexpr std::array<double, 3> kMatrices[] = {
    {0.5, 0.5, 0.5},    {0.8, 0.8, 0.8},   {0.95, 0.95, 0.95}, {-0.3, -0.3, -0.3}, {-0.45, -0.45, -0.45},
    {0.8, -0.4, -0.5},  {0.3, -0.6, 0.2},  {0.9, 0.6, 0.3},    {0.0, 0.0, 0.7},    {0.999, 0.5, 0.5},
    {-0.9, 0.9, -0.85}, {0.0, -0.3, 0.95}, {0.1, 0.0, -0.99}};

// ---------------------------------------------------------------------------------------------------

TEST(TrivariateNormal, ReferenceTable) {
  const std::vector<Reference> rows = readReferenceTable();
  ASSERT_GT(rows.size(), 400u);
  double max_abs = 0.0, max_rel = 0.0, max_rel_all = 0.0, smallest = 1.0;
  const Reference* worst_abs = &rows[0];
  const Reference* worst_rel = &rows[0];
  for (const Reference& r : rows) {
    const double v = phi3(r);
    const double abs_error = std::fabs(v - r.value);
    EXPECT_LE(abs_error, 1e-12) << describe(r) << ": " << v << " vs " << r.value;
    if (abs_error > max_abs) max_abs = abs_error, worst_abs = &r;
    if (r.value > 1e-12) {
      const double rel_error = abs_error / r.value;
      if (rel_error > max_rel) max_rel = rel_error, worst_rel = &r;
    }
    // The relative accuracy holds on small values too, down to the smallest in the table (1e-241).
    if (r.value > 1e-300) {
      EXPECT_LE(abs_error / r.value, 1e-10) << describe(r) << ": " << v << " vs " << r.value;
      max_rel_all = std::max(max_rel_all, abs_error / r.value);
      smallest = std::min(smallest, r.value);
    }
  }
  std::printf(
      "tvn_reference.csv: %zu rows, max abs error %.3g at %s; max rel error %.3g on values > 1e-12 (at %s), "
      "%.3g on all values (down to %.3g)\n",
      rows.size(), max_abs, describe(*worst_abs).c_str(), max_rel, describe(*worst_rel).c_str(), max_rel_all,
      smallest);
  RecordProperty("max_abs_error", formatValue(max_abs));
  RecordProperty("max_rel_error", formatValue(max_rel));
  RecordProperty("max_rel_error_all_values", formatValue(max_rel_all));
}

TEST(TrivariateNormal, SymmetricUnderPermutationsExactly) {
  // Relabelling the variables permutes the limits and the correlations with them.
  constexpr std::array<std::array<int, 3>, 6> kPermutations = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  std::vector<Reference> problems = readReferenceTable();
  // Singular matrices and the reductions (the value is not used), with ties between limits.
  const double s = std::numbers::sqrt2 / 2.0;
  const std::array<double, 3> singular[] = {
      {1.0, 0.4, 0.4},           {-1.0, 0.3, -0.3},  {1.0, -1.0, -1.0}, {1.0, 1.0, 1.0 - 1e-12},
      {-1.0, -1.0, 1.0 - 1e-12}, {-0.5, -0.5, -0.5}, {0.0, s, s},       {0.6, 0.8, 0.96},
      {0.0, 0.0, 0.5},           {0.0, 0.0, 0.0}};
  const std::array<double, 3> limits[] = {{0.3, -1.0, 2.0}, {0.5, 0.5, -0.5}, {-3.0, -3.0, -3.0}};
  for (const auto& r : singular) {
    for (const auto& h : limits) problems.push_back({h, r[0], r[1], r[2], 0.0});
  }
  for (const Reference& r : problems) {
    const double c[3][3] = {{1.0, r.r12, r.r13}, {r.r12, 1.0, r.r23}, {r.r13, r.r23, 1.0}};
    const double v = phi3(r);
    for (const auto& p : kPermutations) {
      const double w =
          trivariateNormalCdf(r.h[p[0]], r.h[p[1]], r.h[p[2]], c[p[0]][p[1]], c[p[0]][p[2]], c[p[1]][p[2]]);
      EXPECT_EQ(w, v) << describe(r) << " permuted " << p[0] << p[1] << p[2];
    }
  }
}

TEST(TrivariateNormal, PaperSystemAtRho08) {
  // The three arms of Section 4 fail together with P(E1 E2 E3) = Phi3(-beta; 0.8) (mpmath, 25 digits).
  const double v = trivariateNormalCdf(-3.0564, -3.1241, -3.0124, 0.8, 0.8, 0.8);
  EXPECT_LT(relativeError(v, 1.453527402545399134974685e-4), 1e-12);
}

TEST(TrivariateNormal, IndependenceIsTheProduct) {
  for (double h1 : kLimits) {
    for (double h2 : kLimits) {
      for (double h3 : kLimits) {
        const double product = normalCdf(h1) * normalCdf(h2) * normalCdf(h3);
        EXPECT_LT(relativeError(trivariateNormalCdf(h1, h2, h3, 0.0, 0.0, 0.0), product), 1e-15);
        // One variable independent of the other two: Phi(h1) Phi2(h2, h3; r23), exactly.
        EXPECT_EQ(trivariateNormalCdf(h1, h2, h3, 0.0, 0.0, -0.7),
                  normalCdf(h1) * bivariateNormalCdf(h2, h3, -0.7));
      }
    }
  }
}

TEST(TrivariateNormal, OrthantProbabilityClosedForm) {
  // Phi3(0, 0, 0) = 1/8 + (asin r12 + asin r13 + asin r23) / (4 pi), also for singular matrices: with
  // every r = -0.5, X1 + X2 + X3 = 0 and the orthant has probability 0; with r = (0, 1/sqrt 2, 1/sqrt 2),
  // X3 = (X1 + X2) / sqrt 2.
  std::vector<std::array<double, 3>> matrices(std::begin(kMatrices), std::end(kMatrices));
  const double s = std::numbers::sqrt2 / 2.0;
  matrices.push_back({-0.5, -0.5, -0.5});
  matrices.push_back({0.0, s, s});
  matrices.push_back({0.6, 0.8, 0.96});  // X2 = 0.6 X1 + 0.8 Z, X3 = 0.8 X1 + 0.6 Z: rank 2
  matrices.push_back({1.0, 0.3, 0.3});
  matrices.push_back({-1.0, 0.3, -0.3});
  matrices.push_back({0.9999999, 0.5, 0.5});
  for (const auto& r : matrices) {
    const double exact =
        0.125 + (std::asin(r[0]) + std::asin(r[1]) + std::asin(r[2])) / (4.0 * std::numbers::pi);
    EXPECT_NEAR(trivariateNormalCdf(0.0, 0.0, 0.0, r[0], r[1], r[2]), exact, 2e-15)
        << r[0] << " " << r[1] << " " << r[2];
  }
}

TEST(TrivariateNormal, PerfectCorrelationReducesToTheBivariate) {
  for (double h1 : kLimits) {
    for (double h2 : kLimits) {
      for (double h3 : kLimits) {
        for (double r : {-0.9, -0.3, 0.0, 0.5, 0.95}) {
          // r12 = 1: X2 = X1 (then r13 = r23).
          EXPECT_EQ(trivariateNormalCdf(h1, h2, h3, 1.0, r, r), bivariateNormalCdf(std::min(h1, h2), h3, r));
          // r12 = -1: X2 = -X1 (then r23 = -r13): P(-h2 <= X1 <= h1, X3 <= h3).
          const double v = trivariateNormalCdf(h1, h2, h3, -1.0, r, -r);
          const double difference =
              h1 > -h2 ? bivariateNormalCdf(h1, h3, r) - bivariateNormalCdf(-h2, h3, r) : 0.0;
          EXPECT_NEAR(v, difference, 2e-15) << h1 << " " << h2 << " " << h3 << " " << r;
          EXPECT_GE(v, 0.0);
        }
        // All three equal, or X3 = -X2 = X1: one-dimensional intervals.
        EXPECT_EQ(trivariateNormalCdf(h1, h2, h3, 1.0, 1.0, 1.0), normalCdf(std::min({h1, h2, h3})));
        const double lo = -h2, hi = std::min(h1, h3);
        const double interval = hi > lo ? normalCdf(hi) - normalCdf(lo) : 0.0;
        EXPECT_NEAR(trivariateNormalCdf(h1, h2, h3, -1.0, 1.0, -1.0), interval, 1e-15);
      }
    }
  }
  // Relative accuracy of r12 = -1 on a short interval in a tail: P(2.5 <= X1 <= 2.6, X3 <= -1.5) with
  // r13 = -0.5 (mpmath).
  EXPECT_LT(relativeError(trivariateNormalCdf(2.6, -2.5, -1.5, -1.0, -0.5, 0.5), 6.1481908315284248250e-4),
            1e-10);
  // Nearly perfect correlation is continuous with the reduction.
  EXPECT_NEAR(trivariateNormalCdf(-1.0, 0.5, 0.3, 1.0 - 1e-12, 0.4, 0.4), bivariateNormalCdf(-1.0, 0.3, 0.4),
              1e-6);
}

TEST(TrivariateNormal, ConsistentWithTheBivariate) {
  for (const auto& r : kMatrices) {
    for (double h1 : kLimits) {
      for (double h2 : kLimits) {
        const double phi2 = bivariateNormalCdf(h1, h2, r[0]);
        // A limit at +inf (or beyond 50) drops the variable.
        EXPECT_EQ(trivariateNormalCdf(h1, h2, kInf, r[0], r[1], r[2]), phi2);
        EXPECT_EQ(trivariateNormalCdf(h1, kInf, h2, r[1], r[0], r[2]), bivariateNormalCdf(h1, h2, r[0]));
        EXPECT_EQ(trivariateNormalCdf(kInf, h1, h2, r[0], r[1], r[2]), bivariateNormalCdf(h1, h2, r[2]));
        EXPECT_EQ(trivariateNormalCdf(h1, h2, 60.0, r[0], r[1], r[2]), phi2);
        EXPECT_EQ(trivariateNormalCdf(h1, h2, -kInf, r[0], r[1], r[2]), 0.0);
        for (double h3 : kLimits) {
          // P(X1 <= h1, X2 <= h2) = P(.., X3 <= h3) + P(.., X3 > h3), the second with X3 -> -X3.
          const double below = trivariateNormalCdf(h1, h2, h3, r[0], r[1], r[2]);
          const double above = trivariateNormalCdf(h1, h2, -h3, r[0], -r[1], -r[2]);
          EXPECT_NEAR(below + above, phi2, 4e-15) << h1 << " " << h2 << " " << h3;
          // Inclusion-exclusion: P(X > h) = Phi3(-h) = 1 - sum Phi + sum Phi2 - Phi3(h).
          const double upper = 1.0 - normalCdf(h1) - normalCdf(h2) - normalCdf(h3) + phi2 +
                               bivariateNormalCdf(h1, h3, r[1]) + bivariateNormalCdf(h2, h3, r[2]) - below;
          EXPECT_NEAR(trivariateNormalCdf(-h1, -h2, -h3, r[0], r[1], r[2]), upper, 1e-14);
          // Bounded by the bivariate margins, to rounding (for h3 = 2.5 and r = 0.999 they differ by 1e-20).
          const double margin =
              std::min({phi2, bivariateNormalCdf(h1, h3, r[1]), bivariateNormalCdf(h2, h3, r[2])});
          EXPECT_LE(below, margin * (1.0 + 1e-13));
        }
      }
    }
  }
  EXPECT_EQ(trivariateNormalCdf(kInf, kInf, kInf, 0.5, 0.5, 0.5), 1.0);
  EXPECT_EQ(trivariateNormalCdf(kInf, 1.5, kInf, 0.5, 0.5, 0.5), normalCdf(1.5));
  EXPECT_EQ(trivariateNormalCdf(-kInf, kInf, kInf, 0.5, 0.5, 0.5), 0.0);
}

TEST(TrivariateNormal, BadInputsThrowNamingTheValue) {
  expectInputError([] { trivariateNormalCdf(kNan, 0.0, 0.0, 0.5, 0.5, 0.5); },
                   {"trivariateNormalCdf", "h1 ", "nan"});
  expectInputError([] { trivariateNormalCdf(0.0, kNan, 0.0, 0.5, 0.5, 0.5); }, {"h2 ", "nan"});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, kNan, 0.5, 0.5, 0.5); }, {"h3 ", "nan"});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, kNan, 0.5, 0.5); }, {"r12 ", "nan"});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, 0.5, kNan, 0.5); }, {"r13 ", "nan"});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, 0.5, 0.5, kNan); }, {"r23 ", "nan"});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, 1.5, 0.5, 0.5); }, {"r12 ", "[-1, 1]", "1.5"});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, 0.5, -1.0000001, 0.5); },
                   {"r13 ", formatValue(-1.0000001)});
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, 0.5, 0.5, kInf); }, {"r23 ", "inf"});
  // Valid correlations, but no such three variables.
  expectInputError([] { trivariateNormalCdf(0.0, 0.0, 0.0, 0.9, 0.9, -0.9); },
                   {"positive semi-definite", "r12 = 0.9", "r13 = 0.9", "r23 = -0.9", "smallest eigenvalue"});
  expectInputError([] { trivariateNormalCdf(1.0, 2.0, 3.0, -0.6, -0.6, -0.6); },
                   {"positive semi-definite", formatValue(-0.6)});
  expectInputError([] { trivariateNormalCdf(1.0, 2.0, 3.0, 1.0, 0.3, 0.4); },
                   {"positive semi-definite", "0.4"});
  // Singular but valid matrices, and +-inf limits with an invalid matrix still throw.
  EXPECT_NO_THROW(trivariateNormalCdf(1.0, 2.0, 3.0, -0.5, -0.5, -0.5));
  EXPECT_NO_THROW(trivariateNormalCdf(1.0, 2.0, 3.0, 1.0, -1.0, -1.0));
  EXPECT_THROW(trivariateNormalCdf(kInf, -kInf, 0.0, 0.9, 0.9, -0.9), InputError);
}

// Regressions of the hostile-input findings (issue "Hardening"): each failed, crashed or hung
// before its fix.

// rho = 1e-310 (denormal) made the trivariate integrand's features overflow: "normalCdf: x must not
// be NaN". A negligible correlation gives the product of the marginals.
TEST(TrivariateNormal, DenormalCorrelations) {
  const double product = normalCdf(-1.0) * normalCdf(-2.0) * normalCdf(-3.0);
  for (double rho : {1e-310, -1e-310, 1e-300, 1e-100, -1e-30, 1e-21}) {
    EXPECT_NEAR(trivariateNormalCdf(-1.0, -2.0, -3.0, rho, rho, rho) / product, 1.0, 1e-13) << rho;
    EXPECT_NEAR(trivariateNormalCdf(-1.0, -2.0, -3.0, 0.5, rho, rho) /
                    (bivariateNormalCdf(-1.0, -2.0, 0.5) * normalCdf(-3.0)),
                1.0, 1e-12)
        << rho;
  }
  EXPECT_NO_THROW(computeBounds(Eigen::Vector3d(1, 2, 3), commonCorrelation(3, 1e-310), BoundsMethods::kAll));
}

}  // namespace
}  // namespace mmrel
