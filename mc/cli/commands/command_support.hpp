#pragma once
// What the subcommands share: the scenario and JSON options, strict number syntax for the options
// CLI11 converts leniently, library option errors in the command line's terms, the processes of a
// run, and the table of subcommand runners.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/process_group.hpp"

namespace mmrel::cli {

struct CommonOptions {
  std::string scenario_path;  // empty: the embedded default
  std::string json_target;    // empty: no JSON; "-": stdout
};

/// The scenario the options name, or the embedded default; first checkJsonTarget, so that a run does
/// not fail at its end.
Scenario load(const CommonOptions& o);
/// --json names a file mmrel may write: not a device, FIFO, link or directory, not one of `inputs`.
void checkJsonTarget(const std::string& target, const std::vector<std::string>& inputs);
/// The scenario's text (the checkpoint's identity hashes it).
std::string scenarioText(const CommonOptions& o);
/// Where the text report goes: stdout, unless the JSON does.
std::ostream* textStream(const CommonOptions& o);
void addJsonOption(CLI::App* sub, CommonOptions& o);

/// A finite number in the strict syntax (no empty text, no trailing characters), or nothing.
std::optional<double> parseFiniteNumber(std::string_view text);
const CLI::Validator& finiteNumber();
/// An integer in [low, high] in digits only (no sign, no exponent): one message for both ways to be wrong.
CLI::Validator unsignedInteger(std::uint64_t low = 0, std::uint64_t high = UINT64_MAX);
/// --threads: an integer >= 0 (workers are capped at the machine's cores).
CLI::Validator threadCount();
/// "1,2,3" into numbers; an empty element (",", "1,,2", "1,") is an error naming its position.
std::vector<double> parseNumberList(const std::string& flag, const std::string& text);

/// The flag of a library option: "target_cov" is --target-cov.
std::string flagOf(const std::string& field);
/// A library option error ("target_cov: ...") in the command line's terms ("--target-cov: ...").
InputError optionError(const ValidationError& violation);

/// The processes a run is spread over (null: this process alone), and whether this one renders.
std::shared_ptr<const mc::ProcessGroup>& processGroup();
bool renders();

/// The runner of each subcommand, by name, registered with its options.
std::map<std::string, std::function<int()>>& runners();

void registerRun(CLI::App& app);
void registerCalibrate(CLI::App& app);
void registerSensitivity(CLI::App& app);
void registerBounds(CLI::App& app);
void registerPaper(CLI::App& app);

}  // namespace mmrel::cli
