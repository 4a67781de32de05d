#include "commands/command_support.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>

#include "mmrel/core/io/input_file.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace mmrel::cli {

namespace {

std::string numberError(std::string_view text) {
  return text.empty() ? "expected a number, got an empty value"
                      : "expected a finite number, got \"" + std::string(text) + "\"";
}

}  // namespace

Scenario load(const CommonOptions& o) {
  checkJsonTarget(o.json_target, {o.scenario_path});
  return o.scenario_path.empty() ? defaultScenario() : loadScenarioFile(o.scenario_path);
}

void checkJsonTarget(const std::string& target, const std::vector<std::string>& inputs) {
  if (!target.empty() && target != "-") checkOutputPath("--json", target, inputs);
}

// Text goes to stdout unless the JSON does.
std::ostream* textStream(const CommonOptions& o) {
  static std::ostream null_stream(nullptr);
  return o.json_target == "-" ? &null_stream : &std::cout;
}

// Strict number syntax for options whose CLI11 conversion is lenient: an empty text (--beta "" became
// one beta of 0, --beta 1,,2 two), a sign on an unsigned integer (--seed -1 wrapped to 2^64 - 1) or one
// out of range (--seed 2^64 was clipped) is an error naming the text. Each element of a
// comma-separated list is checked on its own.
std::optional<double> parseFiniteNumber(std::string_view text) {
  if (text.size() > 1 && text[0] == '+') text.remove_prefix(1);  // from_chars takes no '+'
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

const CLI::Validator& finiteNumber() {
  static const CLI::Validator validator(
      [](std::string& text) { return parseFiniteNumber(text) ? std::string() : numberError(text); },
      "NUMBER");
  return validator;
}

// "1,2,3" into numbers; an empty element (",", "1,,2", "1,") is an error naming its position.
std::vector<double> parseNumberList(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  for (std::size_t element = 1;; ++element) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string_view item(text.data() + start, comma - start);
    const std::optional<double> value = parseFiniteNumber(item);
    if (!value) throw InputError(flag + ": element " + std::to_string(element) + ": " + numberError(item));
    values.push_back(*value);
    if (comma == text.size()) return values;
    start = comma + 1;
  }
}

CLI::Validator unsignedInteger(std::uint64_t low, std::uint64_t high) {
  const std::string range = "[" + std::to_string(low) + ", " + std::to_string(high) + "]";
  return CLI::Validator(
      [low, high, range](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (ec != std::errc() || ptr != end || text.empty() || value < low || value > high)
          return "expected an integer in " + range + ", got \"" + text + "\"";
        return std::string();
      },
      "UINT");
}

CLI::Validator threadCount() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        int value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (ec != std::errc() || ptr != end || text.empty() || value < 0)
          return "expected a thread count, an integer >= 0 (0: all cores), got \"" + text + "\"";
        return std::string();
      },
      "INT");
}

void addJsonOption(CLI::App* sub, CommonOptions& o) {
  sub->add_option("--json", o.json_target, "Also write the report as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
}

std::string flagOf(const std::string& field) {
  // The options one flag sets: --samples is crude's count and is / subset's limit per figure,
  // --target-cov both rare-event estimators'; the crude sampler names --target target_quantity.
  static const std::map<std::string, std::string> flags = {
      {"crude.samples", "--samples"},
      {"rare.max_samples_per_figure", "--samples"},
      {"crude.target", "--target"},
      {"target_quantity", "--target"},
      {"crude.target_rel_halfwidth", "--target-rel-halfwidth"},
      {"rare.importance.target_cov", "--target-cov"},
      {"rare.subset.target_cov", "--target-cov"},
      {"rare.importance.control_variate", "--control-variate"},
      {"crude.sampled_sensitivities", "--sampled-sensitivities"},
      {"task.samples", "--task-samples"},
      {"task.estimator", "--task-estimator"}};
  if (const auto it = flags.find(field); it != flags.end()) return it->second;
  if (field.find('.') != std::string::npos) return "--set " + field;  // a setting without a flag of its own
  std::string flag = "--" + field;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

InputError optionError(const ValidationError& violation) {
  ValidationError in_flags = violation;
  in_flags.field = flagOf(violation.field);
  return InputError(in_flags);
}

std::shared_ptr<const mc::ProcessGroup>& processGroup() {
  static std::shared_ptr<const mc::ProcessGroup> group;
  return group;
}

// Rank 0 of the processes, or this process alone: the one that renders and writes files.
bool renders() {
  return !processGroup() || processGroup()->rank() == 0;
}

// Options live as long as the app; each subcommand's runner is looked up by name after parsing.
std::map<std::string, std::function<int()>>& runners() {
  static std::map<std::string, std::function<int()>> table;
  return table;
}

std::string scenarioText(const CommonOptions& o) {
  return o.scenario_path.empty() ? std::string(defaultScenarioText()) : readInputFile(o.scenario_path);
}

}  // namespace mmrel::cli
