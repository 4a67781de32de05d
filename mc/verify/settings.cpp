#include "mmrel/mc/verify/settings.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <variant>

#include "mmrel/core/base/error.hpp"

namespace mmrel::mc {

namespace {

static_assert(std::is_same_v<std::size_t, std::uint64_t>, "counts are std::uint64_t and std::size_t alike");

using Field = std::variant<std::uint64_t*, int*, double*, bool*, std::string*, Estimator*, SubsetProposal*,
                           MultipleTesting*, SampledModel*>;

struct Setting {
  const char* path;
  Field (*field)(VerifyOptions&);
  const char* description;
};

// The one table of settings; its order is the documentation's (docs/cli.md, "Every setting").
#define MMREL_SETTING(path, member, description)                           \
  Setting {                                                                \
    path, [](VerifyOptions& o) -> Field { return &o.member; }, description \
  }
const std::vector<Setting>& settingTable() {
  static const std::vector<Setting> table = {
      MMREL_SETTING("estimator", estimator, "crude, is, subset or auto"),
      MMREL_SETTING(
          "confidence", confidence,
          "of the whole report's verdicts (family-wise), or of each with multiple_testing none, in (0, 1)"),
      MMREL_SETTING(
          "sampled_model", sampled_model,
          "exact: the nonlinear kinematics; linear: the first-order error model e = J u (crude only)"),
      MMREL_SETTING(
          "multiple_testing", multiple_testing,
          "sidak: every interval at confidence^(1/m) over the m checked intervals; none: each at confidence"),
      MMREL_SETTING("analytic_only", analytic_only, "the geometry and the analytic values only"),
      MMREL_SETTING("crude.samples", crude.samples, "crude: the sample count (the maximum with a target)"),
      MMREL_SETTING("crude.target_rel_halfwidth", crude.target_rel_halfwidth,
                    "crude: stop at this relative half-width of the target figure (0: off)"),
      MMREL_SETTING("crude.target", crude.target,
                    "crude: the target's figure (series, parallel, system, R2')"),
      MMREL_SETTING("crude.block_size", crude.block_size, "crude: samples per block (changes the numbers)"),
      MMREL_SETTING("crude.sampled_sensitivities", crude.sampled_sensitivities,
                    "crude: also every figure's score-function dPf/dsigma"),
      MMREL_SETTING("rare.max_samples_per_figure", rare.max_samples_per_figure,
                    "is / subset: the most samples of one figure (subset: per level)"),
      MMREL_SETTING("rare.importance.target_cov", rare.importance.target_cov,
                    "is: stop at this CoV (0: off)"),
      MMREL_SETTING("rare.importance.min_samples", rare.importance.min_samples,
                    "is: samples before the target CoV may stop a figure"),
      MMREL_SETTING("rare.importance.block_size", rare.importance.block_size, "is: samples per block"),
      MMREL_SETTING("rare.importance.control_variate", rare.importance.control_variate,
                    "is: the control-variate estimate is the headline where it is reliable"),
      MMREL_SETTING("rare.importance.defensive_weight", rare.importance.defensive_weight,
                    "is: the proposal's weight of the nominal density, in (0, 1]"),
      MMREL_SETTING("rare.importance.max_centres", rare.importance.max_centres,
                    "is: the proposal's heaviest centres kept"),
      MMREL_SETTING("rare.importance.merge_radius", rare.importance.merge_radius,
                    "is: centres closer than this to a heavier one are merged (0: off)"),
      MMREL_SETTING("rare.subset.target_cov", rare.subset.target_cov,
                    "subset: a second run where the first misses this CoV (0: off)"),
      MMREL_SETTING("rare.subset.first_run.samples_per_level", rare.subset.first_run.samples_per_level,
                    "subset: N of the first run"),
      MMREL_SETTING("rare.subset.first_run.level_probability", rare.subset.first_run.level_probability,
                    "subset: p0, the conditional probability of each intermediate level"),
      MMREL_SETTING("rare.subset.first_run.max_levels", rare.subset.first_run.max_levels,
                    "subset: levels including level 0"),
      MMREL_SETTING("rare.subset.first_run.proposal", rare.subset.first_run.proposal,
                    "subset: the chains' move"),
      MMREL_SETTING("rare.subset.first_run.proposal_correlation", rare.subset.first_run.proposal_correlation,
                    "subset: r of conditional-normal, in [0, 1)"),
      MMREL_SETTING("rare.subset.first_run.proposal_spread", rare.subset.first_run.proposal_spread,
                    "subset: the step sd of modified-metropolis"),
      MMREL_SETTING("analysis.model.relative_tolerance", analysis.model.relative_tolerance,
                    "the first-order model's pairs and triples: the relative error asked for"),
      MMREL_SETTING("analysis.model.max_evaluations", analysis.model.max_evaluations,
                    "integrand evaluations per pair"),
      MMREL_SETTING("analysis.model.max_triple_evaluations", analysis.model.max_triple_evaluations,
                    "integrand evaluations per triple (below its first levels: quasi-Monte Carlo)"),
      MMREL_SETTING("analysis.model.qmc_points", analysis.model.qmc_points,
                    "quasi-Monte Carlo points per triple without a joint density"),
      MMREL_SETTING("analysis.step_pairs.qmc_points", analysis.step_pairs.qmc_points,
                    "a task's consecutive steps: directions per pair"),
      MMREL_SETTING("analysis.first_order_model", analysis.first_order_model,
                    "compute the first-order model's pairs, triples and bounds"),
      MMREL_SETTING("analysis.max_all_pair_steps", analysis.max_all_pair_steps,
                    "a task's paths of at most this many steps get bounds from every pair of steps"),
      MMREL_SETTING("form.max_iterations", form.max_iterations, "HL-RF iterations per design-point search"),
      MMREL_SETTING("form.step_tolerance", form.step_tolerance, "HL-RF convergence: the step"),
      MMREL_SETTING("form.value_tolerance", form.value_tolerance, "HL-RF convergence: |g| against |g(0)|"),
      MMREL_SETTING("form.difference_step", form.difference_step, "the gradient's central-difference step"),
      MMREL_SETTING("form.hessian_step", form.hessian_step, "the Hessian's central-difference step"),
      MMREL_SETTING("form.compute_sorm", form.compute_sorm, "curvatures and SORM at every design point"),
      MMREL_SETTING("form.distinct_tolerance", form.distinct_tolerance,
                    "two design points closer than this times |beta| are one"),
      MMREL_SETTING("form.max_design_points", form.max_design_points, "distinct design points collected"),
      MMREL_SETTING("ik.position_tolerance_mm", ik.position_tolerance_mm, "an IK solution's position error"),
      MMREL_SETTING("ik.orientation_tolerance_rad", ik.orientation_tolerance_rad,
                    "an IK solution's orientation error"),
      MMREL_SETTING("ik.max_iterations", ik.max_iterations, "damped-least-squares iterations per start"),
      MMREL_SETTING("ik.damping_mm", ik.damping_mm, "the damping factor"),
      MMREL_SETTING("ik.extra_starts", ik.extra_starts, "starts beyond the reference configuration"),
      MMREL_SETTING("ik.orientation_weight_mm", ik.orientation_weight_mm,
                    "orientation error against position error, mm per radian"),
      MMREL_SETTING("task.samples", task.samples, "a task's crude run: its samples"),
      MMREL_SETTING("task.estimator", task.estimator, "a task's first passages: crude, is or auto"),
      MMREL_SETTING("cell.samples", cell.samples, "the cell as built: its crude run's samples"),
  };
  return table;
}
#undef MMREL_SETTING

// The shortest text that reads back to the same double.
std::string numberText(double v) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return error == std::errc() ? std::string(buffer, end) : "nan";
}

SettingType typeOf(const Field& f) {
  if (std::holds_alternative<std::uint64_t*>(f)) return SettingType::kCount;
  if (std::holds_alternative<int*>(f)) return SettingType::kInteger;
  if (std::holds_alternative<double*>(f)) return SettingType::kNumber;
  if (std::holds_alternative<bool*>(f)) return SettingType::kBoolean;
  if (std::holds_alternative<std::string*>(f)) return SettingType::kText;
  return SettingType::kName;
}

struct FieldText {
  std::string operator()(std::uint64_t* v) const { return std::to_string(*v); }
  std::string operator()(int* v) const { return std::to_string(*v); }
  std::string operator()(double* v) const { return numberText(*v); }
  std::string operator()(bool* v) const { return *v ? "true" : "false"; }
  std::string operator()(std::string* v) const { return *v; }
  template <NamedEnum E>
  std::string operator()(E* v) const {
    return toString(*v);
  }
};

struct FieldNames {
  template <class T>
  std::vector<std::string> operator()(T*) const {
    if constexpr (NamedEnum<T>) return namesOf<T>();
    return {};
  }
};

// An integer in digits, or an integral number ("1e6") within [low, high].
std::optional<double> integralValue(std::string_view text, double low, double high) {
  std::int64_t digits = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), digits);
  if (error == std::errc() && end == text.data() + text.size()) {
    if (digits < low || digits > high) return std::nullopt;
    return static_cast<double>(digits);
  }
  double v = 0.0;
  const auto [end2, error2] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (error2 != std::errc() || end2 != text.data() + text.size() || !std::isfinite(v) || v != std::floor(v) ||
      v < low || v > high)
    return std::nullopt;
  return v;
}

struct FieldParser {
  std::string_view text;
  std::string path;

  [[noreturn]] void fail(const std::string& constraint) const {
    throw InputError(ValidationError{path, constraint, std::string(text)});
  }
  void operator()(std::uint64_t* v) const {
    // The digits' range is checked exactly; an integral number below 2^63 is exact enough for a count.
    std::uint64_t digits = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), digits);
    if (error == std::errc() && end == text.data() + text.size()) {
      *v = digits;
      return;
    }
    const std::optional<double> x = integralValue(text, 0.0, 9.2e18);
    if (!x) fail("expected a count (an integer >= 0)");
    *v = static_cast<std::uint64_t>(*x);
  }
  void operator()(int* v) const {
    const std::optional<double> x =
        integralValue(text, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    if (!x) fail("expected an integer");
    *v = static_cast<int>(*x);
  }
  void operator()(double* v) const {
    double x = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(x))
      fail("expected a finite number");
    *v = x;
  }
  void operator()(bool* v) const {
    if (text == "true" || text == "1") {
      *v = true;
    } else if (text == "false" || text == "0") {
      *v = false;
    } else {
      fail("expected true or false");
    }
  }
  void operator()(std::string* v) const { *v = std::string(text); }
  template <NamedEnum E>
  void operator()(E* v) const {
    const std::optional<E> e = parseName<E>(text);
    if (!e) fail("expected " + nameList<E>());
    *v = *e;
  }
};

const Setting& settingOf(std::string_view path) {
  for (const Setting& s : settingTable())
    if (path == s.path) return s;
  std::string valid;
  for (const Setting& s : settingTable()) valid += std::string(valid.empty() ? "" : ", ") + s.path;
  throw InputError(ValidationError{std::string(path), "no such setting; the settings are " + valid, ""});
}

}  // namespace

std::vector<SettingInfo> verifySettings(const VerifyOptions& options) {
  VerifyOptions copy = options;  // the accessors take a mutable struct; nothing is changed
  std::vector<SettingInfo> settings;
  for (const Setting& s : settingTable()) {
    const Field f = s.field(copy);
    settings.push_back(
        {s.path, typeOf(f), std::visit(FieldText{}, f), std::visit(FieldNames{}, f), s.description});
  }
  return settings;
}

void applySetting(VerifyOptions& options, std::string_view path, std::string_view value) {
  const Setting& s = settingOf(path);
  std::visit(FieldParser{value, s.path}, s.field(options));
}

void applySettingAssignment(VerifyOptions& options, std::string_view assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos)
    throw InputError(ValidationError{std::string(assignment), "expected PATH=VALUE", ""});
  applySetting(options, assignment.substr(0, equals), assignment.substr(equals + 1));
}

}  // namespace mmrel::mc
