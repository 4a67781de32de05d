#include "mmrel/core/cell/cell_model.hpp"

#include <deque>
#include <limits>
#include <map>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/calibration.hpp"

namespace mmrel {

namespace {

// Newton steps on the nominal IK before the closed form decides.
constexpr int kMaxNewtonSteps = 12;

ArmDeviation zeroDeviation(int dof) {
  ArmDeviation d;
  d.delta_a = Eigen::VectorXd::Zero(dof);
  d.delta_d = Eigen::VectorXd::Zero(dof);
  d.clearance = Eigen::VectorXd::Zero(dof);
  return d;
}

// The calibration entries from frame `from` to frame `to` (breadth first over the tree of entries), each
// with whether it is walked from its second frame to its first.
std::vector<std::pair<int, bool>> calibrationPath(const std::vector<CalibrationSpec>& entries,
                                                  const std::string& from, const std::string& to) {
  std::map<std::string, std::pair<std::string, std::pair<int, bool>>> reached;  // frame -> (previous, edge)
  std::deque<std::string> open = {from};
  reached[from] = {from, {-1, false}};
  while (!open.empty() && !reached.count(to)) {
    const std::string at = open.front();
    open.pop_front();
    for (std::size_t c = 0; c < entries.size(); ++c) {
      const bool forward = entries[c].first == at, backward = entries[c].second == at;
      if (!forward && !backward) continue;
      const std::string& next = forward ? entries[c].second : entries[c].first;
      if (reached.count(next)) continue;
      reached[next] = {at, {static_cast<int>(c), backward}};
      open.push_back(next);
    }
  }
  if (!reached.count(to))
    throw InputError("cell: no chain of calibrations connects \"" + from + "\" to \"" + to + "\"");
  std::vector<std::pair<int, bool>> path;
  for (std::string at = to; at != from; at = reached[at].first) path.insert(path.begin(), reached[at].second);
  return path;
}

// T_from^to along a path of entries (Eq. 23), from the entries' transforms T_first^second.
Transform composed(const std::vector<std::pair<int, bool>>& path, const std::vector<Transform>& transforms) {
  Transform t = Transform::Identity();
  for (const auto& [entry, inverted] : path) {
    const Transform& edge = transforms[static_cast<std::size_t>(entry)];
    t = inverted ? Transform(t * edge.inverse()) : Transform(t * edge);
  }
  return t;
}

// Whether q is on the nominal configuration's branch (any configuration, for an arm without the closed form).
bool onBranch(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& q_nominal) {
  return !hasClosedFormIk(arm) || ikBranchOf(arm, q) == ikBranchOf(arm, q_nominal);
}

// The nominal IK on the nominal configuration's branch: Newton from it where it converges on that branch
// (near a singular wrist it may not), else the closed form's solution on the branch nearest it (or the
// numerical solver's). Adds Newton's steps to `steps`; `closed_form` counts a fallback.
Eigen::VectorXd solveOnBranch(const ArmModel& arm, ArmData& data, const Transform& target,
                              const Eigen::VectorXd& q_nominal, int& steps, int& closed_form) {
  const IkOptions tolerances;
  Eigen::VectorXd q = q_nominal;
  for (int step = 0; step <= kMaxNewtonSteps; ++step) {
    forwardKinematics(arm, data, q);
    const Eigen::Matrix<double, 6, 1> e = poseError(target, data.tool_pose);
    if (e.head<3>().norm() <= tolerances.position_tolerance_mm &&
        e.tail<3>().norm() <= tolerances.orientation_tolerance_rad) {
      if (onBranch(arm, q, q_nominal)) return q;
      break;
    }
    if (step == kMaxNewtonSteps || !e.allFinite()) break;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> j = geometricJacobian(arm, data);
    q += j.colPivHouseholderQr().solve(e);
    ++steps;
  }
  ++closed_form;
  const IkResult all = inverseKinematics(arm, target, q_nominal, tolerances);
  const IkSolution* best = &all.best();
  double nearest = std::numeric_limits<double>::infinity();
  for (const IkSolution& s : all.solutions) {
    const double distance = jointDistance(s.q, q_nominal);
    if (onBranch(arm, s.q, q_nominal) && distance < nearest) {
      nearest = distance;
      best = &s;
    }
  }
  return best->q;
}

}  // namespace

CellModel::CellModel(const Scenario& scenario, const SystemGeometry& geometry) : scenario_(scenario) {
  if (!scenario.cell) throw InputError("cell: the scenario has no top-level \"cell\"");
  for (const ArmSpec& a : scenario.arms) arms_.push_back(scenario.robotOf(a).model());
  leader_ = scenario.armIndex(scenario.leader->arm);
  reported_leader_ = geometry.leader->tool_pose;
  for (const CalibrationOutcome& c : geometry.calibrations) true_transforms_.push_back(c.transform);
  for (const CalibrationSpec& c : scenario.calibration)
    calibration_arms_.push_back({scenario.armIndex(c.first), scenario.armIndex(c.second)});
  addInputs();
  addFollowers(geometry);
}

void CellModel::addInputs() {
  const CellSpec& cell = *scenario_.cell;
  auto add = [&](CellInput input) {
    if (input.sigma > 0.0) inputs_.push_back(input);
  };
  for (std::size_t a = 0; a < scenario_.arms.size(); ++a) {
    const RandomModel& r = scenario_.robotOf(scenario_.arms[a]).random;
    const int n = static_cast<int>(r.sigma_a.size()), arm = static_cast<int>(a);
    for (int k = 0; k < n; ++k) add({CellSource::kLink, arm, -1, -1, k, r.sigma_a[k]});
    for (int k = 0; k < n; ++k) add({CellSource::kLink, arm, -1, -1, n + k, r.sigma_d[k]});
    for (int k = 0; k < n; ++k) add({CellSource::kTaskClearance, arm, -1, -1, k, r.sigma_clearance[k]});
  }
  for (std::size_t c = 0; c < scenario_.calibration.size(); ++c) {
    const CalibrationSpec& spec = scenario_.calibration[c];
    const int entry = static_cast<int>(c);
    for (std::size_t t = 0; t < spec.touch_q_first.size(); ++t) {
      for (const bool first : {true, false}) {
        const int arm = calibration_arms_[c][first ? 0 : 1], touch = static_cast<int>(t);
        const RandomModel& r = scenario_.robotOf(scenario_.arms[static_cast<std::size_t>(arm)]).random;
        if (cell.touch_clearance == TouchClearance::kFresh)
          for (int k = 0; k < r.sigma_clearance.size(); ++k)
            add({CellSource::kTouchClearance, arm, entry, touch, k, r.sigma_clearance[k], first});
        for (int axis = 0; axis < 3; ++axis)
          add({CellSource::kTouchNoise, arm, entry, touch, axis, cell.touch_noise_sigma, first});
      }
    }
    if (spec.pose_sigma)
      for (int k = 0; k < 6; ++k)
        add({CellSource::kPose, -1, entry, -1, k, (*spec.pose_sigma)[static_cast<std::size_t>(k)]});
  }
  if (cell.leader == LeaderPoseSource::kSensed)
    for (int axis = 0; axis < 3; ++axis) add({CellSource::kSensor, -1, -1, -1, axis, cell.sensor_sigma});
}

void CellModel::addFollowers(const SystemGeometry& geometry) {
  const std::string& leader = scenario_.leader->arm;
  for (const FollowerSolution& f : geometry.followers) {
    CellFollower follower;
    follower.component = {scenario_.armIndex(f.name), ComponentRole::kFollower};
    follower.q_nominal = f.ik.best().q;
    follower.path = calibrationPath(scenario_.calibration, leader, f.name);
    follower.true_transform = composed(follower.path, true_transforms_);
    follower.contact_inverse = transformFromPose(scenario_.contacts.at(f.name)).inverse();
    followers_.push_back(std::move(follower));
  }
}

CellWorkspace::CellWorkspace(const CellModel& model) {
  const Scenario& s = model.scenario();
  for (std::size_t a = 0; a < s.arms.size(); ++a) {
    task.push_back(zeroDeviation(model.arm(static_cast<int>(a)).dof()));
    data.emplace_back(model.arm(static_cast<int>(a)));
  }
  for (std::size_t c = 0; c < s.calibration.size(); ++c) {
    const std::size_t touches = s.calibration[c].touch_q_first.size();
    const auto [first, second] = model.calibrationArms(static_cast<int>(c));
    touch_first.emplace_back(touches, zeroDeviation(model.arm(first).dof()));
    touch_second.emplace_back(touches, zeroDeviation(model.arm(second).dof()));
    noise_first.emplace_back(touches, Eigen::Vector3d::Zero());
    noise_second.emplace_back(touches, Eigen::Vector3d::Zero());
  }
  pose_deviation.assign(s.calibration.size(), Pose6{});
  estimated.assign(s.calibration.size(), Transform::Identity());
}

namespace {

// Every deviation of the sample back to 0, then sigma z of each input where it acts.
void scatterInputs(const CellModel& model, std::span<const double> z, CellWorkspace& w) {
  for (ArmDeviation& d : w.task) d.delta_a.setZero(), d.delta_d.setZero(), d.clearance.setZero();
  for (std::size_t c = 0; c < w.touch_first.size(); ++c)
    for (std::size_t t = 0; t < w.touch_first[c].size(); ++t) {
      w.touch_first[c][t].clearance.setZero();
      w.touch_second[c][t].clearance.setZero();
      w.noise_first[c][t].setZero();
      w.noise_second[c][t].setZero();
    }
  for (Pose6& p : w.pose_deviation) p.fill(0.0);
  w.sensor.setZero();
  for (std::size_t i = 0; i < model.inputs().size(); ++i) {
    const CellInput& in = model.inputs()[i];
    const double v = in.sigma * z[i];
    const auto c = static_cast<std::size_t>(in.calibration), t = static_cast<std::size_t>(in.touch);
    const bool first = in.first_arm;
    switch (in.source) {
      case CellSource::kLink:
        w.task[static_cast<std::size_t>(in.arm)].setStacked(in.index, v);
        break;
      case CellSource::kTaskClearance:
        w.task[static_cast<std::size_t>(in.arm)].clearance[in.index] = v;
        break;
      case CellSource::kTouchClearance:
        (first ? w.touch_first : w.touch_second)[c][t].clearance[in.index] = v;
        break;
      case CellSource::kTouchNoise:
        (first ? w.noise_first : w.noise_second)[c][t][in.index] = v;
        break;
      case CellSource::kSensor:
        w.sensor[in.index] = v;
        break;
      case CellSource::kPose:
        w.pose_deviation[c][static_cast<std::size_t>(in.index)] = v;
        break;
    }
  }
}

// The points one arm records at its touches: r = p - e(q) + n, e(q) = FK_actual(q) - p. Its link
// deviations are the task's; its clearances the touch's own, or with shared clearances the task's.
void recordTouches(const ArmModel& arm, const std::vector<Eigen::VectorXd>& touches,
                   const std::vector<Eigen::Vector3d>& nominal, const ArmDeviation& task,
                   std::vector<ArmDeviation>& at_touch, const std::vector<Eigen::Vector3d>& noise,
                   bool shared, std::vector<Eigen::Vector3d>& recorded) {
  recorded.resize(touches.size());
  for (std::size_t t = 0; t < touches.size(); ++t) {
    ArmDeviation& d = at_touch[t];
    d.delta_a = task.delta_a;
    d.delta_d = task.delta_d;
    if (shared) d.clearance = task.clearance;
    const Eigen::Vector3d error = toolPoint(arm, touches[t], &d) - nominal[t];
    recorded[t] = nominal[t] - error + noise[t];
  }
}

// Every calibration entry's estimate in this sample.
void estimateCalibrations(const CellModel& model, CellWorkspace& w) {
  const Scenario& s = model.scenario();
  const bool shared = s.cell->touch_clearance == TouchClearance::kShared;
  for (std::size_t c = 0; c < s.calibration.size(); ++c) {
    const CalibrationSpec& spec = s.calibration[c];
    if (spec.pose) {
      Pose6 pose = *spec.pose;
      for (std::size_t k = 0; k < 6; ++k) pose[k] += w.pose_deviation[c][k];
      w.estimated[c] = spec.pose_sigma ? transformFromPose(pose) : model.trueTransform(static_cast<int>(c));
      continue;
    }
    const auto [first, second] = model.calibrationArms(static_cast<int>(c));
    recordTouches(model.arm(first), spec.touch_q_first, spec.points_in_first,
                  w.task[static_cast<std::size_t>(first)], w.touch_first[c], w.noise_first[c], shared,
                  w.recorded_first);
    recordTouches(model.arm(second), spec.touch_q_second, spec.points_in_second,
                  w.task[static_cast<std::size_t>(second)], w.touch_second[c], w.noise_second[c], shared,
                  w.recorded_second);
    w.estimated[c] = calibrate(spec.method, w.recorded_first, w.recorded_second);
  }
}

}  // namespace

void evaluateCell(const CellModel& model, std::span<const double> z, CellWorkspace& w, CellOutcome& out) {
  if (z.size() != model.inputs().size())
    throw InputError("evaluateCell: expected " + std::to_string(model.inputs().size()) + " inputs, got " +
                     std::to_string(z.size()));
  scatterInputs(model, z, w);
  estimateCalibrations(model, w);
  const Scenario& s = model.scenario();
  const auto leader = static_cast<std::size_t>(model.leader());
  forwardKinematics(model.arm(model.leader()), w.data[leader], s.leader->q_actual, &w.task[leader]);
  const Transform actual = w.data[leader].tool_pose;  // A_L
  Transform aim = model.reportedLeaderPose();
  if (s.cell->leader == LeaderPoseSource::kSensed) {
    aim = actual;
    aim.translation() += w.sensor;
  }
  const std::size_t n = model.followers().size();
  out.mismatch.resize(n);
  out.q.resize(n);
  out.newton_iterations = out.closed_form = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const CellFollower& f = model.followers()[i];
    const auto arm = static_cast<std::size_t>(f.component.arm);
    const Transform target = composed(f.path, w.estimated).inverse() * aim * f.contact_inverse;  // Eq. 30
    out.q[i] = solveOnBranch(model.arm(f.component.arm), w.data[arm], target, f.q_nominal,
                             out.newton_iterations, out.closed_form);
    const Eigen::Vector3d tool =
        f.true_transform * toolPoint(model.arm(f.component.arm), out.q[i], &w.task[arm]);
    out.mismatch[i] = tool - (actual * f.contact_inverse).translation();
  }
}

}  // namespace mmrel
