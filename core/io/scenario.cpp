#include "mmrel/core/io/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/lp_bounds.hpp"
#include "mmrel/core/io/detail/scenario_sections.hpp"
#include "mmrel/core/io/input_file.hpp"

namespace mmrel {

namespace {

using namespace io_detail;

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

// What a cell needs: a leader, no task yet, and every calibration from points recorded by touches.
void requireCellInputs(const Node& root, const Scenario& s) {
  const Node cell = root.at("cell");
  if (!s.leader) cell.fail("the cell as built needs a /leader and its followers");
  if (s.hasTask()) cell.fail("a task (arms with trajectories) is not analysed as a cell yet");
  for (std::size_t i = 0; i < s.calibration.size(); ++i) {
    const CalibrationSpec& c = s.calibration[i];
    if (!c.pose && !c.touched())
      throw InputError("/calibration/" + std::to_string(i) + " (" + c.first + ", " + c.second +
                       "): under /cell the arms record the points themselves: give touch_q_first and "
                       "touch_q_second, the joint angles of each touch");
  }
}

Scenario parseRoot(const Node& root) {
  root.allowOnly({"name", "delta", "robots", "arms", "correlation", "calibration", "leader", "contacts",
                  "system", "time_model", "cell"});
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
  if (s.time_model.clearance != ClearanceInTime::kFixed && s.correlation.input_coupling > 0.0) {
    // The common-cause coupling is of one draw per arm; clearances drawn afresh along the task have none.
    root.at("time_model")
        .at("clearance")
        .fail("with correlation.input_coupling " + formatValue(s.correlation.input_coupling) +
              ", clearances that change in time need an input_coupling of 0");
  }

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
  if (root.has("cell")) {
    s.cell = parseCell(root.at("cell"));
    requireCellInputs(root, s);
  } else {
    for (std::size_t i = 0; i < s.calibration.size(); ++i)
      if (s.calibration[i].pose_sigma)
        throw InputError("/calibration/" + std::to_string(i) +
                         "/pose_sigma: applies to the cell as built (a top-level \"cell\")");
  }
  if (root.has("system")) s.system = parseSystem(root.at("system"), s);
  if (s.system && s.system->mixesRoles() && s.hasTask())
    root.at("system").fail(
        "mixes arms at their desired configurations and followers (\"R2'\"), which a task (arms with "
        "trajectories) does not analyse along its steps yet; use one kind");
  return s;
}

}  // namespace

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
