// The scenario's sections: robots, correlation, calibration, the general system, trajectories and the
// time model. Every error names the JSON path of the field and its value.
#include "mmrel/core/io/detail/scenario_sections.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/kinematics/calibration.hpp"

namespace mmrel::io_detail {

Eigen::VectorXd degreesToRadians(const std::vector<double>& deg) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(deg.size()));
  for (std::size_t i = 0; i < deg.size(); ++i) r[static_cast<Eigen::Index>(i)] = angleToRad(deg[i]);
  return r;
}

namespace {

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

}  // namespace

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
    const std::optional<CorrelationSpec::Kind> kind = parseName<CorrelationSpec::Kind>(rho.string());
    if (kind != CorrelationSpec::Kind::kDerived && kind != CorrelationSpec::Kind::kImplied)
      rho.fail("expected a number in [-1, 1], a matrix, \"derived\" or \"implied\"");
    c.kind = *kind;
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

namespace {

std::vector<Eigen::Vector3d> parsePoints(const Node& node) {
  const std::size_t n = node.arraySize();
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < n; ++i) points.push_back(node.at(i).point());
  return points;
}

// The touch configurations of one arm (degrees in, radians out), one per point.
std::vector<Eigen::VectorXd> parseTouches(const Node& node, const RobotSpec& robot) {
  const std::size_t n = node.arraySize();
  if (n > kMaxTouchesPerCalibration)
    node.fail("expected at most " + std::to_string(kMaxTouchesPerCalibration) +
              " touch configurations (got " + std::to_string(n) + ")");
  std::vector<Eigen::VectorXd> touches;
  for (std::size_t i = 0; i < n; ++i)
    touches.push_back(degreesToRadians(node.at(i).numbers(robot.links.size())));
  return touches;
}

// The nominal tool points of the touches of `arm`. Given points (`given`, the file's `points`) must agree
// with them within kTouchPointTolerance.
std::vector<Eigen::Vector3d> touchedPoints(const std::vector<Eigen::VectorXd>& touches,
                                           const RobotSpec& robot, const Node* given,
                                           std::vector<Eigen::Vector3d> points) {
  const ArmModel model = robot.model();
  std::vector<Eigen::Vector3d> nominal;
  for (const Eigen::VectorXd& q : touches) nominal.push_back(toolPoint(model, q));
  if (given == nullptr) return nominal;
  if (points.size() != nominal.size())
    given->fail("expected one point per touch configuration (" + std::to_string(nominal.size()) + ")");
  for (std::size_t k = 0; k < nominal.size(); ++k) {
    const double apart = (points[k] - nominal[k]).norm();
    if (apart > kTouchPointTolerance)
      given->at(k).fail("differs from the nominal tool point of its touch configuration, " +
                        formatValue(nominal[k].x()) + ", " + formatValue(nominal[k].y()) + ", " +
                        formatValue(nominal[k].z()) + ", by " + formatValue(apart) + " mm (at most " +
                        formatValue(kTouchPointTolerance) + ")");
  }
  return nominal;
}

// The method from the number of point pairs and the optional `method`.
CalibrationMethod calibrationMethod(const Node& node, std::size_t pairs) {
  CalibrationMethod method = pairs == 2 ? CalibrationMethod::kTwoPoint : CalibrationMethod::kLeastSquares;
  if (!node.has("method")) return method;
  const Node given = node.at("method");
  method = given.choice({CalibrationMethod::kGiven});
  if (method == CalibrationMethod::kTwoPoint && pairs != 2)
    given.fail("two-point takes exactly 2 point pairs");
  if (method == CalibrationMethod::kUmeyama && pairs < 3) given.fail("umeyama needs at least 3 point pairs");
  return method;
}

// The touches' nominal points are those of one rigid transform, the method's estimate from them.
void requireRigidTouches(const Node& node, const CalibrationSpec& c) {
  const Transform t = calibrate(c.method, c.points_in_first, c.points_in_second);
  double worst = 0.0;
  for (std::size_t k = 0; k < c.points_in_first.size(); ++k)
    worst = std::max(worst, (c.points_in_first[k] - t * c.points_in_second[k]).norm());
  if (worst > kTouchPointTolerance)
    node.fail("the touches' nominal points are not consistent with one rigid transform of the " +
              std::string(toString(c.method)) + " method: a residual of " + formatValue(worst) +
              " mm (at most " + formatValue(kTouchPointTolerance) + ")");
}

// touch_q_first and touch_q_second: the configurations, and the points they define.
void parseTouchedPoints(const Node& node, const Scenario& s, CalibrationSpec& c) {
  const RobotSpec& first = s.robotOf(s.arms[static_cast<std::size_t>(s.armIndex(c.first))]);
  const RobotSpec& second = s.robotOf(s.arms[static_cast<std::size_t>(s.armIndex(c.second))]);
  c.touch_q_first = parseTouches(node.at("touch_q_first"), first);
  c.touch_q_second = parseTouches(node.at("touch_q_second"), second);
  if (c.touch_q_first.size() != c.touch_q_second.size())
    node.at("touch_q_second")
        .fail("expected as many configurations as touch_q_first (" + std::to_string(c.touch_q_first.size()) +
              ")");
  const bool given = node.has("points_in_first") || node.has("points_in_second");
  const std::optional<Node> in_first = given ? std::optional(node.at("points_in_first")) : std::nullopt;
  const std::optional<Node> in_second = given ? std::optional(node.at("points_in_second")) : std::nullopt;
  c.points_in_first = touchedPoints(c.touch_q_first, first, in_first ? &*in_first : nullptr,
                                    in_first ? parsePoints(*in_first) : std::vector<Eigen::Vector3d>{});
  c.points_in_second = touchedPoints(c.touch_q_second, second, in_second ? &*in_second : nullptr,
                                     in_second ? parsePoints(*in_second) : std::vector<Eigen::Vector3d>{});
}

}  // namespace

CalibrationSpec parseCalibration(const Node& node, const Scenario& s) {
  node.allowOnly({"frames", "points_in_first", "points_in_second", "pose", "method", "touch_q_first",
                  "touch_q_second", "pose_sigma"});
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
  const bool has_touches = node.has("touch_q_first") || node.has("touch_q_second");
  if (node.has("pose") == (has_points || has_touches)) {
    node.fail(
        "expected either \"pose\", or both \"points_in_first\" and \"points_in_second\", or both "
        "\"touch_q_first\" and \"touch_q_second\"");
  }
  if (node.has("pose")) {
    c.pose = node.at("pose").pose();
    if (node.has("method")) node.at("method").fail("a given pose takes no method");
    if (node.has("pose_sigma")) {
      const Node sigma = node.at("pose_sigma");
      c.pose_sigma = sigma.pose();
      for (std::size_t k = 0; k < 6; ++k) sigma.at(k).nonNegative();
    }
    return c;
  }
  if (node.has("pose_sigma")) node.at("pose_sigma").fail("applies to a calibration given as a pose");
  if (has_touches) {
    parseTouchedPoints(node, s, c);
  } else {
    c.points_in_first = parsePoints(node.at("points_in_first"));
    c.points_in_second = parsePoints(node.at("points_in_second"));
    if (c.points_in_first.size() != c.points_in_second.size()) {
      node.at("points_in_second")
          .fail("expected as many points as points_in_first (" + std::to_string(c.points_in_first.size()) +
                ")");
    }
  }
  const Node count = node.at(has_touches ? "touch_q_first" : "points_in_first");
  if (c.points_in_first.size() < 2) count.fail("expected at least 2 points");
  c.method = calibrationMethod(node, c.points_in_first.size());
  if (has_touches) {
    try {
      requireRigidTouches(node, c);
    } catch (const InputError& e) {  // the methods' own checks (coincident points) name no path
      if (std::string(e.what()).find(node.path()) != std::string::npos) throw;
      node.fail(std::string("the touches' nominal points: ") + e.what());
    }
  }
  return c;
}

CellSpec parseCell(const Node& node) {
  node.allowOnly({"touch", "leader"});
  CellSpec cell;
  if (node.has("touch")) {
    const Node touch = node.at("touch");
    touch.allowOnly({"noise_sigma", "clearance"});
    if (touch.has("noise_sigma")) {
      touch.at("noise_sigma").nonNegative();
      cell.touch_noise_sigma = touch.at("noise_sigma").length();
    }
    if (touch.has("clearance")) cell.touch_clearance = touch.at("clearance").choice<TouchClearance>();
  }
  if (!node.has("leader")) return cell;
  const Node leader = node.at("leader");
  if (leader.raw().is_string()) {
    if (leader.raw() == "sensed")
      leader.fail(R"(a sensed leader takes its sensor's noise: {"sensed": {"sigma": mm}})");
    cell.leader = leader.choice<LeaderPoseSource>({LeaderPoseSource::kSensed});
    return cell;
  }
  if (!leader.raw().is_object()) leader.fail(R"(expected "reported" or {"sensed": {"sigma": mm}})");
  leader.allowOnly({"sensed"});
  const Node sensed = leader.at("sensed");
  sensed.allowOnly({"sigma"});
  sensed.at("sigma").nonNegative();
  cell.leader = LeaderPoseSource::kSensed;
  cell.sensor_sigma = sensed.at("sigma").length();
  return cell;
}

// The general system: exactly one of cut_sets, link_sets or k_out_of_n, over arm names ("R1") or
// follower names ("R2'", with a leader), not both kinds.
System parseSystem(const Node& node, const Scenario& s) {
  node.allowOnly({"name", "cut_sets", "link_sets", "k_out_of_n"});
  System spec;
  spec.kind = SystemKind::kGeneral;
  spec.name = node.has("name") ? node.at("name").string() : "system";
  const int given = static_cast<int>(node.has("cut_sets")) + static_cast<int>(node.has("link_sets")) +
                    static_cast<int>(node.has("k_out_of_n"));
  if (given != 1) node.fail("expected exactly one of cut_sets, link_sets, k_out_of_n");
  auto componentIndex = [&](const Node& name_node) {
    const std::string name = name_node.string();
    const bool follower = !name.empty() && name.back() == '\'';
    const std::string arm = follower ? name.substr(0, name.size() - 1) : name;
    if (s.armIndex(arm) < 0) name_node.fail("unknown arm");
    if (follower) {
      if (!s.leader) name_node.fail("a follower (\"" + arm + "'\") needs a /leader");
      if (arm == s.leader->arm) name_node.fail("the leader is not a follower component");
    }
    const ComponentId component{s.armIndex(arm), follower ? ComponentRole::kFollower : ComponentRole::kArm};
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
      for (std::size_t a = 0; a < s.arms.size(); ++a) spec.components.push_back({static_cast<int>(a)});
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

namespace {

// A whole number in [lo, hi].
std::size_t count(const Node& node, std::size_t lo, std::size_t hi) {
  const double v = node.number();
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    node.fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<std::size_t>(v);
}

}  // namespace

namespace {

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

}  // namespace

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
  const TrajectoryProfile profile = node.at("profile").choice({TrajectoryProfile::kSamples});
  const double duration = node.at("duration").positive();
  return interpolateWaypoints(waypoints, profile, waypointSteps(node, duration), duration);
}

TimeModel parseTimeModel(const Node& node) {
  node.allowOnly({"clearance", "correlation_time"});
  TimeModel m;
  if (node.has("clearance")) {
    m.clearance = node.at("clearance").choice<ClearanceInTime>();
  }
  if (m.clearance == ClearanceInTime::kCorrelated)
    m.correlation_time = node.at("correlation_time").positive();
  else if (node.has("correlation_time"))
    node.at("correlation_time").fail("applies to the clearance model \"correlated\" only");
  return m;
}

}  // namespace mmrel::io_detail
