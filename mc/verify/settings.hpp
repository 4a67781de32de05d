#pragma once
// Every setting of a verification by its path in VerifyOptions ("rare.importance.block_size"), so that
// a front end reaches each one without a flag or a keyword of its own: the command line's
// `--set PATH=VALUE`, Python's `verify(..., settings={PATH: VALUE})`. The paths are those
// VerifyOptions::validationError() names.
#include <string>
#include <string_view>
#include <vector>

#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc {

/// What a setting's value is: an unsigned count, a signed integer, a real number, true / false, one
/// name of a closed set, or free text (a figure's name).
enum class SettingType { kCount, kInteger, kNumber, kBoolean, kName, kText };
constexpr std::array<Named<SettingType>, 6> nameTable(SettingType) {
  return {{{SettingType::kCount, "count"},
           {SettingType::kInteger, "integer"},
           {SettingType::kNumber, "number"},
           {SettingType::kBoolean, "boolean"},
           {SettingType::kName, "name"},
           {SettingType::kText, "text"}}};
}

struct SettingInfo {
  std::string path;
  SettingType type = SettingType::kNumber;
  std::string value;               ///< its value in the options it was read from, as text
  std::vector<std::string> names;  ///< kName: the names it takes
  std::string description;
};

/// Every setting with its value in `options` (the defaults for VerifyOptions{}), in a fixed order.
std::vector<SettingInfo> verifySettings(const VerifyOptions& options = {});

/// Sets one setting from its text: counts and integers in digits or as an integral number ("1e6"),
/// numbers finite, booleans true / false / 1 / 0, names from the setting's set. Throws InputError
/// with a ValidationError naming the path and the value (an unknown path: the valid ones). The
/// options' own constraints are checked by their validationError(), as verify() does.
void applySetting(VerifyOptions& options, std::string_view path, std::string_view value);

/// "PATH=VALUE" (the command line's form). Throws InputError without the '='.
void applySettingAssignment(VerifyOptions& options, std::string_view assignment);

}  // namespace mmrel::mc
