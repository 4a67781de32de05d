#include "geometry_report.hpp"

#include "output.hpp"

namespace mmrel::cli {

void printCalibrations(std::ostream& out, const std::vector<CalibrationOutcome>& calibrations) {
  out << "Base-frame calibration (T_first^second: pose of the second base in the first)\n";
  if (calibrations.empty()) out << "  none\n";
  for (const CalibrationOutcome& c : calibrations) {
    out << "  " << c.first << " <- " << c.second << "  " << toString(c.method) << "  "
        << poseText(c.transform);
    if (c.method != CalibrationMethod::kGiven)
      out << "  rms residual " << fixed(c.residual_rms_mm, 4) << " mm";
    out << "\n";
    if (c.two_point) {
      const TwoPointCalibration& t = *c.two_point;
      out << "    Table 6: |AO1| " << fixed(t.AO1, 4) << "  |BO1| " << fixed(t.BO1, 4) << "  |AB| "
          << fixed(t.AB, 4) << "  |AO2| " << fixed(t.AO2, 4) << "  |BO2| " << fixed(t.BO2, 4) << "  |O1O2| "
          << fixed(t.O1O2, 4) << "\n             angle1 " << fixed(t.angle1, 4) << "  angle2 "
          << fixed(t.angle2, 4) << "  angle3 " << fixed(t.angle3, 4) << "  angle4 " << fixed(t.angle4, 4)
          << "  angle5 " << fixed(t.angle5, 4) << "  theta " << fixed(t.theta, 4) << "  dx " << fixed(t.dx, 2)
          << "  dy " << fixed(t.dy, 2) << "  dz " << fixed(t.dz, 2) << "\n";
    }
  }
}

void printGeometry(std::ostream& out, const Scenario& scenario, const SystemGeometry& g) {
  out << "Nominal tool poses at the desired configurations (own base; x y z mm, a b c deg, R = Rx(a) Ry(b) "
         "Rz(c))\n";
  for (std::size_t i = 0; i < g.arms.size(); ++i) {
    out << "  " << g.arms[i].name << "  q " << degreesText(scenario.arms[i].q) << "\n      pose "
        << poseText(g.arms[i].tool_pose) << "\n";
  }
  out << "\n";
  printCalibrations(out, g.calibrations);
  if (!g.leader) {
    out << "\nNo leader given: only the series system is analysed.\n";
    return;
  }
  out << "\nBase frames relative to the leader " << g.leader->arm << " (Eq. 23)\n";
  for (const ArmSpec& arm : scenario.arms) {
    if (arm.name == g.leader->arm || !g.tree.connected(g.leader->arm, arm.name)) continue;
    out << "  T_" << g.leader->arm << "^" << arm.name << "  "
        << poseText(g.tree.transform(g.leader->arm, arm.name)) << "\n";
  }
  out << "\nLeader " << g.leader->arm << ": actual q " << degreesText(g.leader->q_actual) << "\n  pose "
      << poseText(g.leader->tool_pose) << "\n";
  out << "\nFollowers (target pose by Eq. 30, joint angles by IK nearest the desired configuration, Eq. "
         "31)\n";
  for (const FollowerSolution& f : g.followers) {
    const ArmSpec& arm = scenario.arms[static_cast<std::size_t>(scenario.armIndex(f.name))];
    out << "  " << f.name << "  target " << poseText(f.target_pose) << "\n      q "
        << degreesText(f.ik.best().q) << "  (" << f.ik.solutions.size() << " " << toString(f.ik.method)
        << " solutions; " << fixed(radToDeg(jointDistance(f.ik.best().q, arm.q)), 2)
        << " deg from desired)\n";
  }
}

}  // namespace mmrel::cli
