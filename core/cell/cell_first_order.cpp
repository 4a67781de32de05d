#include "mmrel/core/cell/cell_first_order.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

// The pose parameters [x, y, z, a, b, c] (mm, degrees) of every calibration entry's estimate.
void estimatedPoses(const CellWorkspace& workspace, std::vector<Pose6>& poses) {
  poses.resize(workspace.estimated.size());
  for (std::size_t c = 0; c < poses.size(); ++c) poses[c] = poseFromTransform(workspace.estimated[c]);
}

// d m / d z and d pose(T_c) / d z at z = 0 by central differences, one input at a time.
struct CellJacobians {
  Eigen::MatrixXd mismatch;                ///< 3k x inputs
  std::vector<Eigen::MatrixXd> transform;  ///< [calibration]: 6 x inputs, mm and degrees
};

CellJacobians cellJacobians(const CellModel& model) {
  const std::size_t inputs = model.inputs().size(), followers = model.followers().size();
  const std::size_t calibrations = model.scenario().calibration.size();
  const auto columns = static_cast<Eigen::Index>(inputs);
  CellWorkspace workspace(model);
  CellOutcome plus, minus;
  std::vector<Pose6> pose_plus, pose_minus;
  std::vector<double> z(inputs, 0.0);
  CellJacobians j{Eigen::MatrixXd(3 * static_cast<Eigen::Index>(followers), columns),
                  std::vector<Eigen::MatrixXd>(calibrations, Eigen::MatrixXd(6, columns))};
  constexpr double kTwoSteps = 2.0 * kCellJacobianStep;
  for (std::size_t i = 0; i < inputs; ++i) {
    const auto column = static_cast<Eigen::Index>(i);
    z[i] = kCellJacobianStep;
    evaluateCell(model, z, workspace, plus);
    estimatedPoses(workspace, pose_plus);
    z[i] = -kCellJacobianStep;
    evaluateCell(model, z, workspace, minus);
    estimatedPoses(workspace, pose_minus);
    z[i] = 0.0;
    for (std::size_t f = 0; f < followers; ++f)
      j.mismatch.block<3, 1>(3 * static_cast<Eigen::Index>(f), column) =
          (plus.mismatch[f] - minus.mismatch[f]) / kTwoSteps;
    for (std::size_t c = 0; c < calibrations; ++c)
      for (std::size_t k = 0; k < 6; ++k) {
        double difference = pose_plus[c][k] - pose_minus[c][k];
        if (k >= 3) difference = std::remainder(difference, 360.0);  // an angle across +-180 degrees
        j.transform[c](static_cast<Eigen::Index>(k), column) = difference / kTwoSteps;
      }
  }
  return j;
}

// The share of each source in tr Cov(m_f): the column sums of |J_f|^2 by group, over the trace.
CellVarianceShare varianceShare(const CellModel& model, const Eigen::MatrixXd& j, std::size_t f) {
  const Eigen::Index rows = 3 * static_cast<Eigen::Index>(f);
  const double trace = j.middleRows(rows, 3).squaredNorm();
  const std::vector<CalibrationSpec>& entries = model.scenario().calibration;
  CellVarianceShare share;
  if (!(trace > 0.0)) return share;
  for (std::size_t i = 0; i < model.inputs().size(); ++i) {
    const CellInput& in = model.inputs()[i];
    const double part = j.block<3, 1>(rows, static_cast<Eigen::Index>(i)).squaredNorm() / trace;
    switch (in.source) {
      case CellSource::kLink:
      case CellSource::kTaskClearance:
        (in.arm == model.leader()                       ? share.leader
         : in.arm == model.followers()[f].component.arm ? share.follower
                                                        : share.other_followers) += part;
        break;
      case CellSource::kTouchClearance: {
        const CalibrationSpec& c = entries[static_cast<std::size_t>(in.calibration)];
        share.touches[c.first + "-" + c.second] += part;
        break;
      }
      case CellSource::kTouchNoise:
        share.noise += part;
        break;
      case CellSource::kSensor:
        share.sensor += part;
        break;
      case CellSource::kPose:
        share.pose += part;
        break;
    }
  }
  return share;
}

// A follower's first-order error: e = J_f z.
FirstOrderError followerError(const Eigen::MatrixXd& j, std::size_t f) {
  FirstOrderError e;
  e.jacobian = j.middleRows(3 * static_cast<Eigen::Index>(f), 3);
  e.scaled_jacobian = e.jacobian;
  e.covariance = e.jacobian * e.jacobian.transpose();
  e.eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(e.covariance).eigenvalues().cwiseMax(0.0);
  return e;
}

// The covariance of the followers `which` (their 3 x 3 blocks).
Eigen::MatrixXd blocksOf(const Eigen::MatrixXd& covariance, const std::vector<Eigen::Index>& which) {
  const auto k = static_cast<Eigen::Index>(which.size());
  Eigen::MatrixXd sub(3 * k, 3 * k);
  for (Eigen::Index a = 0; a < k; ++a)
    for (Eigen::Index b = 0; b < k; ++b)
      sub.block<3, 3>(3 * a, 3 * b) = covariance.block<3, 3>(3 * which[a], 3 * which[b]);
  return sub;
}

// jointErrorNormExceedance of the followers `which`, or NaN (and the reason in m.note) where their
// joint covariance has no density.
double jointProbability(CellFirstOrderModel& m, const std::vector<Eigen::Index>& which, double delta,
                        const JointExceedanceOptions& options, JointExceedanceMemo& memo) {
  try {
    const JointExceedance j = jointErrorNormExceedance(blocksOf(m.covariance, which), delta, options, &memo);
    m.relative_error = std::max(m.relative_error, j.relative_error);
    return j.probability;
  } catch (const InputError& e) {
    if (m.note.empty()) m.note = std::string("the followers' joint probabilities: ") + e.what();
    return std::numeric_limits<double>::quiet_NaN();
  }
}

// The followers' pairs, their indicators' correlation and, for up to three followers, the parallel figure.
void addJointProbabilities(CellFirstOrderModel& m, double delta, const JointExceedanceOptions& options) {
  const auto k = static_cast<Eigen::Index>(m.followers.size());
  m.pair_pf = Eigen::MatrixXd::Zero(k, k);
  m.indicator_correlation = Eigen::MatrixXd::Identity(k, k);
  JointExceedanceMemo memo;
  for (Eigen::Index a = 0; a < k; ++a) {
    const double pa = m.followers[static_cast<std::size_t>(a)].linear_exact.pf;
    m.pair_pf(a, a) = pa;
    for (Eigen::Index b = a + 1; b < k; ++b) {
      const double pb = m.followers[static_cast<std::size_t>(b)].linear_exact.pf;
      const double pab = jointProbability(m, {a, b}, delta, options, memo);
      m.pair_pf(a, b) = m.pair_pf(b, a) = pab;
      const double spread = std::sqrt(pa * (1.0 - pa) * pb * (1.0 - pb));
      m.indicator_correlation(a, b) = m.indicator_correlation(b, a) =
          spread > 0.0 ? (pab - pa * pb) / spread : std::numeric_limits<double>::quiet_NaN();
    }
  }
  if (m.pair_pf.allFinite()) {
    // P_ij >= P_i P_j where the indicators' correlation is >= 0; the product bounds over three or more
    // followers need more than that (norm exceedances are not orthants), so they are not claimed.
    const ComponentProbabilities p{m.pair_pf.diagonal(), m.pair_pf,
                                   k <= 2 && (m.indicator_correlation.array() >= 0.0).all()};
    m.parallel_bounds = parallelSystemBounds(p);
  }
  if (k == 1) m.parallel_pf = m.pair_pf(0, 0);
  if (k == 2) m.parallel_pf = m.pair_pf(0, 1);
  if (k == 3) m.parallel_pf = jointProbability(m, {0, 1, 2}, delta, options, memo);
}

}  // namespace

CellFirstOrderModel cellFirstOrderModel(const CellModel& model, double delta,
                                        const JointExceedanceOptions& options) {
  if (!std::isfinite(delta) || !(delta > 0.0))
    throw InputError("delta: must be finite and > 0, got " + formatValue(delta));
  CellFirstOrderModel m;
  CellJacobians jacobians = cellJacobians(model);
  m.jacobian = std::move(jacobians.mismatch);
  for (const Eigen::MatrixXd& t : jacobians.transform) m.transform_covariance.push_back(t * t.transpose());
  m.covariance = m.jacobian * m.jacobian.transpose();
  const Eigen::VectorXd sd = m.covariance.diagonal().cwiseSqrt();
  m.correlation = Eigen::MatrixXd::Zero(m.covariance.rows(), m.covariance.cols());
  for (Eigen::Index a = 0; a < sd.size(); ++a)
    for (Eigen::Index b = 0; b < sd.size(); ++b)
      m.correlation(a, b) = sd[a] > 0.0 && sd[b] > 0.0 ? m.covariance(a, b) / (sd[a] * sd[b]) : 0.0;
  for (std::size_t f = 0; f < model.followers().size(); ++f) {
    m.components.push_back(model.followers()[f].component);
    m.followers.push_back(reliabilityOfError(followerError(m.jacobian, f), delta));
    m.shares.push_back(varianceShare(model, m.jacobian, f));
  }
  addJointProbabilities(m, delta, options);
  return m;
}

}  // namespace mmrel
