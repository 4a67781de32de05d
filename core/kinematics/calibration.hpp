#pragma once
// Base-frame calibration (Section 3.2, Appendix A): the projection-based two-point method of
// Eq. 20-22 / Table 6, least-squares estimates from N >= 2 point pairs, and composition of the
// calibrated transforms along a tree of arms (Eq. 23).
//
// Convention: T_i^j is the pose of base frame j expressed in base frame i, p_in_i = T_i^j p_in_j.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel {

/// Every intermediate quantity of Table 6 (angles in degrees, lengths in mm), named as there.
/// Points A and B are the two calibration points, O1 and O2 the two base origins, projected on XY.
/// How a base transform is known: given as a pose, or estimated from point pairs by the paper's
/// projection-based two-point method (Table 6), by least squares with a rotation about z, or by the
/// full 6-DOF fit of Umeyama.
enum class CalibrationMethod { kGiven, kTwoPoint, kLeastSquares, kUmeyama };
constexpr std::array<Named<CalibrationMethod>, 4> nameTable(CalibrationMethod) {
  return {{{CalibrationMethod::kGiven, "given"},
           {CalibrationMethod::kTwoPoint, "two-point"},
           {CalibrationMethod::kLeastSquares, "least-squares"},
           {CalibrationMethod::kUmeyama, "umeyama"}}};
}

struct TwoPointCalibration {
  double AO1 = 0, BO1 = 0, angle1 = 0, angle2 = 0, angle_BO1A = 0;
  double AB = 0, angle3 = 0;
  double AO2 = 0, BO2 = 0, angle4 = 0, angle_O1BO2 = 0, O1O2 = 0;
  double angle5 = 0, angle_BCO2 = 0, angle_BCO1 = 0, theta = 0;
  double angle_BO1O2 = 0, angle_CO1O2 = 0;
  double dx = 0, dy = 0, dz = 0;
  /// The resulting T_1^2 as a pose; rotation about z only, rotation angle = -theta in the paper's case.
  Pose6 pose{};
  Transform transform = Transform::Identity();
  /// Rigid-body consistency of the data: |AB| in frame 1 minus |AB| in frame 2 (XY projection), and
  /// the difference of the two z offsets. Both are 0 for exact measurements.
  double length_mismatch_mm = 0;
  double dz_mismatch_mm = 0;
};

/// The paper's projection-based two-point method. points_in_first = {P_11, P_12} (frame 1),
/// points_in_second = {P_21, P_22} (frame 2). The Table 6 quantities are computed as printed (its
/// |AB| and |O1O2| read as the law of cosines); the rotation and translation are resolved with the
/// orientation of the projected segment AB, so the result holds for any placement of the arms and
/// equals Table 6's for the paper's data. Throws InputError for coincident or vertically aligned points.
TwoPointCalibration calibrateTwoPoint(const std::vector<Eigen::Vector3d>& points_in_first,
                                      const std::vector<Eigen::Vector3d>& points_in_second);

/// Least squares over N >= 2 pairs for a rotation about z plus a translation (the paper's model):
/// 2-D Procrustes on the XY projections, dz the mean z difference. Equals calibrateTwoPoint on exact data.
Transform calibrateLeastSquaresZ(const std::vector<Eigen::Vector3d>& points_in_first,
                                 const std::vector<Eigen::Vector3d>& points_in_second);

/// Full 6-DOF rigid transform by Umeyama's SVD method; needs N >= 3 points not on one line.
Transform calibrateUmeyama(const std::vector<Eigen::Vector3d>& points_in_first,
                           const std::vector<Eigen::Vector3d>& points_in_second);

/// T_first^second by `method` (not kGiven) from the point pairs: calibrateTwoPoint's transform,
/// calibrateLeastSquaresZ or calibrateUmeyama.
Transform calibrate(CalibrationMethod method, const std::vector<Eigen::Vector3d>& points_in_first,
                    const std::vector<Eigen::Vector3d>& points_in_second);

/// Root-mean-square distance between points_in_first and T * points_in_second (mm).
double calibrationResidual(const Transform& transform, const std::vector<Eigen::Vector3d>& points_in_first,
                           const std::vector<Eigen::Vector3d>& points_in_second);

/// Calibrated transforms between named frames, composed along the tree they form (Eq. 23).
class CalibrationTree {
 public:
  /// Adds T_first^second. Throws InputError if the edge would close a cycle or names a frame twice.
  void add(const std::string& first, const std::string& second, const Transform& first_T_second);
  /// T_from^to, composed along the unique path; throws InputError if the frames are not connected.
  Transform transform(const std::string& from, const std::string& to) const;
  bool connected(const std::string& from, const std::string& to) const;
  std::size_t edgeCount() const { return edge_count_; }

 private:
  std::map<std::string, std::vector<std::pair<std::string, Transform>>> adjacency_;
  std::size_t edge_count_ = 0;
  bool findPath(const std::string& from, const std::string& to, Transform& out) const;
};

}  // namespace mmrel
