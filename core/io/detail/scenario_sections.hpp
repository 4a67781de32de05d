#pragma once
// The scenario reader's parts (scenario.cpp reads the root): a JSON value with its JSON-pointer path,
// so that every error names where it is, and the parsers of the scenario's sections.
#include <cmath>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/base/names.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel::io_detail {

using nlohmann::json;

// A JSON value with its JSON-pointer path, so that every error names where it is.
class Node {
 public:
  Node(const json& value, std::string path, const std::string& source)
      : value_(&value), path_(std::move(path)), source_(&source) {}

  const json& raw() const { return *value_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(*source_ + ": " + (path_.empty() ? "/" : path_) + ": " + what + ", got " + shown());
  }
  std::string shown() const {
    std::string s = value_->dump();
    if (s.size() > 80) s = s.substr(0, 77) + "...";
    return s;
  }

  bool has(const std::string& key) const { return value_->is_object() && value_->contains(key); }
  Node at(const std::string& key) const {
    requireObject();
    if (!value_->contains(key)) {
      throw InputError(*source_ + ": " + path_ + "/" + key + ": required field is missing");
    }
    return Node((*value_)[key], path_ + "/" + key, *source_);
  }
  Node at(std::size_t index) const {
    return Node((*value_)[index], path_ + "/" + std::to_string(index), *source_);
  }

  void requireObject() const {
    if (!value_->is_object()) fail("expected an object");
  }
  std::size_t arraySize() const {
    if (!value_->is_array()) fail("expected an array");
    return value_->size();
  }
  void requireArraySize(std::size_t n) const {
    if (arraySize() != n) fail("expected an array of " + std::to_string(n) + " elements");
  }
  // Rejects keys not in `allowed` (keys starting with '_' are comments), so that a typo is not ignored.
  void allowOnly(std::initializer_list<const char*> allowed) const {
    requireObject();
    const std::set<std::string> keys(allowed.begin(), allowed.end());
    for (const auto& item : value_->items()) {
      if (!item.key().empty() && item.key()[0] == '_') continue;
      if (!keys.count(item.key())) {
        std::string list;
        for (const char* k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
        throw InputError(*source_ + ": " + path_ + "/" + item.key() + ": unknown field (allowed: " + list +
                         ")");
      }
    }
  }

  double number() const {
    // nlohmann parses NaN/Infinity literals as errors already; a string "NaN" lands here.
    if (!value_->is_number()) fail("expected a number");
    const double v = value_->get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double nonNegative() const {
    const double v = number();
    if (v < 0.0) fail("expected a number >= 0");
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0.0)) fail("expected a number > 0");
    return v;
  }
  std::string string() const {
    if (!value_->is_string()) fail("expected a string");
    return value_->get<std::string>();
  }
  std::vector<double> numbers(std::size_t n) const {
    requireArraySize(n);
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = at(i).number();
    return out;
  }
  // A number of magnitude at most `limit` (in `unit`).
  double bounded(double limit, const char* unit) const {
    const double v = number();
    if (std::fabs(v) > limit) fail("expected a magnitude of at most " + formatValue(limit) + " " + unit);
    return v;
  }
  double length() const { return bounded(kMaxLengthMm, "mm"); }
  // [x, y, z] mm (each a length), [a, b, c] deg.
  Pose6 pose() const {
    const std::vector<double> v = numbers(6);
    Pose6 p;
    std::copy(v.begin(), v.end(), p.begin());
    for (std::size_t i = 0; i < 3; ++i) p[i] = at(i).length();
    return p;
  }
  /// One of an enum's names (not those in `except`); an error lists them, quoted.
  template <NamedEnum E>
  E choice(std::initializer_list<E> except = {}) const {
    const std::optional<E> value = parseName<E>(string());
    bool refused = !value;
    for (E e : except) refused = refused || *value == e;
    if (refused) fail("expected " + quotedNameList<E>(except));
    return *value;
  }
  Eigen::Vector3d point() const {
    requireArraySize(3);
    return {at(0).length(), at(1).length(), at(2).length()};
  }

 private:
  const json* value_;
  std::string path_;
  const std::string* source_;
};

Eigen::VectorXd degreesToRadians(const std::vector<double>& deg);
RobotSpec parseRobot(const Node& node, const std::string& name);
CorrelationSpec parseCorrelation(const Node& node, std::size_t arm_count);
/// How far a given calibration point may lie from the nominal tool point of its touch configuration,
/// and the touches' nominal points from one rigid transform (mm).
inline constexpr double kTouchPointTolerance = 1e-3;
/// Point pairs (or touch configurations, which define them) or a given pose.
CalibrationSpec parseCalibration(const Node& node, const Scenario& s);
/// The scenario's `cell`: {"touch": {"noise_sigma", "clearance"}, "leader": "reported" | {"sensed":
/// {"sigma"}}}.
CellSpec parseCell(const Node& node);
/// The general system: exactly one of cut_sets, link_sets or k_out_of_n, over arm names ("R1") or
/// follower names ("R2'", with a leader), not both kinds.
System parseSystem(const Node& node, const Scenario& s);
/// {"samples": [{"t", "q"}, ...]} or {"waypoints": [...], "profile", "steps" | "time_step", "duration"};
/// degrees in, radians out.
Trajectory parseTrajectory(const Node& node, std::size_t dof);
TimeModel parseTimeModel(const Node& node);

}  // namespace mmrel::io_detail
