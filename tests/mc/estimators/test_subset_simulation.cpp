// Subset simulation: estimates against closed forms within 3 reported c.o.v.s (fixed seeds), the
// reported c.o.v. against the spread of independent runs, determinism across thread counts, stopping
// rules, option validation.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/detail/stream.hpp"
#include "mmrel/mc/estimators/subset_simulation.hpp"

namespace mmrel::mc {
namespace {

/// g = beta - a . u with |a| = 1: Pf = Phi(-beta) in any dimension.
class LinearLimitState : public LimitState {
 public:
  LinearLimitState(double beta, std::vector<double> direction) : beta_(beta), a_(std::move(direction)) {}
  int dimension() const override { return static_cast<int>(a_.size()); }
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override {
    return std::make_unique<LimitStateWorkspace>();
  }
  double value(std::span<const double> u, LimitStateWorkspace&) const override {
    double projection = 0.0;
    for (std::size_t i = 0; i < a_.size(); ++i) projection += a_[i] * u[i];
    return beta_ - projection;
  }

 private:
  double beta_;
  std::vector<double> a_;
};

/// g = beta - |u_1|: two failure regions, Pf = 2 Phi(-beta).
class TwoSidedLimitState : public LimitState {
 public:
  TwoSidedLimitState(double beta, int dimension) : beta_(beta), dimension_(dimension) {}
  int dimension() const override { return dimension_; }
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override {
    return std::make_unique<LimitStateWorkspace>();
  }
  double value(std::span<const double> u, LimitStateWorkspace&) const override {
    return beta_ - std::abs(u[0]);
  }

 private:
  double beta_;
  int dimension_;
};

/// g = radius - |u|: failure outside a sphere, Pf = P(chi^2_n > radius^2).
class SphereLimitState : public LimitState {
 public:
  SphereLimitState(double radius, int dimension) : radius_(radius), dimension_(dimension) {}
  int dimension() const override { return dimension_; }
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override {
    return std::make_unique<LimitStateWorkspace>();
  }
  double value(std::span<const double> u, LimitStateWorkspace&) const override {
    double squared = 0.0;
    for (double x : u) squared += x * x;
    return radius_ - std::sqrt(squared);
  }

 private:
  double radius_;
  int dimension_;
};

/// g = a constant (or NaN): for the stopping rules.
class ConstantLimitState : public LimitState {
 public:
  explicit ConstantLimitState(double value) : value_(value) {}
  int dimension() const override { return 3; }
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override {
    return std::make_unique<LimitStateWorkspace>();
  }
  double value(std::span<const double>, LimitStateWorkspace&) const override { return value_; }

 private:
  double value_;
};

/// A fixed "random" unit vector in n = 20: normal quantiles of a SplitMix64 sequence, normalized.
std::vector<double> fixedDirection(int n = 20) {
  std::vector<double> a(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = normalQuantile(CounterStream::openClosedUniform(splitMix64Mix(1000 + i)) * 0.999999);
  }
  const double norm = std::sqrt(std::inner_product(a.begin(), a.end(), a.begin(), 0.0));
  for (double& x : a) x /= norm;
  return a;
}

// Subset simulation's detail: its levels and both c.o.v.s (cov_au_beck: Au & Beck's, neglecting the
// correlation between the levels).
const SubsetDetail& levelsOf(const Estimate& r) {
  return *r.subset();
}

void expectWithin3Cov(const Estimate& r, double exact, const std::string& what) {
  const SubsetDetail& d = levelsOf(r);
  EXPECT_NEAR(r.p, exact, 3.0 * d.cov_au_beck * exact)
      << what << ": pf " << r.p << " exact " << exact << " cov " << d.cov_au_beck << " levels "
      << d.levels.size();
  std::printf("%s: pf %.4g exact %.4g (ratio %.3f) cov %.3f cov_upper %.3f levels %zu evaluations %llu\n",
              what.c_str(), r.p, exact, r.p / exact, d.cov_au_beck, d.cov_upper, d.levels.size(),
              static_cast<unsigned long long>(r.evaluations));
}

// Reported c.o.v. bounds at N = 2000, calibrated to Au & Beck's formula: the floor is the c.o.v. with
// uncorrelated chains, sqrt(sum_i (1 - p_i) / (p_i N)) over the levels used; with r = 0.8 the measured
// gamma_i climbs from ~1.2 at level 1 to ~7.7 at level 9 (acceptance 56% -> 4%: the move keeps only
// 0.8 of the distance beyond the threshold), and over 200 seeds the reported c.o.v. averaged 0.163,
// 0.286, 0.411 (max 0.179, 0.304, 0.437) for Pf = 1e-3, 1e-6, 1e-9. The bounds below are 1.2x those
// means: they catch a doubled gamma or a stuck chain. (A c.o.v. of 0.25 at 1e-9 would take N ~ 5400.)
TEST(SubsetSimulation, LinearLimitStateInTwentyDimensions) {
  const std::vector<double> a = fixedDirection();
  const std::uint64_t samples = 2000;
  const struct { double exact, cov_bound; } cases[] = {{1e-3, 0.20}, {1e-6, 0.35}, {1e-9, 0.50}};
  for (const auto& c : cases) {
    const LinearLimitState g(normalSfQuantile(c.exact), a);
    SubsetOptions o;
    RunControl run;
    o.samples_per_level = samples;
    run.seed = 7;
    const Estimate r = runSubsetSimulation(g, o, run);
    const SubsetDetail& d = levelsOf(r);
    const std::string what = "linear Pf " + std::to_string(c.exact);
    expectWithin3Cov(r, c.exact, what);
    EXPECT_EQ(r.stop_reason, StopReason::kFailureLevel) << what;
    // Pf = 1e-k: the failure level is reached at level k - 1 or k (its p in [p0, 1)).
    const double k = std::round(-std::log10(c.exact));
    EXPECT_GE(static_cast<double>(d.levels.size()), k) << what;
    EXPECT_LE(static_cast<double>(d.levels.size()), k + 1.0) << what;
    double uncorrelated = 0.0;
    for (const SubsetLevel& level : d.levels) {
      const double p = level.conditional_probability;
      uncorrelated += (1.0 - p) / (p * static_cast<double>(samples));
    }
    EXPECT_GT(d.cov_au_beck, std::sqrt(uncorrelated)) << what;
    EXPECT_LT(d.cov_au_beck, c.cov_bound) << what;
    EXPECT_GT(d.cov_upper, d.cov_au_beck) << what;
    EXPECT_EQ(r.cov, d.cov_upper) << what;  // the estimate's c.o.v. is the honest bound
    EXPECT_EQ(d.levels[0].gamma, 0.0);
    for (std::size_t i = 1; i < d.levels.size(); ++i) {
      EXPECT_GT(d.levels[i].gamma, 0.0) << what << " level " << i;
      EXPECT_LT(d.levels[i].threshold, d.levels[i - 1].threshold) << what << " level " << i;
    }
  }
}

// Found by the second hardening campaign: a confidence of 0.9999999999999999 (crude accepts it) threw
// boost's erfc_inv overflow, since 0.5 + c / 2 rounds to 1. z comes from the tail, (1 - c) / 2.
TEST(SubsetSimulation, AConfidenceNextToOneGivesAFiniteInterval) {
  const LinearLimitState g(normalSfQuantile(1e-3), fixedDirection());
  SubsetOptions o;
  o.samples_per_level = 1000;
  o.confidence = 0.9999999999999999;
  const Estimate r = runSubsetSimulation(g, o, RunControl::of(3));
  const double z = normalSfQuantile((1.0 - o.confidence) / 2.0);
  EXPECT_NEAR(z, 8.29, 0.01);
  EXPECT_TRUE(std::isfinite(r.interval.upper));
  EXPECT_DOUBLE_EQ(r.interval.upper, r.p * (1.0 + z * r.cov));
}

// The reported c.o.v. against the spread of 200 independent runs at Pf = 1e-4, N = 1000.
TEST(SubsetSimulation, ReportedCovMatchesTheSpreadOfIndependentRuns) {
  const double exact = 1e-4;
  const LinearLimitState g(normalSfQuantile(exact), fixedDirection());
  const int runs = 200;
  std::vector<double> estimates;
  double sum_reported_cov = 0.0;
  for (int run = 1; run <= runs; ++run) {
    SubsetOptions o;
    RunControl o_run;
    o.samples_per_level = 1000;
    o_run.seed = static_cast<std::uint64_t>(run);
    o_run.threads = 1;
    const Estimate r = runSubsetSimulation(g, o, o_run);
    estimates.push_back(r.p);
    sum_reported_cov += levelsOf(r).cov_au_beck;
  }
  const double mean = std::accumulate(estimates.begin(), estimates.end(), 0.0) / runs;
  double squares = 0.0;
  for (double e : estimates) squares += (e - mean) * (e - mean);
  const double sd = std::sqrt(squares / (runs - 1));
  const double empirical_cov = sd / mean;
  const double mean_reported_cov = sum_reported_cov / runs;
  std::printf("200 runs: mean %.4g (exact %.4g, bias %.3f se) empirical cov %.3f mean reported cov %.3f\n",
              mean, exact, (mean - exact) / (sd / std::sqrt(runs)), empirical_cov, mean_reported_cov);
  EXPECT_GE(empirical_cov, 0.6 * mean_reported_cov);
  EXPECT_LE(empirical_cov, 1.6 * mean_reported_cov);
  EXPECT_NEAR(mean, exact, 3.0 * sd / std::sqrt(runs));
}

// The nonlinear cases average 10 independent runs (seeds 1..10) against the reported standard error of
// the mean, sqrt(sum_k (cov_k pf_k)^2) / 10: one run's estimate is skewed (a product of level
// estimates), and for the sphere the reported c.o.v. understates the spread of runs by about 1.4x (200
// runs at N = 4000: 0.32 empirical vs 0.24 reported; the levels' estimates are correlated through the
// seeds, which sum_i delta_i^2 neglects), so a single run lies beyond 3 reported c.o.v.s in ~4% of seeds.
struct AveragedRuns {
  double mean = 0.0, standard_error = 0.0, cov = 0.0;
};

AveragedRuns averageOfTenRuns(const LimitState& g, std::uint64_t samples_per_level) {
  AveragedRuns a;
  const int runs = 10;
  double variance_sum = 0.0;
  for (int run = 1; run <= runs; ++run) {
    SubsetOptions o;
    RunControl o_run;
    o.samples_per_level = samples_per_level;
    o_run.seed = static_cast<std::uint64_t>(run);
    const Estimate r = runSubsetSimulation(g, o, o_run);
    const double cov = levelsOf(r).cov_au_beck;
    EXPECT_EQ(r.stop_reason, StopReason::kFailureLevel);
    a.mean += r.p / runs;
    variance_sum += (cov * r.p) * (cov * r.p);
    a.cov += cov / runs;
  }
  a.standard_error = std::sqrt(variance_sum) / runs;
  return a;
}

void expectWithin3StandardErrors(const AveragedRuns& a, double exact, const char* what) {
  EXPECT_NEAR(a.mean, exact, 3.0 * a.standard_error) << what;
  std::printf("%s: mean of 10 runs %.4g exact %.4g (ratio %.3f, %.2f se) mean cov of a run %.3f\n", what,
              a.mean, exact, a.mean / exact, (a.mean - exact) / a.standard_error, a.cov);
}

TEST(SubsetSimulation, TwoFailureRegions) {
  const double beta = 4.5;
  const TwoSidedLimitState g(beta, 10);
  expectWithin3StandardErrors(averageOfTenRuns(g, 4000), 2.0 * normalSf(beta), "two regions, n = 10");
}

TEST(SubsetSimulation, FailureOutsideASphere) {
  const int n = 10;
  const double radius = 7.0;
  const SphereLimitState g(radius, n);
  const double exact = boost::math::cdf(complement(boost::math::chi_squared(n), radius * radius));
  expectWithin3StandardErrors(averageOfTenRuns(g, 4000), exact, "outside a sphere, n = 10");
}

TEST(SubsetSimulation, ModifiedMetropolisMatchesTheClosedForm) {
  const double exact = 1e-6;
  const LinearLimitState g(normalSfQuantile(exact), fixedDirection());
  SubsetOptions o;
  RunControl o_run;
  o.samples_per_level = 2000;
  o_run.seed = 9;
  o.proposal = SubsetProposal::kModifiedMetropolis;
  const Estimate r = runSubsetSimulation(g, o, o_run);
  expectWithin3Cov(r, exact, "modified Metropolis");
}

void expectIdentical(const Estimate& a_estimate, const Estimate& b_estimate, int threads) {
  EXPECT_EQ(a_estimate.p, b_estimate.p) << threads << " threads";
  EXPECT_EQ(a_estimate.cov, b_estimate.cov) << threads << " threads";
  EXPECT_EQ(a_estimate.evaluations, b_estimate.evaluations) << threads << " threads";
  const SubsetDetail &a = levelsOf(a_estimate), &b = levelsOf(b_estimate);
  EXPECT_EQ(a.cov_au_beck, b.cov_au_beck) << threads << " threads";
  ASSERT_EQ(a.levels.size(), b.levels.size()) << threads << " threads";
  for (std::size_t i = 0; i < a.levels.size(); ++i) {
    EXPECT_EQ(a.levels[i].threshold, b.levels[i].threshold) << "level " << i;
    EXPECT_EQ(a.levels[i].conditional_probability, b.levels[i].conditional_probability) << "level " << i;
    EXPECT_EQ(a.levels[i].gamma, b.levels[i].gamma) << "level " << i;
    EXPECT_EQ(a.levels[i].acceptance_rate, b.levels[i].acceptance_rate) << "level " << i;
    EXPECT_EQ(a.levels[i].failures, b.levels[i].failures) << "level " << i;
  }
}

TEST(SubsetSimulation, BitIdenticalForAnyThreadCount) {
  // TBB caps its workers at the core count by default; lift the cap so that 16 threads really run.
  const tbb::global_control allow_oversubscription(tbb::global_control::max_allowed_parallelism, 16);
  const LinearLimitState g(normalSfQuantile(1e-7), fixedDirection());
  for (const SubsetProposal proposal :
       {SubsetProposal::kConditionalNormal, SubsetProposal::kModifiedMetropolis}) {
    SubsetOptions o;
    RunControl o_run;
    o.samples_per_level = 5000;
    o_run.seed = 42;
    o.proposal = proposal;
    o_run.threads = 1;
    const Estimate one = runSubsetSimulation(g, o, o_run);
    EXPECT_EQ(levelsOf(one).threads_used, 1);
    for (const int threads : {2, 16}) {
      o_run.threads = threads;
      const Estimate many = runSubsetSimulation(g, o, o_run);
      EXPECT_EQ(levelsOf(many).threads_given, threads);
      EXPECT_LE(levelsOf(many).threads_used, threads);
      std::printf("%s, %d threads: %d used\n", toString(proposal), threads, levelsOf(many).threads_used);
      expectIdentical(one, many, threads);
    }
  }
}

TEST(SubsetSimulation, SeedsChangeTheEstimate) {
  const LinearLimitState g(normalSfQuantile(1e-5), fixedDirection());
  SubsetOptions o;
  RunControl o_run;
  o.samples_per_level = 1000;
  const double first = runSubsetSimulation(g, o, o_run).p;
  o_run.seed = 2;
  EXPECT_NE(runSubsetSimulation(g, o, o_run).p, first);
}

TEST(SubsetSimulation, StoppingRules) {
  SubsetOptions o;
  o.samples_per_level = 1000;
  o.max_levels = 4;
  // Every sample fails: level 0 alone, pf = 1.
  const Estimate all = runSubsetSimulation(ConstantLimitState(-1.0), o);
  EXPECT_EQ(all.p, 1.0);
  EXPECT_EQ(levelsOf(all).levels.size(), 1u);
  EXPECT_EQ(all.failures, 1000u);  // the last level's
  EXPECT_EQ(all.evaluations, 1000u);
  EXPECT_EQ(all.stop_reason, StopReason::kFailureLevel);
  // No sample ever fails: stops at max_levels with pf = 0.
  const Estimate none = runSubsetSimulation(ConstantLimitState(1.0), o);
  EXPECT_EQ(none.p, 0.0);
  EXPECT_EQ(levelsOf(none).levels.size(), 4u);
  EXPECT_EQ(none.failures, 0u);
  EXPECT_FALSE(none.reliable);
  EXPECT_EQ(none.stop_reason, StopReason::kMaxLevels);
  EXPECT_TRUE(std::isinf(none.cov));
  // N samples at level 0, then N - p0 N new ones per level (the seeds are not re-evaluated).
  EXPECT_EQ(none.evaluations, 1000u + 3u * 900u);
  EXPECT_THROW(runSubsetSimulation(ConstantLimitState(std::nan("")), o), InputError);
}

std::string errorOf(const SubsetOptions& o) {
  try {
    (void)runSubsetSimulation(ConstantLimitState(1.0), o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SubsetSimulation, OptionValidationNamesTheOptionAndTheValue) {
  EXPECT_TRUE(SubsetOptions{}.isValid());
  SubsetOptions o;
  RunControl run;
  o.level_probability = 0.75;
  ASSERT_TRUE(o.validationError());
  EXPECT_EQ(o.validationError()->field, "level_probability");
  EXPECT_NE(o.validationError()->constraint.find("must lie in (0, 0.5]"), std::string::npos);
  EXPECT_EQ(o.validationError()->value, "0.75");
  o = {};
  o.samples_per_level = 1005;
  o.level_probability = 0.5;
  EXPECT_NE(errorOf(o).find("samples_per_level x level_probability"), std::string::npos);
  EXPECT_NE(errorOf(o).find("1005 x 0.5 = 502.5"), std::string::npos);
  o = {};
  o.samples_per_level = 5;
  EXPECT_NE(errorOf(o).find("5 x 0.10000000000000001"), std::string::npos);  // 0.5 chains
  o = {};
  o.samples_per_level = 1000;
  o.level_probability = 0.3;  // 300 chains of length 3.33
  EXPECT_NE(errorOf(o).find("samples_per_level: must be a multiple"), std::string::npos);
  o = {};
  o.max_levels = 0;
  EXPECT_NE(errorOf(o).find("max_levels: must be >= 1, got 0"), std::string::npos);
  o = {};
  EXPECT_THROW(runSubsetSimulation(ConstantLimitState(1.0), o, RunControl::of(1, -2)), InputError);
  EXPECT_EQ(RunControl::of(1, -2).validationError()->message(),
            "threads: must be >= 0 (0: all cores), got -2");
  o = {};
  EXPECT_FALSE(parseName<SubsetProposal>("gibbs"));  // a name outside the table has no value
  EXPECT_EQ(parseName<SubsetProposal>("modified-metropolis"), SubsetProposal::kModifiedMetropolis);
  o.proposal_correlation = 1.0;
  EXPECT_NE(errorOf(o).find("proposal_correlation: must lie in [0, 1), got 1"), std::string::npos);
  o = {};
  o.proposal_spread = -0.5;
  EXPECT_NE(errorOf(o).find("proposal_spread"), std::string::npos);
  EXPECT_NE(errorOf(o).find("-0.5"), std::string::npos);
}

}  // namespace
}  // namespace mmrel::mc
