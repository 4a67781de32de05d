#include <gtest/gtest.h>

#include <random>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/calibration.hpp"

namespace mmrel {
namespace {

// docs/reproduction.md: "reproduces" means within 1e-4 relative of the printed value (the printed points
// are rounded to 0.01 mm, so the paper's fifth digit is not always right).
constexpr double kPaperRelTol = 1e-4;
#define EXPECT_PAPER(value, printed) EXPECT_NEAR(value, printed, kPaperRelTol* std::abs(printed)) << #value

const std::vector<Eigen::Vector3d> kTable3First = {{393.44, 95.84, 591.07}, {99.06, 398.79, 598.17}};
const std::vector<Eigen::Vector3d> kTable3Second = {{136.80, -168.35, 588.15}, {79.31, -586.84, 595.25}};

TEST(Calibration, Table6IntermediatesAndTable3Result) {
  const TwoPointCalibration c = calibrateTwoPoint(kTable3First, kTable3Second);
  EXPECT_PAPER(c.AO1, 404.9438);
  EXPECT_PAPER(c.BO1, 410.9163);
  EXPECT_PAPER(c.angle1, 13.6905);
  EXPECT_PAPER(c.angle2, 76.049);
  EXPECT_PAPER(c.angle_BO1A, 62.3593);
  EXPECT_PAPER(c.AB, 422.4207);
  EXPECT_PAPER(c.angle3, 58.1273);
  EXPECT_PAPER(c.AO2, 216.9311);
  EXPECT_PAPER(c.BO2, 592.1767);
  EXPECT_PAPER(c.angle4, 15.5199);
  EXPECT_PAPER(c.angle_O1BO2, 73.6472);
  EXPECT_PAPER(c.O1O2, 618.4680);
  EXPECT_PAPER(c.angle5, 82.3030);
  EXPECT_PAPER(c.angle_BCO2, 82.1771);
  EXPECT_PAPER(c.angle_BCO1, 45.8229);
  EXPECT_PAPER(c.theta, 128.00);
  EXPECT_PAPER(c.angle_BO1O2, 66.7448);
  EXPECT_PAPER(c.angle_CO1O2, 9.3050);
  EXPECT_PAPER(c.dx, 610.33);
  EXPECT_PAPER(c.dy, 100.00);
  EXPECT_PAPER(c.dz, 2.92);
  // T_B1^B2 = [610.33, 100.00, 2.92, 0, 0, -128 deg]
  EXPECT_PAPER(c.pose[0], 610.33);
  EXPECT_PAPER(c.pose[1], 100.00);
  EXPECT_PAPER(c.pose[2], 2.92);
  EXPECT_NEAR(c.pose[3], 0.0, 1e-12);
  EXPECT_NEAR(c.pose[4], 0.0, 1e-12);
  EXPECT_PAPER(c.pose[5], -128.0);
  // The sign-resolved construction and the printed Table 6 construction agree.
  EXPECT_NEAR(c.pose[0], c.dx, 0.01);
  EXPECT_NEAR(c.pose[1], c.dy, 0.01);
  EXPECT_NEAR(-c.pose[5], c.theta, 1e-3);
}

TEST(Calibration, Eq23ComposesTheSecondAndThirdFrame) {
  CalibrationTree tree;
  // docs/reproduction.md: from the printed T_B1^B2 and T_B1^B3.
  tree.add("R1", "R2", transformFromPose({610.33, 100.00, 2.92, 0, 0, -128}));
  tree.add("R1", "R3", transformFromPose({95.12, 331.62, 1.56, 0, 0, -112}));
  const Pose6 p = poseFromTransform(tree.transform("R2", "R3"));
  const Pose6 printed{134.68, -548.59, -1.36, 0, 0, 16};
  for (int i : {0, 1, 2, 5}) EXPECT_PAPER(p[i], printed[i]);
  EXPECT_NEAR(p[3], 0.0, 1e-9);
  EXPECT_NEAR(p[4], 0.0, 1e-9);
}

struct Placement {
  Transform truth;
  std::vector<Eigen::Vector3d> first, second;
};

// A random base placement (rotation about z, any translation) and n points of the common workspace.
Placement randomPlacement(std::mt19937_64& rng, int n, double noise_mm, bool tilt = false) {
  std::uniform_real_distribution<double> angle(-kPi, kPi), offset(-800, 800), workspace(-500, 500),
      height(200, 800);
  std::normal_distribution<double> noise(0.0, 1.0);
  Placement p;
  p.truth = Transform::Identity();
  p.truth.linear() = Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (tilt) p.truth.linear() = p.truth.linear() * rotationXYZ(0.05, -0.03, 0.0);
  p.truth.translation() = Eigen::Vector3d(offset(rng), offset(rng), 0.1 * offset(rng));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d in_first(workspace(rng), workspace(rng), height(rng));
    const Eigen::Vector3d in_second = p.truth.inverse() * in_first;
    const Eigen::Vector3d e1(noise(rng), noise(rng), noise(rng)), e2(noise(rng), noise(rng), noise(rng));
    p.first.push_back(in_first + noise_mm * e1);
    p.second.push_back(in_second + noise_mm * e2);
  }
  return p;
}

double transformError(const Transform& a, const Transform& b) {
  const PoseDifference d = poseDifference(a, b);
  return d.position_mm + 500.0 * d.rotation_rad;  // rotation weighted by a typical lever arm
}

TEST(Calibration, AllMethodsRecoverExactPlacements) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 500; ++trial) {
    const Placement p = randomPlacement(rng, 4, 0.0);
    const std::vector<Eigen::Vector3d> first2(p.first.begin(), p.first.begin() + 2);
    const std::vector<Eigen::Vector3d> second2(p.second.begin(), p.second.begin() + 2);
    const Transform two_point = calibrateTwoPoint(first2, second2).transform;
    EXPECT_LT(transformError(two_point, p.truth), 1e-8) << trial;
    // Least squares equals the projection result on exact data, with 2 or more points.
    EXPECT_LT(transformError(calibrateLeastSquaresZ(first2, second2), two_point), 1e-8) << trial;
    EXPECT_LT(transformError(calibrateLeastSquaresZ(p.first, p.second), two_point), 1e-8) << trial;
    EXPECT_LT(transformError(calibrateUmeyama(p.first, p.second), p.truth), 1e-8) << trial;
  }
}

TEST(Calibration, LeastSquaresBeatsTwoPointsOnNoisyData) {
  std::mt19937_64 rng(4);
  double error_two_point = 0.0, error_least_squares = 0.0;
  const int trials = 400;
  for (int trial = 0; trial < trials; ++trial) {
    const Placement p = randomPlacement(rng, 8, 0.2);
    const std::vector<Eigen::Vector3d> first2(p.first.begin(), p.first.begin() + 2);
    const std::vector<Eigen::Vector3d> second2(p.second.begin(), p.second.begin() + 2);
    error_two_point += transformError(calibrateTwoPoint(first2, second2).transform, p.truth);
    error_least_squares += transformError(calibrateLeastSquaresZ(p.first, p.second), p.truth);
  }
  // Eight points average the noise: the mean error must drop clearly (about 1/2 expected).
  EXPECT_LT(error_least_squares, 0.75 * error_two_point);
}

TEST(Calibration, UmeyamaHandlesTiltedBases) {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 50; ++trial) {
    const Placement p = randomPlacement(rng, 5, 0.0, /*tilt=*/true);
    EXPECT_LT(transformError(calibrateUmeyama(p.first, p.second), p.truth), 1e-8);
    // The z-rotation model cannot represent a tilt: its residual shows it.
    const Transform z_only = calibrateLeastSquaresZ(p.first, p.second);
    EXPECT_GT(calibrationResidual(z_only, p.first, p.second), 1.0);
  }
}

TEST(Calibration, DegeneratePointsAreErrors) {
  const Eigen::Vector3d a(300, 100, 500), b(300, 100, 650);
  // The same point twice.
  EXPECT_THROW(calibrateTwoPoint({a, a}, {a, a}), InputError);
  // Two points on one vertical line: coincide in the XY projection.
  EXPECT_THROW(calibrateTwoPoint({a, b}, {a, b}), InputError);
  EXPECT_THROW(calibrateLeastSquaresZ({a, b}, {a, b}), InputError);
  // Collinear points leave a full rotation undetermined.
  EXPECT_THROW(
      calibrateUmeyama({a, b, Eigen::Vector3d(300, 100, 700)}, {a, b, Eigen::Vector3d(300, 100, 700)}),
      InputError);
  EXPECT_THROW(calibrateUmeyama({a, b}, {a, b}), InputError);
  // Mismatched counts and non-finite values.
  EXPECT_THROW(calibrateLeastSquaresZ({a, b, a}, {a, b}), InputError);
  EXPECT_THROW(calibrateTwoPoint({a, Eigen::Vector3d(NAN, 0, 0)}, {a, b}), InputError);
  try {
    calibrateTwoPoint({a, b}, {a, Eigen::Vector3d(1, 2, 3)});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coincide"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("300"), std::string::npos) << e.what();
  }
}

TEST(Calibration, TreeComposesAnyPairAndRejectsCyclesAndGaps) {
  std::mt19937_64 rng(8);
  std::vector<Transform> world_T_base;  // ground truth: each base in a world frame
  for (int i = 0; i < 5; ++i) world_T_base.push_back(randomPlacement(rng, 0, 0).truth);
  const std::vector<std::string> names = {"A", "B", "C", "D", "E"};
  auto truth = [&](int i, int j) { return world_T_base[i].inverse() * world_T_base[j]; };
  CalibrationTree tree;  // a chain A-B, B-C and a star C-D, C-E: m - 1 = 4 calibrations
  tree.add("A", "B", truth(0, 1));
  tree.add("B", "C", truth(1, 2));
  tree.add("C", "D", truth(2, 3));
  tree.add("E", "C", truth(4, 2));
  EXPECT_EQ(tree.edgeCount(), 4u);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j)
      EXPECT_LT(transformError(tree.transform(names[i], names[j]), truth(i, j)), 1e-9);
  }
  EXPECT_THROW(tree.add("A", "D", truth(0, 3)), InputError);  // closes a cycle
  EXPECT_THROW(tree.add("A", "A", Transform::Identity()), InputError);
  EXPECT_THROW(tree.transform("A", "Z"), InputError);
}

}  // namespace
}  // namespace mmrel
