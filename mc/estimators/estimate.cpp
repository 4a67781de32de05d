#include "mmrel/mc/estimators/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <boost/math/distributions/beta.hpp>
#include <boost/math/special_functions/beta.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/correlation.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"

namespace mmrel::mc {

namespace {
void checkConfidence(double confidence) {
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0)) {
    throw InputError("confidence: must lie in (0, 1), got " + formatValue(confidence));
  }
}
}  // namespace

double Estimate::relativeHalfWidth() const {
  if (!(p > 0.0)) return std::numeric_limits<double>::infinity();
  return 0.5 * interval.length() / p;
}

Interval clopperPearson(std::uint64_t k, std::uint64_t n, double confidence) {
  checkConfidence(confidence);
  if (n == 0) throw InputError("samples: must be > 0, got 0");
  if (k > n) throw InputError("failures: cannot exceed the samples");
  const double alpha = 1.0 - confidence;
  const double kd = static_cast<double>(k), nd = static_cast<double>(n);
  Interval i;
  i.lower = k == 0 ? 0.0 : boost::math::ibeta_inv(kd, nd - kd + 1.0, alpha / 2.0);
  i.upper = k == n ? 1.0 : boost::math::ibetac_inv(kd + 1.0, nd - kd, alpha / 2.0);
  return i;
}

Interval wilsonInterval(std::uint64_t k, std::uint64_t n, double confidence) {
  checkConfidence(confidence);
  if (n == 0) throw InputError("samples: must be > 0, got 0");
  const double z = normalSfQuantile((1.0 - confidence) / 2.0);
  const double nd = static_cast<double>(n), p = static_cast<double>(k) / nd;
  const double denom = 1.0 + z * z / nd;
  const double centre = (p + z * z / (2.0 * nd)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nd + z * z / (4.0 * nd * nd)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Estimate crudeEstimate(std::uint64_t k, std::uint64_t n, double confidence) {
  if (n == 0) throw InputError("samples: must be > 0, got 0");
  if (k > n) throw InputError("failures: cannot exceed the samples");
  Estimate e;
  e.estimator = Estimator::kCrude;
  e.detail = CrudeDetail{};
  e.failures = k;
  e.samples = n;
  e.evaluations = n;
  setConfidence(e, confidence);
  e.p = static_cast<double>(k) / static_cast<double>(n);
  e.standard_error = std::sqrt(e.p * (1.0 - e.p) / static_cast<double>(n));
  // At p = 0 the CoV is infinite (the JSON writes it as null, like every non-finite number).
  e.cov = e.p > 0.0 ? e.standard_error / e.p : std::numeric_limits<double>::infinity();
  e.ess = static_cast<double>(n);
  e.reliable = true;
  return e;
}

Verdict verdictOf(const Estimate& estimate, const Interval& analytic) {
  const Interval& ci = estimate.interval;
  if (!estimate.reliable || !std::isfinite(analytic.lower) || !std::isfinite(analytic.upper))
    return Verdict::kUndecided;
  // A value outside [0, 1] (a SORM formula that has broken down) is not a probability to check.
  if (analytic.lower < 0.0 || analytic.upper > 1.0) return Verdict::kUndecided;
  if (analytic.lower == analytic.upper)
    return ci.contains(analytic.lower) ? Verdict::kInside : Verdict::kOutside;
  if (analytic.lower <= ci.lower && ci.upper <= analytic.upper) return Verdict::kInside;
  if (ci.upper < analytic.lower || ci.lower > analytic.upper) return Verdict::kOutside;
  return Verdict::kUndecided;
}

Verdict verdictOf(const Estimate& estimate, const Interval& analytic, double error) {
  if (!(error > 0.0)) return verdictOf(estimate, analytic);
  if (!estimate.reliable || !std::isfinite(analytic.lower) || !std::isfinite(analytic.upper) ||
      !std::isfinite(error))
    return Verdict::kUndecided;
  const Interval widened{analytic.lower - error, analytic.upper + error};
  if (analytic.lower != analytic.upper)
    return verdictOf(estimate, {std::max(0.0, widened.lower), std::min(1.0, widened.upper)});
  const Interval& ci = estimate.interval;
  if (ci.lower <= widened.lower && widened.upper <= ci.upper) return Verdict::kInside;
  if (ci.upper < widened.lower || ci.lower > widened.upper) return Verdict::kOutside;
  return Verdict::kUndecided;
}

namespace {

// Which interval an estimate carries, by what made it: a count's exact binomial interval (crude), the
// normal interval of a weighted mean (importance sampling, and crude on the scalar path with the
// control variate, which is the same estimator with every weight 1), or subset simulation's.
enum class IntervalRule { kBinomial, kNormal, kSubset };
IntervalRule intervalRule(const Estimate& e) {
  if (e.subset() != nullptr || e.estimator == Estimator::kSubsetSimulation) return IntervalRule::kSubset;
  if (e.importance() != nullptr || e.estimator == Estimator::kImportanceSampling)
    return IntervalRule::kNormal;
  return IntervalRule::kBinomial;
}

}  // namespace

void setConfidence(Estimate& e, double confidence) {
  checkConfidence(confidence);
  e.confidence = confidence;
  const double z = normalSfQuantile((1.0 - confidence) / 2.0);  // not 0.5 + c / 2, which rounds to 1
  switch (intervalRule(e)) {
    case IntervalRule::kBinomial:
      e.interval = clopperPearson(e.failures, e.samples, confidence);
      if (CrudeDetail* crude = std::get_if<CrudeDetail>(&e.detail))
        crude->wilson = wilsonInterval(e.failures, e.samples, confidence);
      return;
    case IntervalRule::kNormal:
      e.interval = {std::max(0.0, e.p - z * e.standard_error), std::min(1.0, e.p + z * e.standard_error)};
      return;
    case IntervalRule::kSubset:
      e.interval = e.reliable ? Interval{std::max(0.0, e.p * (1.0 - z * e.cov)),
                                         std::min(1.0, e.p * (1.0 + z * e.cov))}
                              : Interval{0.0, 1.0};
      return;
  }
}

namespace {

// The two-sided p-value of the single value v (verdictOf's rule for a value, inverted).
double pValueAt(const Estimate& e, double v) {
  const IntervalRule rule = intervalRule(e);
  if (rule == IntervalRule::kBinomial) {
    const double k = static_cast<double>(e.failures), n = static_cast<double>(e.samples);
    // P_v(X >= k) = I_v(k, n - k + 1) and P_v(X <= k) = 1 - I_v(k + 1, n - k), the tails whose
    // alpha / 2 quantiles are the Clopper-Pearson ends.
    const double upper_tail = e.failures == 0 ? 1.0 : v <= 0.0 ? 0.0 : boost::math::ibeta(k, n - k + 1.0, v);
    const double lower_tail = e.failures == e.samples ? 1.0
                              : v >= 1.0              ? 0.0
                                                      : boost::math::ibetac(k + 1.0, n - k, v);
    return std::min(1.0, 2.0 * std::min(upper_tail, lower_tail));
  }
  const double se = rule == IntervalRule::kSubset ? e.p * e.cov : e.standard_error;
  return std::min(1.0, 2.0 * normalSf(std::abs(e.p - v) / se));
}

}  // namespace

double pValueOf(const Estimate& e, const Interval& analytic, double error) {
  // The guards of verdictOf: with a stated error the value or interval widened by it (an infinite error
  // decides nothing); without one, only a probability in [0, 1] is checked.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!e.reliable || !std::isfinite(analytic.lower) || !std::isfinite(analytic.upper)) return nan;
  Interval hypothesis = analytic;
  if (error > 0.0) {
    if (!std::isfinite(error)) return nan;
    hypothesis = {std::max(0.0, analytic.lower - error), std::min(1.0, analytic.upper + error)};
  } else if (analytic.lower < 0.0 || analytic.upper > 1.0) {
    return nan;
  }
  if (hypothesis.contains(e.p)) return 1.0;
  return pValueAt(e, e.p < hypothesis.lower ? hypothesis.lower : hypothesis.upper);
}

SampledSensitivity sampledSensitivity(int arm, int input, double sigma, double sum, double sum2,
                                      std::uint64_t samples) {
  const double n = static_cast<double>(samples);
  SampledSensitivity s{arm, input, sigma, 0.0, 0.0};
  if (samples < 2) return s;
  const double mean = sum / n;
  const double var = std::max(0.0, sum2 / n - mean * mean) * n / (n - 1.0);
  s.dpf_dsigma = mean / sigma;
  s.standard_error = std::sqrt(var / n) / sigma;
  return s;
}

Interval sensitivityInterval(const SampledSensitivity& sampled, double confidence) {
  const double z = normalSfQuantile((1.0 - confidence) / 2.0);
  return {sampled.dpf_dsigma - z * sampled.standard_error, sampled.dpf_dsigma + z * sampled.standard_error};
}

Verdict verdictOf(const SampledSensitivity& sampled, double analytic, double confidence) {
  if (!(sampled.standard_error > 0.0) || !std::isfinite(analytic)) return Verdict::kUndecided;
  const Interval i = sensitivityInterval(sampled, confidence);
  return analytic >= i.lower && analytic <= i.upper ? Verdict::kInside : Verdict::kOutside;
}

double impliedCorrelation(double p_i, double p_j, double p_ij) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(p_i > 0.0 && p_i < 1.0 && p_j > 0.0 && p_j < 1.0)) return nan;
  const double h = -normalSfQuantile(p_i), k = -normalSfQuantile(p_j);  // Phi^-1(p)
  const double low = bivariateNormalCdf(h, k, -1.0), high = bivariateNormalCdf(h, k, 1.0);
  // At the ends of the attainable range (no joint failure seen, or every failure joint) only a bound on
  // rho is known, not a value.
  if (!(p_ij > low && p_ij < high)) return nan;
  return mmrel::impliedCorrelation(-h, -k, p_ij);  // the model's implied rho, with the sampled marginals
}

}  // namespace mmrel::mc
