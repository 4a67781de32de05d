#include "mmrel/mc/validation/paper.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

#include <cmath>

#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/kinematics/calibration.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

namespace {

constexpr double kRelTol = 1e-4;  // docs/reproduction.md: the paper rounds intermediate values

class Collector {
 public:
  explicit Collector(std::vector<PaperValue>& out) : out_(out) {}

  void relative(const std::string& section, const std::string& quantity, double printed, double computed) {
    PaperValue v = base(section, quantity, printed, computed);
    v.tolerance = "1e-4 rel";
    v.matches = v.relative_difference <= kRelTol;
    out_.push_back(v);
  }
  void absolute(const std::string& section, const std::string& quantity, double printed, double computed,
                double tolerance, const std::string& unit) {
    PaperValue v = base(section, quantity, printed, computed);
    char text[64];
    std::snprintf(text, sizeof text, "%g %s abs", tolerance, unit.c_str());
    v.tolerance = text;
    v.matches = std::abs(computed - printed) <= tolerance;
    out_.push_back(v);
  }
  void misprint(const std::string& section, const std::string& quantity, double printed, double computed,
                const std::string& reason) {
    PaperValue v = base(section, quantity, printed, computed);
    v.reproducible = false;
    v.reason = reason;
    out_.push_back(v);
  }

 private:
  static PaperValue base(const std::string& section, const std::string& quantity, double printed,
                         double computed) {
    PaperValue v;
    v.section = section;
    v.quantity = quantity;
    v.printed = printed;
    v.computed = computed;
    v.relative_difference =
        printed != 0.0 ? std::abs(computed - printed) / std::abs(printed) : std::abs(computed);
    return v;
  }
  std::vector<PaperValue>& out_;
};

}  // namespace

std::vector<PaperValue> paperValues() {
  std::vector<PaperValue> out;
  Collector c(out);

  // Section 4.1: from the printed reliability indices and rho = 0.8.
  Eigen::VectorXd beta(3);
  beta << 3.0564, 3.1241, 3.0124;
  const ComponentProbabilities sp = normalComponentProbabilities(beta, commonCorrelation(3, 0.8));
  c.relative("4.1", "P_f1", 1.120e-3, sp.pf[0]);
  c.relative("4.1", "P_f2", 0.8917e-3, sp.pf[1]);
  c.relative("4.1", "P_f3", 1.2959e-3, sp.pf[2]);
  c.relative("4.1 Eq.28", "P_f12", 2.6255e-4, sp.pf_pair(0, 1));
  c.relative("4.1 Eq.28", "P_f13", 3.2606e-4, sp.pf_pair(0, 2));
  c.relative("4.1 Eq.28", "P_f23", 2.8413e-4, sp.pf_pair(1, 2));
  const SeriesBounds series = seriesBounds(sp);
  c.relative("4.1 Eq.15", "series wide lower", 1.2959e-3, series.wide.lower);
  c.relative("4.1 Eq.15", "series wide upper", 3.3042e-3, series.wide.upper);
  c.relative("4.1 Eq.17", "series narrow lower", 2.4350e-3, series.narrow.lower);
  c.relative("4.1 Eq.18", "series narrow upper", 2.7192e-3, series.narrow.upper);

  // Section 4.3: the parallel system from beta' = [3.1534, 3.0426].
  Eigen::VectorXd beta_p(2);
  beta_p << 3.1534, 3.0426;
  const ComponentProbabilities pp = normalComponentProbabilities(beta_p, commonCorrelation(2, 0.8));
  c.misprint(
      "4.3", "P_f2'", 0.8068e-3, pp.pf[0],
      "rounding slip in the fifth digit: Phi(-3.1534) = 8.0690e-4, and the paper's own wide upper bound "
      "min(P_f2', P_f3') = 8.0685e-4 agrees with 8.069e-4");
  c.relative("4.3", "P_f3'", 1.1727e-3, pp.pf[1]);
  c.relative("4.3 Eq.28", "P_f23'", 2.5329e-4, pp.pf_pair(0, 1));
  const ParallelBounds parallel = parallelBounds(pp);
  c.relative("4.3 Eq.26", "parallel wide lower", 9.4621e-7, parallel.wide.lower);
  c.relative("4.3 Eq.26", "parallel wide upper", 8.0685e-4, parallel.wide.upper);
  c.relative("4.3 Eq.27", "parallel narrow lower", 9.4621e-7, parallel.narrow.lower);
  c.relative("4.3 Eq.27", "parallel narrow upper", 2.5329e-4, parallel.narrow.upper);

  // Table 5: interval lengths printed to 3 significant digits, percentages to 2 decimals.
  c.absolute("Table 5", "series wide length", 0.201e-2, series.wide.length(), 0.0005e-2, "");
  c.absolute("Table 5", "series narrow length", 0.284e-3, series.narrow.length(), 0.0005e-3, "");
  c.absolute("Table 5", "parallel wide length", 0.806e-3, parallel.wide.length(), 0.0005e-3, "");
  c.misprint("Table 5", "parallel narrow length", 0.253e-3, parallel.narrow.length(),
             "the printed 0.253e-3 is the upper bound 2.533e-4; the length is 2.533e-4 - 9.46e-7 = 0.252e-3");
  // Eta and lambda: the paper computed them from its rounded lengths (docs/reproduction.md), so each
  // printed percentage is compared, at its printed precision of 0.01 points, with the form that
  // produced it: full precision for eta_series and lambda_wide, Eq. 32/33 on the printed Table 5
  // lengths for eta_parallel and lambda_narrow (which inherit the 0.253e-3 slip).
  const Interval table5_series_wide{0.0, 0.201e-2}, table5_series_narrow{0.0, 0.284e-3};
  const Interval table5_parallel_wide{0.0, 0.806e-3}, table5_parallel_narrow{0.0, 0.253e-3};
  c.absolute("Table 5 Eq.32", "eta series (full precision)", 85.86,
             lengthReductionPercent(series.wide, series.narrow), 0.01, "pt");
  c.absolute("Table 5 Eq.32", "eta parallel (from Table 5 lengths)", 68.61,
             lengthReductionPercent(table5_parallel_wide, table5_parallel_narrow), 0.01, "pt");
  c.absolute("Table 5 Eq.33", "lambda wide (full precision)", 59.86,
             lengthReductionPercent(series.wide, parallel.wide), 0.01, "pt");
  c.absolute("Table 5 Eq.33", "lambda narrow (from Table 5 lengths)", 10.92,
             lengthReductionPercent(table5_series_narrow, table5_parallel_narrow), 0.01, "pt");
  c.misprint("Table 5 Eq.32", "eta parallel (full precision)", 68.61,
             lengthReductionPercent(parallel.wide, parallel.narrow),
             "the printed value comes from the rounded lengths 0.806/0.253 (the latter a slip)");
  c.misprint("Table 5 Eq.33", "lambda narrow (full precision)", 10.92,
             lengthReductionPercent(series.narrow, parallel.narrow),
             "the printed value comes from the rounded lengths 0.284/0.253 (the latter a slip)");
  (void)table5_series_wide;

  // Table 3 / Table 6: the two-point calibration of frames 1 and 2.
  const TwoPointCalibration t6 = calibrateTwoPoint({{393.44, 95.84, 591.07}, {99.06, 398.79, 598.17}},
                                                   {{136.80, -168.35, 588.15}, {79.31, -586.84, 595.25}});
  const std::vector<std::pair<const char*, std::pair<double, double>>> table6 = {
      {"|AO1|", {404.9438, t6.AO1}},
      {"|BO1|", {410.9163, t6.BO1}},
      {"angle 1", {13.6905, t6.angle1}},
      {"angle 2", {76.049, t6.angle2}},
      {"angle BO1A", {62.3593, t6.angle_BO1A}},
      {"|AB|", {422.4207, t6.AB}},
      {"angle 3", {58.1273, t6.angle3}},
      {"|AO2|", {216.9311, t6.AO2}},
      {"|BO2|", {592.1767, t6.BO2}},
      {"angle 4", {15.5199, t6.angle4}},
      {"angle O1BO2", {73.6472, t6.angle_O1BO2}},
      {"|O1O2|", {618.4680, t6.O1O2}},
      {"angle 5", {82.3030, t6.angle5}},
      {"angle BCO2", {82.1771, t6.angle_BCO2}},
      {"angle BCO1", {45.8229, t6.angle_BCO1}},
      {"theta", {128.00, t6.theta}},
      {"angle BO1O2", {66.7448, t6.angle_BO1O2}},
      {"angle CO1O2", {9.3050, t6.angle_CO1O2}},
      {"d_x", {610.33, t6.dx}},
      {"d_y", {100.00, t6.dy}},
      {"d_z", {2.92, t6.dz}}};
  for (const auto& [name, values] : table6) c.relative("Table 6", name, values.first, values.second);
  c.relative("Table 3", "T_B1^B2 x", 610.33, t6.pose[0]);
  c.relative("Table 3", "T_B1^B2 y", 100.00, t6.pose[1]);
  c.relative("Table 3", "T_B1^B2 z", 2.92, t6.pose[2]);
  c.relative("Table 3", "T_B1^B2 c (deg)", -128.0, t6.pose[5]);

  // Eq. 23 from the printed T_B1^B2 and T_B1^B3.
  CalibrationTree tree;
  tree.add("R1", "R2", transformFromPose({610.33, 100.00, 2.92, 0, 0, -128}));
  tree.add("R1", "R3", transformFromPose({95.12, 331.62, 1.56, 0, 0, -112}));
  const Pose6 b23 = poseFromTransform(tree.transform("R2", "R3"));
  c.relative("4.3 Eq.23", "T_B2^B3 x", 134.68, b23[0]);
  c.relative("4.3 Eq.23", "T_B2^B3 y", -548.59, b23[1]);
  c.relative("4.3 Eq.23", "T_B2^B3 z", -1.36, b23[2]);
  c.relative("4.3 Eq.23", "T_B2^B3 c (deg)", 16.0, b23[5]);

  // Table 4 cannot give the printed T_B1^B3.
  const TwoPointCalibration t4 = calibrateTwoPoint({{67.35, 113.54, 578.24}, {35.59, 265.81, 585.25}},
                                                   {{410.46, 149.57, 576.68}, {378.70, 301.84, 583.69}});
  c.misprint(
      "Table 4", "T_B1^B3 c (deg)", -112.0, t4.pose[5],
      "Table 4's two points have the same displacement in frames 1 and 3, which forces a rotation of 0");

  // Section 4.3: the leader pose and the follower targets of Eq. 30 on the default scenario.
  const Scenario scenario = defaultScenario();
  const SystemGeometry g = computeSystemGeometry(scenario);
  const Pose6 leader = poseFromTransform(g.leader->tool_pose);
  c.misprint("4.3", "T_B1^P1 x", 168.95, leader[0],
             "a typo: the paper prints the follower's x; FK gives 371.36");
  const double leader_printed[6] = {168.95, 30.88, 511.40, 172.86, -78.55, 11.76};
  const char* axes[6] = {"x", "y", "z", "a (deg)", "b (deg)", "c (deg)"};
  for (int i = 1; i < 6; ++i) {
    c.absolute("4.3", std::string("T_B1^P1 ") + axes[i], leader_printed[i],
               leader[static_cast<std::size_t>(i)], i < 3 ? 0.03 : 0.015, i < 3 ? "mm" : "deg");
  }
  const double targets[2][6] = {{168.95, -150.34, 521.36, 96.29, 46.10, -80.19},
                                {134.22, 377.37, 536.01, 94.60, 28.04, -81.92}};
  for (std::size_t f = 0; f < 2; ++f) {
    const Pose6 p = poseFromTransform(g.followers[f].target_pose);
    const std::string name = "T_B" + std::to_string(f + 2) + "^P" + std::to_string(f + 2) + " ";
    for (int i = 0; i < 6; ++i) {
      c.absolute("4.3 Eq.30", name + axes[i], targets[f][i], p[static_cast<std::size_t>(i)],
                 i < 3 ? 0.03 : 0.01, i < 3 ? "mm" : "deg");
    }
  }
  // Eq. 31: the printed follower angles do not reach the targets.
  const double printed_q[2][6] = {{-20.02, 15.03, -165.24, 116.21, -111.31, -140.02},
                                  {74.36, -36.19, 119.73, 178.68, -121.43, 29.18}};
  for (std::size_t f = 0; f < 2; ++f) {
    const ArmSpec& arm = scenario.arms[f + 1];
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = degToRad(printed_q[f][i]);
    const double miss =
        (toolPose(scenario.robotOf(arm).model(), q).translation() - g.followers[f].target_pose.translation())
            .norm();
    c.misprint(
        "4.3 Eq.31", "theta_R" + std::to_string(f + 2) + " position miss (mm)", 0.0, miss,
        "FK of the printed joint angles misses the Eq. 30 target by this distance; mmrel's IK reaches it "
        "exactly");
  }

  // Section 4: the FOSM moments cannot come from Table 2 with a 0.5 deg clearance.
  const RobotSpec& robot = scenario.robots.at("six-axis");
  const ArmReliability r1 =
      analyzeArmReliability(robot.model(), robot.random, scenario.arms[0].q, scenario.delta);
  c.misprint("4", "mu_rho R1", 1.8652, r1.fosm.mu_rho,
             "with Table 2 and a 0.5 deg clearance the position error is about 5 mm; no clearance gives both "
             "printed moments");
  c.misprint("4", "sigma_rho R1", 0.6103, r1.fosm.sigma_rho, "see mu_rho");
  return out;
}

PaperBounds paperBoundsByEveryMethod() {
  Eigen::VectorXd beta(3), beta_p(2);
  beta << 3.0564, 3.1241, 3.0124;
  beta_p << 3.1534, 3.0426;
  const TripleProbabilities triples = normalTripleProbabilities(beta, commonCorrelation(3, 0.8));
  return {allBounds(normalComponentProbabilities(beta, commonCorrelation(3, 0.8)), &triples),
          allBounds(normalComponentProbabilities(beta_p, commonCorrelation(2, 0.8)))};
}

bool allReproducibleMatch(const std::vector<PaperValue>& values) {
  for (const PaperValue& v : values) {
    if (v.reproducible && !v.matches) return false;
  }
  return true;
}

}  // namespace mmrel
