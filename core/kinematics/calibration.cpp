#include "mmrel/core/kinematics/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

constexpr double kMinSeparationMm = 1e-6;

std::string pointText(const Eigen::Vector3d& p) {
  return "[" + formatValue(p.x()) + ", " + formatValue(p.y()) + ", " + formatValue(p.z()) + "]";
}

void checkPairs(const std::vector<Eigen::Vector3d>& first, const std::vector<Eigen::Vector3d>& second,
                std::size_t min_count, const char* method) {
  if (first.size() != second.size()) {
    throw InputError(std::string(method) + ": points_in_first has " + std::to_string(first.size()) +
                     " points, points_in_second " + std::to_string(second.size()));
  }
  if (first.size() < min_count) {
    throw InputError(std::string(method) + ": needs at least " + std::to_string(min_count) +
                     " point pairs, got " + std::to_string(first.size()));
  }
  for (const auto* list : {&first, &second}) {
    for (const Eigen::Vector3d& p : *list) {
      if (!p.allFinite())
        throw InputError(std::string(method) + ": calibration point " + pointText(p) + " is not finite");
    }
  }
}

// Throws unless two points are apart once projected on the XY plane (the plane the method works in).
void checkSeparatedInXY(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const char* which) {
  if ((a.head<2>() - b.head<2>()).norm() < kMinSeparationMm) {
    throw InputError(
        std::string("calibration: the two points ") + which + " " + pointText(a) + " and " + pointText(b) +
        " coincide in the XY projection (same point, or on one vertical line); the rotation about z "
        "is undetermined");
  }
}

double lawOfCosinesSide(double b, double c, double angle_rad) {
  return std::sqrt(std::max(0.0, b * b + c * c - 2.0 * b * c * std::cos(angle_rad)));
}

double lawOfCosinesAngle(double adjacent1, double adjacent2, double opposite) {
  const double c =
      (adjacent1 * adjacent1 + adjacent2 * adjacent2 - opposite * opposite) / (2.0 * adjacent1 * adjacent2);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

Transform rotationZTransform(double theta, const Eigen::Vector3d& translation) {
  Transform t = Transform::Identity();
  t.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = translation;
  return t;
}

}  // namespace

TwoPointCalibration calibrateTwoPoint(const std::vector<Eigen::Vector3d>& points_in_first,
                                      const std::vector<Eigen::Vector3d>& points_in_second) {
  checkPairs(points_in_first, points_in_second, 2, "calibrateTwoPoint");
  if (points_in_first.size() != 2) {
    throw InputError("calibrateTwoPoint: the projection method takes exactly 2 point pairs, got " +
                     std::to_string(points_in_first.size()) + " (use calibrateLeastSquaresZ)");
  }
  const Eigen::Vector3d &p11 = points_in_first[0], &p12 = points_in_first[1];
  const Eigen::Vector3d &p21 = points_in_second[0], &p22 = points_in_second[1];
  checkSeparatedInXY(p11, p12, "in the first frame");
  checkSeparatedInXY(p21, p22, "in the second frame");
  for (const Eigen::Vector3d* p : {&p11, &p12, &p21, &p22}) {
    if (p->head<2>().norm() < kMinSeparationMm) {
      throw InputError("calibration: point " + pointText(*p) +
                       " lies on its base z axis; the triangles of Table 6 are undefined");
    }
  }

  TwoPointCalibration c;
  // Table 6, first column: the triangle A B O1 in frame 1.
  c.AO1 = p11.head<2>().norm();
  c.BO1 = p12.head<2>().norm();
  const double angle1 = std::atan2(p11.y(), p11.x());
  const double angle2 = std::atan2(p12.y(), p12.x());
  const double angle_bo1a = angle2 - angle1;
  c.AB = lawOfCosinesSide(c.AO1, c.BO1, angle_bo1a);
  const double angle3 = lawOfCosinesAngle(c.BO1, c.AB, c.AO1);  // angle ABO1
  // The triangle A B O2 in frame 2.
  c.AO2 = p21.head<2>().norm();
  c.BO2 = p22.head<2>().norm();
  const double angle4 = lawOfCosinesAngle(c.BO2, c.AB, c.AO2);  // angle ABO2
  const double angle_o1bo2 = angle3 + angle4;
  c.O1O2 = lawOfCosinesSide(c.BO1, c.BO2, angle_o1bo2);
  const double angle5 = std::abs(std::atan2(p22.y(), p22.x()));
  const double angle_bco2 = kPi - (angle4 + angle5);
  const double angle_bco1 = kPi - (angle2 + angle3);
  const double theta = angle_bco1 + angle_bco2;  // Eq. 21
  const double angle_bo1o2 = lawOfCosinesAngle(c.BO1, c.O1O2, c.BO2);
  const double angle_co1o2 = angle2 - angle_bo1o2;
  c.angle1 = radToDeg(angle1);
  c.angle2 = radToDeg(angle2);
  c.angle_BO1A = radToDeg(angle_bo1a);
  c.angle3 = radToDeg(angle3);
  c.angle4 = radToDeg(angle4);
  c.angle_O1BO2 = radToDeg(angle_o1bo2);
  c.angle5 = radToDeg(angle5);
  c.angle_BCO2 = radToDeg(angle_bco2);
  c.angle_BCO1 = radToDeg(angle_bco1);
  c.theta = radToDeg(theta);
  c.angle_BO1O2 = radToDeg(angle_bo1o2);
  c.angle_CO1O2 = radToDeg(angle_co1o2);
  c.dx = c.O1O2 * std::cos(angle_co1o2);  // Eq. 20
  c.dy = c.O1O2 * std::sin(angle_co1o2);
  c.dz = ((p11.z() - p21.z()) + (p12.z() - p22.z())) / 2.0;  // Eq. 22

  // The same construction with signs taken from the orientation of AB in each frame, so that it holds
  // for any placement: the rotation turns AB of frame 2 onto AB of frame 1, the translation carries
  // the mean point across. For the paper's data this is -theta and (dx, dy) of Table 6.
  const Eigen::Vector2d ab1 = (p12 - p11).head<2>(), ab2 = (p22 - p21).head<2>();
  const double rotation = wrapAngle(std::atan2(ab1.y(), ab1.x()) - std::atan2(ab2.y(), ab2.x()));
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(rotation).toRotationMatrix();
  const Eigen::Vector2d mean1 = (p11 + p12).head<2>() / 2.0, mean2 = (p21 + p22).head<2>() / 2.0;
  const Eigen::Vector2d t = mean1 - r * mean2;
  c.transform = rotationZTransform(rotation, Eigen::Vector3d(t.x(), t.y(), c.dz));
  c.pose = poseFromTransform(c.transform);
  c.length_mismatch_mm = ab1.norm() - ab2.norm();
  c.dz_mismatch_mm = (p11.z() - p21.z()) - (p12.z() - p22.z());
  return c;
}

Transform calibrateLeastSquaresZ(const std::vector<Eigen::Vector3d>& points_in_first,
                                 const std::vector<Eigen::Vector3d>& points_in_second) {
  checkPairs(points_in_first, points_in_second, 2, "calibrateLeastSquaresZ");
  const std::size_t n = points_in_first.size();
  Eigen::Vector3d c1 = Eigen::Vector3d::Zero(), c2 = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    c1 += points_in_first[i];
    c2 += points_in_second[i];
  }
  c1 /= static_cast<double>(n);
  c2 /= static_cast<double>(n);
  // 2-D Procrustes: the rotation maximizing sum q1 . R q2 has angle atan2(sum q2 x q1, sum q2 . q1).
  double sum_cross = 0.0, sum_dot = 0.0, spread1 = 0.0, spread2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q1 = (points_in_first[i] - c1).head<2>(), q2 = (points_in_second[i] - c2).head<2>();
    sum_cross += q2.x() * q1.y() - q2.y() * q1.x();
    sum_dot += q2.dot(q1);
    spread1 = std::max(spread1, q1.norm());
    spread2 = std::max(spread2, q2.norm());
  }
  if (spread1 < kMinSeparationMm || spread2 < kMinSeparationMm) {
    throw InputError(
        "calibrateLeastSquaresZ: all calibration points coincide in the XY projection (same point, or "
        "on one vertical line); the rotation about z is undetermined");
  }
  const double rotation = std::atan2(sum_cross, sum_dot);
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(rotation).toRotationMatrix();
  const Eigen::Vector2d t = c1.head<2>() - r * c2.head<2>();
  return rotationZTransform(rotation, Eigen::Vector3d(t.x(), t.y(), c1.z() - c2.z()));
}

Transform calibrateUmeyama(const std::vector<Eigen::Vector3d>& points_in_first,
                           const std::vector<Eigen::Vector3d>& points_in_second) {
  checkPairs(points_in_first, points_in_second, 3, "calibrateUmeyama");
  const Eigen::Index n = static_cast<Eigen::Index>(points_in_first.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    src.col(i) = points_in_second[static_cast<std::size_t>(i)];
    dst.col(i) = points_in_first[static_cast<std::size_t>(i)];
  }
  for (const Eigen::Matrix3Xd* m : {&src, &dst}) {
    const Eigen::Matrix3Xd centered = m->colwise() - m->rowwise().mean();
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centered).singularValues();
    if (sv[1] < kMinSeparationMm) {
      throw InputError(
          "calibrateUmeyama: the calibration points are coincident or on one line; a full rotation "
          "needs 3 points not on a line");
    }
  }
  Transform t = Transform::Identity();
  t.matrix() = Eigen::umeyama(src, dst, false);
  return t;
}

Transform calibrate(CalibrationMethod method, const std::vector<Eigen::Vector3d>& points_in_first,
                    const std::vector<Eigen::Vector3d>& points_in_second) {
  switch (method) {
    case CalibrationMethod::kTwoPoint:
      return calibrateTwoPoint(points_in_first, points_in_second).transform;
    case CalibrationMethod::kLeastSquares:
      return calibrateLeastSquaresZ(points_in_first, points_in_second);
    case CalibrationMethod::kUmeyama:
      return calibrateUmeyama(points_in_first, points_in_second);
    case CalibrationMethod::kGiven:
      break;
  }
  throw InputError("calibrate: a given pose is not estimated from points");
}

double calibrationResidual(const Transform& transform, const std::vector<Eigen::Vector3d>& points_in_first,
                           const std::vector<Eigen::Vector3d>& points_in_second) {
  double sum = 0.0;
  for (std::size_t i = 0; i < points_in_first.size(); ++i) {
    sum += (points_in_first[i] - transform * points_in_second[i]).squaredNorm();
  }
  return points_in_first.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(points_in_first.size()));
}

void CalibrationTree::add(const std::string& first, const std::string& second,
                          const Transform& first_T_second) {
  if (first == second) throw InputError("calibration: frames must differ, got \"" + first + "\" twice");
  if (connected(first, second)) {
    throw InputError("calibration: frames \"" + first + "\" and \"" + second +
                     "\" are already connected; m arms take m-1 calibrations forming a tree");
  }
  adjacency_[first].emplace_back(second, first_T_second);
  adjacency_[second].emplace_back(first, first_T_second.inverse());
  ++edge_count_;
}

bool CalibrationTree::findPath(const std::string& from, const std::string& to, Transform& out) const {
  if (from == to) {
    out = Transform::Identity();
    return true;
  }
  std::set<std::string> visited;
  // Depth-first search; a tree has one path, composed left to right (Eq. 23: T_i^k = T_i^j T_j^k).
  std::function<bool(const std::string&, const Transform&)> visit = [&](const std::string& node,
                                                                        const Transform& acc) {
    if (node == to) {
      out = acc;
      return true;
    }
    visited.insert(node);
    const auto it = adjacency_.find(node);
    if (it == adjacency_.end()) return false;
    for (const auto& [next, edge] : it->second) {
      if (!visited.count(next) && visit(next, acc * edge)) return true;
    }
    return false;
  };
  return visit(from, Transform::Identity());
}

bool CalibrationTree::connected(const std::string& from, const std::string& to) const {
  Transform unused;
  return findPath(from, to, unused);
}

Transform CalibrationTree::transform(const std::string& from, const std::string& to) const {
  Transform out;
  if (!findPath(from, to, out)) {
    throw InputError("calibration: no chain of calibrations connects \"" + from + "\" and \"" + to + "\"");
  }
  return out;
}

}  // namespace mmrel
