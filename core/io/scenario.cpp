#include "mmrel/core/io/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/io/input_file.hpp"

namespace mmrel {

namespace {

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
  Eigen::Vector3d point() const {
    requireArraySize(3);
    return {at(0).length(), at(1).length(), at(2).length()};
  }

 private:
  const json* value_;
  std::string path_;
  const std::string* source_;
};

Eigen::VectorXd degreesToRadians(const std::vector<double>& deg) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(deg.size()));
  for (std::size_t i = 0; i < deg.size(); ++i) r[static_cast<Eigen::Index>(i)] = angleToRad(deg[i]);
  return r;
}

// A sigma given as one number for every joint or as an array of one per joint, all in [0, limit].
Eigen::VectorXd perJointSigma(const Node& node, std::size_t n, double limit, const char* unit) {
  auto sigma = [&](const Node& value) {
    value.nonNegative();
    return value.bounded(limit, unit);
  };
  Eigen::VectorXd out(static_cast<Eigen::Index>(n));
  if (node.raw().is_number()) {
    out.setConstant(sigma(node));
    return out;
  }
  node.requireArraySize(n);
  for (std::size_t i = 0; i < n; ++i) out[static_cast<Eigen::Index>(i)] = sigma(node.at(i));
  return out;
}

RobotSpec parseRobot(const Node& node, const std::string& name) {
  node.allowOnly({"dh", "sigma", "clearance_sigma", "tool"});
  RobotSpec robot;
  robot.name = name;
  const Node dh = node.at("dh");
  const std::size_t n = dh.arraySize();
  if (n == 0) dh.fail("expected at least one DH row");
  for (std::size_t i = 0; i < n; ++i) {
    const Node row = dh.at(i);
    row.allowOnly({"a", "d", "alpha", "offset"});
    DhLink link;
    link.a = row.at("a").length();
    link.d = row.at("d").length();
    link.alpha = angleToRad(row.at("alpha").number());
    link.offset = row.has("offset") ? angleToRad(row.at("offset").number()) : 0.0;
    robot.links.push_back(link);
  }
  robot.random.sigma_a = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  robot.random.sigma_d = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  robot.random.sigma_clearance = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (node.has("sigma")) {
    const Node sigma = node.at("sigma");
    sigma.allowOnly({"a", "d"});
    if (sigma.has("a")) robot.random.sigma_a = perJointSigma(sigma.at("a"), n, kMaxLengthMm, "mm");
    if (sigma.has("d")) robot.random.sigma_d = perJointSigma(sigma.at("d"), n, kMaxLengthMm, "mm");
  }
  if (node.has("clearance_sigma")) {
    robot.random.sigma_clearance =
        perJointSigma(node.at("clearance_sigma"), n, kMaxClearanceSigmaDeg, "deg") * (kPi / 180.0);
  }
  robot.tool = node.has("tool") ? node.at("tool").pose() : Pose6{};
  return robot;
}

CorrelationSpec parseCorrelation(const Node& node, std::size_t arm_count) {
  node.allowOnly({"rho", "input_coupling"});
  CorrelationSpec c;
  if (node.has("input_coupling")) {
    const Node coupling = node.at("input_coupling");
    c.input_coupling = coupling.number();
    if (c.input_coupling < 0.0 || c.input_coupling >= 1.0) coupling.fail("expected a coupling in [0, 1)");
  }
  if (!node.has("rho")) return c;  // derived from the coupling
  const Node rho = node.at("rho");
  if (rho.raw().is_string()) {
    if (rho.string() == "derived") {
      c.kind = CorrelationSpec::Kind::kDerived;
    } else if (rho.string() == "implied") {
      c.kind = CorrelationSpec::Kind::kImplied;
    } else {
      rho.fail("expected a number in [-1, 1], a matrix, \"derived\" or \"implied\"");
    }
  } else if (rho.raw().is_number()) {
    c.kind = CorrelationSpec::Kind::kCommon;
    c.rho = rho.number();
    if (c.rho < -1.0 || c.rho > 1.0) rho.fail("expected a correlation in [-1, 1]");
  } else if (rho.raw().is_array()) {
    c.kind = CorrelationSpec::Kind::kMatrix;
    rho.requireArraySize(arm_count);
    const Eigen::Index m = static_cast<Eigen::Index>(arm_count);
    c.matrix.resize(m, m);
    for (std::size_t i = 0; i < arm_count; ++i) {
      const std::vector<double> row = rho.at(i).numbers(arm_count);
      for (std::size_t j = 0; j < arm_count; ++j) {
        const double v = row[j];
        if (v < -1.0 || v > 1.0) rho.at(i).at(j).fail("expected a correlation in [-1, 1]");
        if (i == j && v != 1.0) rho.at(i).at(j).fail("expected 1 on the diagonal");
        c.matrix(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v;
      }
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      for (Eigen::Index j = 0; j < i; ++j) {
        if (c.matrix(i, j) != c.matrix(j, i)) {
          rho.at(static_cast<std::size_t>(i))
              .at(static_cast<std::size_t>(j))
              .fail("expected a symmetric matrix");
        }
      }
    }
  } else {
    rho.fail("expected a number in [-1, 1], a matrix, \"derived\" or \"implied\"");
  }
  return c;
}

std::vector<Eigen::Vector3d> parsePoints(const Node& node) {
  const std::size_t n = node.arraySize();
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < n; ++i) points.push_back(node.at(i).point());
  return points;
}

CalibrationSpec parseCalibration(const Node& node, const Scenario& s) {
  node.allowOnly({"frames", "points_in_first", "points_in_second", "pose", "method"});
  CalibrationSpec c;
  const Node frames = node.at("frames");
  frames.requireArraySize(2);
  c.first = frames.at(0).string();
  c.second = frames.at(1).string();
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string& name = i == 0 ? c.first : c.second;
    if (s.armIndex(name) < 0) frames.at(i).fail("unknown arm");
  }
  if (c.first == c.second) frames.fail("expected two different arms");
  const bool has_points = node.has("points_in_first") || node.has("points_in_second");
  if (node.has("pose") == has_points) {
    node.fail("expected either \"pose\" or both \"points_in_first\" and \"points_in_second\"");
  }
  if (node.has("pose")) {
    c.pose = node.at("pose").pose();
    if (node.has("method")) node.at("method").fail("a given pose takes no method");
    return c;
  }
  c.points_in_first = parsePoints(node.at("points_in_first"));
  c.points_in_second = parsePoints(node.at("points_in_second"));
  if (c.points_in_first.size() != c.points_in_second.size()) {
    node.at("points_in_second")
        .fail("expected as many points as points_in_first (" + std::to_string(c.points_in_first.size()) +
              ")");
  }
  if (c.points_in_first.size() < 2) node.at("points_in_first").fail("expected at least 2 points");
  c.method = c.points_in_first.size() == 2 ? "two-point" : "least-squares";
  if (node.has("method")) {
    const Node method = node.at("method");
    c.method = method.string();
    if (c.method != "two-point" && c.method != "least-squares" && c.method != "umeyama") {
      method.fail("expected \"two-point\", \"least-squares\" or \"umeyama\"");
    }
    if (c.method == "two-point" && c.points_in_first.size() != 2)
      method.fail("two-point takes exactly 2 point pairs");
    if (c.method == "umeyama" && c.points_in_first.size() < 3)
      method.fail("umeyama needs at least 3 point pairs");
  }
  return c;
}

// The general system: exactly one of cut_sets, link_sets or k_out_of_n, over arm names ("R1") or
// follower names ("R2'", with a leader), not both kinds.
SystemSpec parseSystem(const Node& node, const Scenario& s) {
  node.allowOnly({"name", "cut_sets", "link_sets", "k_out_of_n"});
  SystemSpec spec;
  spec.name = node.has("name") ? node.at("name").string() : "system";
  const int given = static_cast<int>(node.has("cut_sets")) + static_cast<int>(node.has("link_sets")) +
                    static_cast<int>(node.has("k_out_of_n"));
  if (given != 1) node.fail("expected exactly one of cut_sets, link_sets, k_out_of_n");
  bool kind_known = false;
  auto componentIndex = [&](const Node& name_node) {
    const std::string name = name_node.string();
    const bool follower = !name.empty() && name.back() == '\'';
    const std::string arm = follower ? name.substr(0, name.size() - 1) : name;
    if (s.armIndex(arm) < 0) name_node.fail("unknown arm");
    if (follower) {
      if (!s.leader) name_node.fail("a follower (\"" + arm + "'\") needs a /leader");
      if (arm == s.leader->arm) name_node.fail("the leader is not a follower component");
    }
    spec.followers = (kind_known ? spec.followers : true) && follower;
    kind_known = true;
    const ComponentRef component{s.armIndex(arm), follower};
    const auto found = std::find(spec.components.begin(), spec.components.end(), component);
    if (found != spec.components.end()) return static_cast<int>(found - spec.components.begin());
    spec.components.push_back(component);
    return static_cast<int>(spec.components.size() - 1);
  };
  auto parseNames = [&](const Node& list) {
    std::vector<int> set;
    const std::size_t n = list.arraySize();
    if (n == 0) list.fail("expected at least one component name");
    for (std::size_t i = 0; i < n; ++i) {
      const int c = componentIndex(list.at(i));
      if (std::find(set.begin(), set.end(), c) != set.end()) list.at(i).fail("duplicate in this set");
      set.push_back(c);
    }
    return set;
  };
  if (node.has("k_out_of_n")) {
    const Node kn = node.at("k_out_of_n");
    kn.allowOnly({"k", "of"});
    spec.structure.kind = SystemStructure::Kind::kKOutOfN;
    if (kn.has("of")) {
      parseNames(kn.at("of"));
    } else {
      for (std::size_t a = 0; a < s.arms.size(); ++a) spec.components.push_back({static_cast<int>(a), false});
    }
    const Node k = kn.at("k");
    const double value = k.number();
    const int n = static_cast<int>(spec.components.size());
    if (value != std::floor(value) || value < 1 || value > n)
      k.fail("expected an integer in [1, " + std::to_string(n) + "] (the components that must work)");
    spec.structure.k = static_cast<int>(value);
  } else {
    const bool cuts = node.has("cut_sets");
    const Node sets = node.at(cuts ? "cut_sets" : "link_sets");
    spec.structure.kind = cuts ? SystemStructure::Kind::kCutSets : SystemStructure::Kind::kLinkSets;
    const std::size_t count = sets.arraySize();
    if (count == 0) sets.fail("expected at least one set");
    for (std::size_t i = 0; i < count; ++i) spec.structure.sets.push_back(parseNames(sets.at(i)));
  }
  spec.structure.components = static_cast<int>(spec.components.size());
  if (spec.structure.components > kMaxLpComponents) {
    node.fail("more than " + std::to_string(kMaxLpComponents) + " components (the LP bounds' limit)");
  }
  spec.structure.validate();
  return spec;
}

// A whole number in [lo, hi].
std::size_t count(const Node& node, std::size_t lo, std::size_t hi) {
  const double v = node.number();
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    node.fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<std::size_t>(v);
}

// The step count of waypoints: "steps", or "time_step" dividing "duration" into whole steps.
std::size_t waypointSteps(const Node& node, double duration) {
  if (node.has("steps") == node.has("time_step"))
    node.fail("expected exactly one of \"steps\" and \"time_step\"");
  if (node.has("steps")) return count(node.at("steps"), 2, kMaxTrajectorySteps);
  const Node dt = node.at("time_step");
  const double intervals = duration / dt.positive();
  if (std::abs(intervals - std::round(intervals)) > 1e-9 * intervals || std::round(intervals) < 1.0 ||
      std::round(intervals) + 1.0 > static_cast<double>(kMaxTrajectorySteps))
    dt.fail("expected a time step dividing the duration into 1 to " +
            std::to_string(kMaxTrajectorySteps - 1) + " whole steps");
  return static_cast<std::size_t>(std::round(intervals)) + 1;
}

// {"samples": [{"t", "q"}, ...]} or {"waypoints": [...], "profile", "steps" | "time_step", "duration"};
// degrees in, radians out.
Trajectory parseTrajectory(const Node& node, std::size_t dof) {
  node.allowOnly({"samples", "waypoints", "profile", "steps", "time_step", "duration"});
  if (node.has("samples") == node.has("waypoints"))
    node.fail("expected exactly one of \"samples\" and \"waypoints\"");
  if (node.has("samples")) {
    for (const char* key : {"profile", "steps", "time_step", "duration"})
      if (node.has(key)) node.at(key).fail("applies to waypoints only");
    const Node samples = node.at("samples");
    const std::size_t n = samples.arraySize();
    if (n == 0 || n > kMaxTrajectorySteps)
      samples.fail("expected 1 to " + std::to_string(kMaxTrajectorySteps) + " samples");
    Trajectory out;
    for (std::size_t k = 0; k < n; ++k) {
      const Node sample = samples.at(k);
      sample.allowOnly({"t", "q"});
      const double t = sample.at("t").number();
      if (k > 0 && !(t > out.t.back())) sample.at("t").fail("expected times in increasing order");
      out.t.push_back(t);
      out.q.push_back(degreesToRadians(sample.at("q").numbers(dof)));
    }
    return out;
  }
  const Node list = node.at("waypoints");
  const std::size_t n = list.arraySize();
  if (n < 2 || n > kMaxTrajectorySteps)
    list.fail("expected 2 to " + std::to_string(kMaxTrajectorySteps) + " waypoints");
  std::vector<Eigen::VectorXd> waypoints;
  for (std::size_t k = 0; k < n; ++k) waypoints.push_back(degreesToRadians(list.at(k).numbers(dof)));
  const std::string profile = node.at("profile").string();
  if (profile != "linear" && profile != "quintic")
    node.at("profile").fail("expected \"linear\" or \"quintic\"");
  const double duration = node.at("duration").positive();
  return interpolateWaypoints(waypoints,
                              profile == "linear" ? TrajectoryProfile::kLinear : TrajectoryProfile::kQuintic,
                              waypointSteps(node, duration), duration);
}

TimeModel parseTimeModel(const Node& node) {
  node.allowOnly({"clearance", "correlation_time"});
  TimeModel m;
  if (node.has("clearance")) {
    const Node clearance = node.at("clearance");
    const std::string name = clearance.string();
    if (name == "independent")
      m.clearance = ClearanceInTime::kIndependent;
    else if (name == "correlated")
      m.clearance = ClearanceInTime::kCorrelated;
    else if (name != "fixed")
      clearance.fail("expected \"fixed\", \"independent\" or \"correlated\"");
  }
  if (m.clearance == ClearanceInTime::kCorrelated)
    m.correlation_time = node.at("correlation_time").positive();
  else if (node.has("correlation_time"))
    node.at("correlation_time").fail("applies to the clearance model \"correlated\" only");
  return m;
}

// Every trajectory must share one time grid: the steps of the task.
void requireOneTimeGrid(const Scenario& s) {
  const Trajectory* first = nullptr;
  auto check = [&](const std::optional<Trajectory>& t, const std::string& path) {
    if (!t) return;
    if (first == nullptr) {
      first = &*t;
      return;
    }
    if (t->t != first->t)
      throw InputError(path +
                       ": its steps differ from those of the first trajectory (every trajectory must "
                       "share one time grid: " +
                       std::to_string(t->t.size()) + " steps against " + std::to_string(first->t.size()) +
                       ")");
  };
  for (std::size_t i = 0; i < s.arms.size(); ++i)
    check(s.arms[i].trajectory, "/arms/" + std::to_string(i) + "/trajectory");
  if (s.leader) check(s.leader->trajectory, "/leader/trajectory");
}

Scenario parseRoot(const Node& root) {
  root.allowOnly({"name", "delta", "robots", "arms", "correlation", "calibration", "leader", "contacts",
                  "system", "time_model"});
  Scenario s;
  s.name = root.has("name") ? root.at("name").string() : "unnamed";
  s.delta = root.at("delta").positive();

  const Node robots = root.at("robots");
  robots.requireObject();
  if (robots.raw().empty()) robots.fail("expected at least one robot");
  for (const auto& item : robots.raw().items()) {
    s.robots.emplace(item.key(), parseRobot(robots.at(item.key()), item.key()));
  }

  const Node arms = root.at("arms");
  const std::size_t m = arms.arraySize();
  if (m == 0) arms.fail("expected at least one arm");
  for (std::size_t i = 0; i < m; ++i) {
    const Node arm = arms.at(i);
    arm.allowOnly({"name", "robot", "q", "trajectory"});
    ArmSpec spec;
    spec.name = arm.at("name").string();
    if (spec.name.empty()) arm.at("name").fail("expected a non-empty name");
    if (s.armIndex(spec.name) >= 0) arm.at("name").fail("duplicate arm name");
    spec.robot = arm.at("robot").string();
    const auto robot = s.robots.find(spec.robot);
    if (robot == s.robots.end()) arm.at("robot").fail("unknown robot (not a key of /robots)");
    spec.q = degreesToRadians(arm.at("q").numbers(robot->second.links.size()));
    if (arm.has("trajectory"))
      spec.trajectory = parseTrajectory(arm.at("trajectory"), robot->second.links.size());
    s.arms.push_back(spec);
  }
  if (root.has("time_model")) s.time_model = parseTimeModel(root.at("time_model"));

  if (root.has("correlation")) s.correlation = parseCorrelation(root.at("correlation"), m);

  if (root.has("calibration")) {
    const Node cal = root.at("calibration");
    for (std::size_t i = 0; i < cal.arraySize(); ++i) s.calibration.push_back(parseCalibration(cal.at(i), s));
  }

  if (root.has("leader")) {
    const Node leader = root.at("leader");
    leader.allowOnly({"arm", "q_actual", "trajectory"});
    LeaderSpec spec;
    spec.arm = leader.at("arm").string();
    const int index = s.armIndex(spec.arm);
    if (index < 0) leader.at("arm").fail("unknown arm");
    const ArmSpec& arm = s.arms[static_cast<std::size_t>(index)];
    spec.q_actual = leader.has("q_actual")
                        ? degreesToRadians(leader.at("q_actual").numbers(s.robotOf(arm).links.size()))
                        : arm.q;
    if (leader.has("trajectory"))
      spec.trajectory = parseTrajectory(leader.at("trajectory"), s.robotOf(arm).links.size());
    s.leader = spec;
  }
  requireOneTimeGrid(s);  // the arms' trajectories and the leader's
  if (root.has("contacts")) {
    const Node contacts = root.at("contacts");
    contacts.requireObject();
    for (const auto& item : contacts.raw().items()) {
      const Node c = contacts.at(item.key());
      const int index = s.armIndex(item.key());
      if (index < 0) {
        throw InputError(c.path() + ": unknown arm \"" + item.key() + "\"");
      }
      if (s.leader && item.key() == s.leader->arm)
        throw InputError(c.path() + ": the leader takes no contact offset");
      s.contacts.emplace(item.key(), c.pose());
    }
  }
  if (s.leader) {
    // Every follower needs a contact offset and a calibration chain to the leader.
    for (const ArmSpec& arm : s.arms) {
      if (arm.name == s.leader->arm) continue;
      if (!s.contacts.count(arm.name)) {
        throw InputError("/contacts/" + arm.name + ": required field is missing (follower of leader \"" +
                         s.leader->arm + "\")");
      }
    }
  } else if (!s.contacts.empty()) {
    throw InputError("/contacts: contact offsets given but no /leader");
  }
  if (root.has("system")) s.system = parseSystem(root.at("system"), s);
  if (s.system && s.system->mixed() && s.hasTask())
    root.at("system").fail(
        "mixes arms at their desired configurations and followers (\"R2'\"), which a task (arms with "
        "trajectories) does not analyse along its steps yet; use one kind");
  return s;
}

}  // namespace

int Scenario::armIndex(const std::string& name) const {
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool Scenario::hasTask() const {
  return !taskTimes().empty();
}

const std::vector<double>& Scenario::taskTimes() const {
  static const std::vector<double> none;
  for (const ArmSpec& a : arms)
    if (a.trajectory) return a.trajectory->t;
  return leader && leader->trajectory ? leader->trajectory->t : none;
}

const Eigen::VectorXd& Scenario::leaderConfigurationAt(std::size_t step) const {
  return leader->trajectory ? leader->trajectory->q.at(step) : leader->q_actual;
}

const Eigen::VectorXd& Scenario::configurationAt(int arm, std::size_t step) const {
  const ArmSpec& a = arms.at(static_cast<std::size_t>(arm));
  return a.trajectory ? a.trajectory->q.at(step) : a.q;
}

std::string Scenario::componentName(const ComponentRef& component) const {
  const std::string& arm = arms.at(static_cast<std::size_t>(component.arm)).name;
  return component.follower ? arm + "'" : arm;
}

Scenario parseScenario(std::string_view json_text, const std::string& source) {
  checkJsonStructure(json_text, source);
  json document;
  try {
    document = json::parse(json_text.begin(), json_text.end());
  } catch (const json::parse_error& e) {
    throw InputError(source + ": malformed JSON: " + e.what());
  }
  try {
    Scenario scenario = parseRoot(Node(document, "", source));
    scenario.source = source;
    return scenario;
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(source + ":", 0) == 0) throw;
    throw InputError(source + ": " + what);
  }
}

Scenario loadScenarioFile(const std::string& path) {
  return parseScenario(readInputFile(path), path);
}

}  // namespace mmrel
