// The Python front end of mmrel (`import mmrel`): thin bindings of the library. Every rule (the
// estimator choice, the verdicts, the system model, the JSON) lives in the library; this file only
// converts arguments and results, releases the GIL while the library works, and turns a pending
// KeyboardInterrupt into the library's interrupt check.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/form/arm_limit_state.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/normal/bivariate_normal.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/core/normal/trivariate_normal.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/design.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"
#include "mmrel/mc/verify/settings.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace py = pybind11;

namespace mmrel::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The library's interrupt check from Python: a pending Ctrl-C (KeyboardInterrupt, seen by the main
// thread) stops the run at the next block boundary; the exception is left pending for raisePending.
bool keyboardInterruptPending() {
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

// f() with the GIL released; a run the interrupt check ended raises the pending KeyboardInterrupt once
// the library has returned (no worker left).
template <class F>
auto releasingGil(const F& f) {
  try {
    py::gil_scoped_release release;
    return f();
  } catch (const Interrupted&) {
    if (PyErr_Occurred() != nullptr) throw py::error_already_set();
    throw;
  }
}

std::string shapeText(const py::buffer_info& info) {
  std::string text = "(";
  for (std::size_t k = 0; k < info.shape.size(); ++k) text += (k ? ", " : "") + std::to_string(info.shape[k]);
  return text + (info.shape.size() == 1 ? ",)" : ")");
}

const ArmSpec& armOf(const Scenario& scenario, const py::object& arm) {
  if (py::isinstance<py::str>(arm)) {
    const std::string name = arm.cast<std::string>();
    const int index = scenario.armIndex(name);
    if (index < 0) throw InputError("arm: no arm named \"" + name + "\" in the scenario");
    return scenario.arms[static_cast<std::size_t>(index)];
  }
  // An index: an int or anything with __index__ (numpy integers), not a bool or a float.
  if (py::isinstance<py::bool_>(arm) || !py::hasattr(arm, "__index__")) {
    throw py::type_error("arm: expected an arm's name (str) or index (int), got " +
                         std::string(py::str(py::type::of(arm).attr("__name__"))) + " " +
                         std::string(py::repr(arm)));
  }
  const auto index = py::reinterpret_steal<py::int_>(PyNumber_Index(arm.ptr())).cast<long long>();
  if (index < 0 || index >= static_cast<long long>(scenario.arms.size())) {
    throw InputError("arm: index " + std::to_string(index) + " outside [0, " +
                     std::to_string(scenario.arms.size()) + ")");
  }
  return scenario.arms[static_cast<std::size_t>(index)];
}

// Configurations of one arm: q an (N, n) array of joint angles in degrees, one configuration of n, or
// None for the arm's desired configuration (used as the scenario holds it, in radians).
struct Configurations {
  const ArmSpec* arm = nullptr;
  const RobotSpec* robot = nullptr;
  const double* degrees = nullptr;
  py::ssize_t rows = 0, joints = 0;
  bool single = false;

  Configurations(const Scenario& scenario, const py::object& arm_id, const std::optional<DoubleArray>& q)
      : arm(&armOf(scenario, arm_id)), robot(&scenario.robots.at(arm->robot)) {
    joints = static_cast<py::ssize_t>(robot->links.size());
    if (!q) {
      single = true;
      rows = 1;
      return;
    }
    const py::buffer_info info = q->request();
    single = info.ndim == 1 && info.shape[0] == joints;
    if (!single && !(info.ndim == 2 && info.shape[1] == joints)) {
      throw InputError("q: expected an (N, " + std::to_string(joints) +
                       ") array of joint angles in degrees for arm " + arm->name + ", got shape " +
                       shapeText(info));
    }
    rows = single ? 1 : info.shape[0];
    degrees = q->data();
    for (py::ssize_t i = 0; i < rows * joints; ++i) {
      if (!std::isfinite(degrees[i])) {
        throw InputError("q: joint angles must be finite, got " + formatValue(degrees[i]) + " at [" +
                         std::to_string(i / joints) + ", " + std::to_string(i % joints) + "]");
      }
    }
  }
  // Row r in radians.
  void radians(py::ssize_t r, Eigen::VectorXd& q) const {
    if (degrees == nullptr) {
      q = arm->q;
      return;
    }
    for (py::ssize_t k = 0; k < joints; ++k) q[k] = angleToRad(degrees[r * joints + k]);
  }
  // An array with `per_row` values per configuration: shape (N, *per_row), or per_row for one.
  py::array_t<double> result(const std::vector<py::ssize_t>& per_row) const {
    std::vector<py::ssize_t> shape;
    if (!single) shape.push_back(rows);
    shape.insert(shape.end(), per_row.begin(), per_row.end());
    return py::array_t<double>(shape);
  }
};

// f(row, q in radians, workspace) for every configuration, over the machine's cores: each row writes
// only its own outputs, so the result does not depend on the scheduling; the joint vector and the FK
// workspace are allocated once per range of rows. Exceptions propagate (TBB rethrows).
template <class F>
void forEachConfiguration(const Configurations& c, const ArmModel& model, const F& f) {
  tbb::parallel_for(tbb::blocked_range<py::ssize_t>(0, c.rows, 1024),
                    [&](const tbb::blocked_range<py::ssize_t>& range) {
                      Eigen::VectorXd radians(c.joints);
                      ArmData data(model);
                      for (py::ssize_t r = range.begin(); r != range.end(); ++r) {
                        c.radians(r, radians);
                        f(r, radians, data);
                      }
                    });
}

py::array_t<double> toolPoints(const Scenario& scenario, const py::object& arm,
                               const std::optional<DoubleArray>& q) {
  const Configurations c(scenario, arm, q);
  const ArmModel model = c.robot->model();
  py::array_t<double> points = c.result({3});
  double* out = points.mutable_data();
  py::gil_scoped_release release;
  forEachConfiguration(c, model, [&](py::ssize_t r, const Eigen::VectorXd& radians, ArmData&) {
    const Eigen::Vector3d p = toolPoint(model, radians);
    for (int k = 0; k < 3; ++k) out[r * 3 + k] = p[k];
  });
  return points;
}

// Full tool poses as (N, 4, 4) homogeneous matrices (mm).
py::array_t<double> toolPoses(const Scenario& scenario, const py::object& arm,
                              const std::optional<DoubleArray>& q) {
  const Configurations c(scenario, arm, q);
  const ArmModel model = c.robot->model();
  py::array_t<double> poses = c.result({4, 4});
  double* out = poses.mutable_data();
  py::gil_scoped_release release;
  forEachConfiguration(c, model, [&](py::ssize_t r, const Eigen::VectorXd& radians, ArmData& data) {
    forwardKinematics(model, data, radians);
    const Eigen::Matrix4d t = data.tool_pose.matrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) out[r * 16 + i * 4 + j] = t(i, j);
  });
  return poses;
}

// The tool point's Jacobian with respect to the random inputs [a_1..a_n, d_1..d_n, zeta_1..zeta_n]:
// (N, 3, 3n), mm per mm and mm per radian.
py::array_t<double> jacobians(const Scenario& scenario, const py::object& arm,
                              const std::optional<DoubleArray>& q) {
  const Configurations c(scenario, arm, q);
  const ArmModel model = c.robot->model();
  const py::ssize_t inputs = model.randomInputCount();
  py::array_t<double> result = c.result({3, inputs});
  double* out = result.mutable_data();
  py::gil_scoped_release release;
  forEachConfiguration(c, model, [&](py::ssize_t r, const Eigen::VectorXd& radians, ArmData& data) {
    forwardKinematics(model, data, radians);
    const Eigen::Matrix<double, 3, Eigen::Dynamic> j = randomInputJacobian(model, data);
    for (int i = 0; i < 3; ++i)
      for (py::ssize_t k = 0; k < inputs; ++k) out[(r * 3 + i) * inputs + k] = j(i, k);
  });
  return result;
}

Transform transformOf(const DoubleArray& pose) {
  const py::buffer_info info = pose.request();
  const double* v = pose.data();
  if (info.ndim == 1 && info.shape[0] == 6) return transformFromPose({v[0], v[1], v[2], v[3], v[4], v[5]});
  if (info.ndim == 2 && info.shape[0] == 4 && info.shape[1] == 4) {
    Eigen::Matrix4d m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) m(i, j) = v[i * 4 + j];
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if (!m.allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
        !(std::fabs(r.determinant() - 1.0) < 1e-9) ||
        (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() != 0.0)
      throw InputError(
          "pose: a 4x4 matrix must be a rigid transform (orthonormal rotation, last row 0 0 0 1)");
    Transform t = Transform::Identity();
    t.matrix() = m;
    return t;
  }
  throw InputError("pose: expected [x, y, z, a, b, c] (mm, degrees) or a 4x4 matrix, got shape " +
                   shapeText(info));
}

// Every IK branch of a tool pose: the solutions in degrees and the one nearest q_reference.
py::dict inverseKinematicsOf(const Scenario& scenario, const py::object& arm, const DoubleArray& pose,
                             const std::optional<DoubleArray>& q_reference) {
  const Configurations reference(scenario, arm, q_reference);
  if (!reference.single) throw InputError("q_reference: expected one configuration");
  const ArmModel model = reference.robot->model();
  Eigen::VectorXd start(reference.joints);
  reference.radians(0, start);
  const Transform target = transformOf(pose);
  IkResult result;
  {
    py::gil_scoped_release release;
    result = inverseKinematics(model, target, start);
  }
  py::array_t<double> solutions({static_cast<py::ssize_t>(result.solutions.size()), reference.joints});
  double* out = solutions.mutable_data();
  for (std::size_t s = 0; s < result.solutions.size(); ++s)
    for (py::ssize_t k = 0; k < reference.joints; ++k)
      out[static_cast<py::ssize_t>(s) * reference.joints + k] = result.solutions[s].q[k] * 180.0 / kPi;
  py::dict d;
  d["solutions"] = solutions;
  d["chosen"] = result.chosen;
  d["method"] = toString(result.method);
  return d;
}

// The sampled position errors |e| of one component (an arm's name, or a follower's "R2'"): the crude
// sampler's own numbers for this seed (mc::sampleErrorNorms).
py::object sampleErrors(const Scenario& scenario, const std::string& component, std::uint64_t samples,
                        std::uint64_t seed, int threads, bool with_inputs) {
  const mc::VerificationSystem system = mc::makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  const int index = system.componentIndex(component);
  if (index < 0) {
    std::string names;
    for (const Component& c : system.components) names += (names.empty() ? "" : ", ") + system.nameOf(c.id);
    throw InputError("arm: no component \"" + component + "\" (the scenario has " + names + ")");
  }
  py::array_t<double> out(static_cast<py::ssize_t>(samples));
  py::array_t<double> inputs;
  std::span<double> deviations;
  if (with_inputs) {
    const auto row = static_cast<py::ssize_t>(
        3 * system.arms[static_cast<std::size_t>(system.components[static_cast<std::size_t>(index)].id.arm)]
                .model.dof());
    inputs = py::array_t<double>({static_cast<py::ssize_t>(samples), row});
    deviations = std::span<double>(inputs.mutable_data(), samples * static_cast<std::size_t>(row));
  }
  const std::span<double> values(out.mutable_data(), samples);
  releasingGil([&] {
    mc::RunControl run;
    run.seed = seed;
    run.threads = threads;
    run.interrupted = keyboardInterruptPending;
    mc::sampleErrorNorms(system, index, values, run, deviations);
    return 0;
  });
  if (with_inputs) return py::make_tuple(out, inputs);
  return out;
}

// Multi-point FORM / SORM of one arm at one configuration (analyzeArmForm), as the report's "form" block.
std::string armFormJson(const Scenario& scenario, const py::object& arm,
                        const std::optional<DoubleArray>& q) {
  const Configurations c(scenario, arm, q);
  if (!c.single)
    throw InputError("q: FORM takes one configuration of " + std::to_string(c.joints) + " angles");
  Eigen::VectorXd radians(c.joints);
  c.radians(0, radians);
  py::gil_scoped_release release;
  const ArmFormAnalysis a = analyzeArmForm(c.robot->model(), c.robot->random, radians, scenario.delta);
  return mc::toJson(a.form);
}

// fosm and linear-exact reliability (arm_reliability.hpp) of every configuration, at the scenario's delta.
py::dict armReliability(const Scenario& scenario, const py::object& arm,
                        const std::optional<DoubleArray>& q) {
  const Configurations c(scenario, arm, q);
  const ArmModel model = c.robot->model();
  const char* names[] = {"fosm_beta",     "fosm_pf", "linear_exact_beta", "linear_exact_pf",
                         "mean_error_mm", "mu_rho",  "sigma_rho"};
  std::vector<py::array_t<double>> arrays;
  std::vector<double*> out;
  for (std::size_t k = 0; k < std::size(names); ++k) {
    arrays.push_back(c.result({}));
    out.push_back(arrays.back().mutable_data());
  }
  {
    py::gil_scoped_release release;
    forEachConfiguration(c, model, [&](py::ssize_t r, const Eigen::VectorXd& radians, ArmData&) {
      const ArmReliability a = analyzeArmReliability(model, c.robot->random, radians, scenario.delta);
      const double values[] = {a.fosm.beta,     a.fosm.pf,     a.linear_exact.beta, a.linear_exact.pf,
                               a.mean_error_mm, a.fosm.mu_rho, a.fosm.sigma_rho};
      for (std::size_t k = 0; k < std::size(names); ++k) out[k][r] = values[k];
    });
  }
  py::dict d;
  for (std::size_t k = 0; k < std::size(names); ++k) d[names[k]] = arrays[k];
  return d;
}

// A choice by name from an enum's name table; an unknown (or refused) name is a ValueError naming the
// argument and every choice.
template <NamedEnum E>
E choice(const char* argument, const std::string& name, std::initializer_list<E> except = {}) {
  const std::optional<E> value = parseName<E>(name);
  bool refused = !value;
  for (E e : except) refused = refused || *value == e;
  if (refused)
    throw InputError(ValidationError{argument, "must be " + nameList<E>(except), "\"" + name + "\""});
  return *value;
}

// `mmrel sensitivity --sample --estimator E --samples N` as options.
mc::SensitivityOptions sensitivityOptions(bool sample, const std::string& estimator,
                                          std::optional<std::uint64_t> samples) {
  mc::SensitivityOptions o;
  if (!sample) return o;
  mc::VerifyOptions& v = o.sample.emplace();
  v.estimator = choice<mc::Estimator>("estimator", estimator);  // the library refuses subset, naming why
  if (samples) v.setSamples(*samples);
  return o;
}

// verify() with the GIL released; a KeyboardInterrupt pending in the calling (main) thread stops the
// run at the next block boundary and is raised once no worker is left.
mc::VerificationReport verifyScenario(const Scenario& scenario, std::optional<std::uint64_t> samples,
                                      std::uint64_t seed, int threads, const std::string& estimator,
                                      std::optional<double> target_cov, double confidence,
                                      double target_rel_halfwidth, const std::string& target,
                                      bool control_variate, bool analytic_only, std::uint64_t task_samples,
                                      const std::string& task_estimator, bool sampled_sensitivities,
                                      const std::vector<std::pair<std::string, std::string>>& settings,
                                      const py::object& progress) {
  mc::VerifyOptions o;
  o.estimator = choice<mc::Estimator>("estimator", estimator);
  o.task.estimator = choice("task_estimator", task_estimator, {mc::Estimator::kSubsetSimulation});
  if (samples) o.setSamples(*samples);
  if (target_cov) o.setTargetCov(*target_cov);
  o.confidence = confidence;
  o.crude.target_rel_halfwidth = target_rel_halfwidth;
  o.crude.target = target;
  o.rare.importance.control_variate = control_variate;
  o.analytic_only = analytic_only;
  o.task.samples = task_samples;
  o.crude.sampled_sensitivities = sampled_sensitivities;
  for (const auto& [path, value] : settings) mc::applySetting(o, path, value);  // after the keywords
  mc::RunControl run = mc::RunControl::of(seed, threads);
  run.interrupted = keyboardInterruptPending;
  if (!progress.is_none()) {
    run.progress = [&progress](const mc::SamplerProgress& p) {
      py::gil_scoped_acquire gil;
      progress(p.samples_done, p.samples_planned, p.seconds);
    };
  }
  return releasingGil([&] { return mc::verify(scenario, o, run); });
}

// {method: verdict} of a figure's checks on one basis.
py::dict verdictsOn(const mc::FigureVerification& f, mc::CheckBasis basis) {
  py::dict d;
  for (const mc::AnalyticCheck& c : f.checks)
    if (c.basis == basis) d[py::str(c.name())] = mc::toString(c.verdict);
  return d;
}

py::tuple intervalTuple(const Interval& i) {
  return py::make_tuple(i.lower, i.upper);
}

void bindReport(py::module_& m) {
  py::class_<mc::Estimate>(m, "Estimate", "One estimate of a probability, whatever estimator made it")
      .def_property_readonly("estimator", [](const mc::Estimate& e) { return mc::toString(e.estimator); })
      .def_readonly("p", &mc::Estimate::p)
      .def_readonly("standard_error", &mc::Estimate::standard_error)
      .def_property_readonly("interval", [](const mc::Estimate& e) { return intervalTuple(e.interval); })
      .def_readonly("confidence", &mc::Estimate::confidence)
      .def_readonly("samples", &mc::Estimate::samples)
      .def_readonly("failures", &mc::Estimate::failures)
      .def_readonly("evaluations", &mc::Estimate::evaluations)
      .def_readonly("cov", &mc::Estimate::cov)
      .def_readonly("ess", &mc::Estimate::ess)
      .def_readonly("reliable", &mc::Estimate::reliable)
      .def_property_readonly("relative_half_width", &mc::Estimate::relativeHalfWidth)
      .def("__repr__", [](const mc::Estimate& e) {
        return "Estimate(" + std::string(mc::toString(e.estimator)) + ", p=" + formatValue(e.p) +
               ", interval=[" + formatValue(e.interval.lower) + ", " + formatValue(e.interval.upper) + "])";
      });
  py::class_<mc::AnalyticCheck>(m, "Check", "One analytic value of a figure and its verdict")
      .def_property_readonly("method", [](const mc::AnalyticCheck& c) { return c.name(); })
      .def_property_readonly("basis", [](const mc::AnalyticCheck& c) { return mc::toString(c.basis); })
      .def_property_readonly("value", [](const mc::AnalyticCheck& c) { return intervalTuple(c.value); })
      .def_property_readonly("verdict", [](const mc::AnalyticCheck& c) { return mc::toString(c.verdict); })
      .def_property_readonly("p_value",
                             [](const mc::AnalyticCheck& c) -> py::object {
                               return std::isfinite(c.p_value) ? py::object(py::float_(c.p_value))
                                                               : py::none();
                             })
      .def("__repr__", [](const mc::AnalyticCheck& c) {
        return "Check(" + c.label() + ", [" + formatValue(c.value.lower) + ", " + formatValue(c.value.upper) +
               "], " + mc::toString(c.verdict) + ")";
      });
  py::class_<mc::FigureVerification>(m, "Figure",
                                     "A figure, its estimate and the verdict of every analytic value")
      .def_property_readonly("name", [](const mc::FigureVerification& f) { return f.figure.name; })
      .def_property_readonly("kind",
                             [](const mc::FigureVerification& f) { return mc::toString(f.figure.kind); })
      .def_readonly("estimate", &mc::FigureVerification::estimate)
      .def_readonly("checks", &mc::FigureVerification::checks)
      .def_property_readonly(
          "verdicts", [](const mc::FigureVerification& f) { return verdictsOn(f, mc::CheckBasis::kPaper); })
      .def_property_readonly(
          "model_verdicts",
          [](const mc::FigureVerification& f) { return verdictsOn(f, mc::CheckBasis::kFirstOrderModel); })
      .def(
          "check",
          [](const mc::FigureVerification& f, const std::string& method) {
            const mc::AnalyticCheck* c = f.check(method);
            if (c == nullptr)
              throw py::key_error("no analytic value \"" + method + "\" for " + f.figure.name);
            return *c;
          },
          py::arg("method"))
      .def("__repr__", [](const mc::FigureVerification& f) {
        return "Figure(" + f.figure.name + ", p=" + formatValue(f.estimate.p) + ")";
      });
  py::class_<mc::VerificationReport>(m, "Report", "What verify() found: every figure's estimate and verdicts")
      .def_property_readonly("estimator",
                             [](const mc::VerificationReport& r) { return mc::toString(r.estimator); })
      .def_readonly("notes", &mc::VerificationReport::notes)
      .def_readonly("figures", &mc::VerificationReport::figures)
      .def_readonly("scenario", &mc::VerificationReport::scenario)
      .def_readonly("smallest_first_order_pf", &mc::VerificationReport::smallest_first_order_pf)
      .def(
          "figure",
          [](const mc::VerificationReport& r, const std::string& name) {
            const mc::FigureVerification* f = r.figure(name);
            if (f == nullptr) throw py::key_error("no figure \"" + name + "\" in the report");
            return *f;
          },
          py::arg("name"))
      .def(
          "to_json", [](const mc::VerificationReport& r, int indent) { return mc::toJson(r, indent); },
          py::arg("indent") = 2, "The command line's JSON report (mmrel run --json), as a string");
}

void bindScenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "A multi-manipulator scenario (immutable)")
      .def_readonly("name", &Scenario::name)
      .def_readonly("source", &Scenario::source)
      .def_readonly("delta", &Scenario::delta)
      .def_property_readonly("arms",
                             [](const Scenario& s) {
                               std::vector<std::string> names;
                               for (const ArmSpec& a : s.arms) names.push_back(a.name);
                               return names;
                             })
      .def_property_readonly("joints",
                             [](const Scenario& s) {
                               py::dict d;
                               for (const ArmSpec& a : s.arms)
                                 d[py::str(a.name)] = s.robots.at(a.robot).links.size();
                               return d;
                             })
      .def(
          "configuration",
          [](const Scenario& s, const py::object& arm) {
            const Eigen::VectorXd q = armOf(s, arm).q * (180.0 / kPi);
            return py::array_t<double>(q.size(), q.data());
          },
          py::arg("arm"), "The arm's desired joint angles, degrees")
      .def("__repr__", [](const Scenario& s) {
        return "Scenario(\"" + s.name + "\", " + std::to_string(s.arms.size()) + " arms, delta " +
               formatValue(s.delta) + " mm)";
      });
  m.def("default_scenario", &defaultScenario, "The embedded default: the paper's example (Section 4)");
  m.def("_load_scenario_file", &loadScenarioFile, py::arg("path"));
  m.def(
      "_parse_scenario",
      [](const std::string& text, const std::string& source) { return parseScenario(text, source); },
      py::arg("text"), py::arg("source"));
}

}  // namespace
}  // namespace mmrel::python

PYBIND11_MODULE(_mmrel, m) {
  using namespace mmrel;
  using namespace mmrel::python;
  m.doc() = "mmrel: Monte Carlo verification of kinematic reliability bounds of multi-manipulator systems";
  m.attr("__version__") = mc::mmrelVersion();
  py::register_exception<UnreachablePoseError>(m, "UnreachablePoseError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  bindScenario(m);
  bindReport(m);
  m.def("_verify", &verifyScenario, py::arg("scenario"), py::arg("samples"), py::arg("seed"),
        py::arg("threads"), py::arg("estimator"), py::arg("target_cov"), py::arg("confidence"),
        py::arg("target_rel_halfwidth"), py::arg("target"), py::arg("control_variate"),
        py::arg("analytic_only"), py::arg("task_samples"), py::arg("task_estimator"),
        py::arg("sampled_sensitivities"), py::arg("settings"), py::arg("progress"));
  m.def(
      "_verify_settings",
      [] {
        py::list out;
        for (const mc::SettingInfo& s : mc::verifySettings()) {
          py::dict d;
          d["path"] = s.path;
          d["type"] = mc::toString(s.type);
          d["default"] = s.value;
          d["names"] = s.names;
          d["description"] = s.description;
          out.append(d);
        }
        return out;
      },
      "Every setting of verify(settings=...): path, type, default (as text), names, description");
  m.def(
      "_bounds_json",
      [](const Eigen::VectorXd& beta, const py::object& rho, const std::string& method) {
        const BoundsMethods methods = choice<BoundsMethods>("method", method);
        const Eigen::MatrixXd matrix =
            py::isinstance<py::float_>(rho) || py::isinstance<py::int_>(rho)
                ? commonCorrelation(static_cast<int>(beta.size()), rho.cast<double>())
                : rho.cast<Eigen::MatrixXd>();
        py::gil_scoped_release release;
        return mc::toJson(computeBounds(beta, matrix, methods));
      },
      py::arg("beta"), py::arg("rho"), py::arg("method"));
  m.def("tool_points", &toolPoints, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none(),
        "Nominal tool points (mm, in the arm's base frame) of joint angles q (degrees), (N, n) -> (N, 3)");
  m.def("tool_poses", &toolPoses, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none(),
        "Nominal tool poses (4x4, mm) of joint angles q (degrees): (N, n) -> (N, 4, 4)");
  m.def("random_input_jacobian", &jacobians, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none(),
        "d(tool point)/d(random inputs [a, d, clearance]): (N, n) -> (N, 3, 3n), mm per mm and per radian");
  m.def("inverse_kinematics", &inverseKinematicsOf, py::arg("scenario"), py::arg("arm"), py::arg("pose"),
        py::arg("q_reference") = py::none(),
        "Every IK branch of a tool pose ([x, y, z, a, b, c] in mm and degrees, or 4x4): "
        "{'solutions': (k, n) degrees, 'chosen': index nearest q_reference, 'method'}");
  m.def(
      "pose_to_matrix",
      [](const DoubleArray& pose) {
        const Eigen::Matrix4d m = transformOf(pose).matrix();
        py::array_t<double> out({4, 4});
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) out.mutable_at(i, j) = m(i, j);
        return out;
      },
      py::arg("pose"), "[x, y, z, a, b, c] (mm, degrees, the scenario files' convention) -> 4x4");
  m.def(
      "matrix_to_pose",
      [](const DoubleArray& matrix) {
        const Pose6 p = poseFromTransform(transformOf(matrix));
        return py::array_t<double>(6, p.data());
      },
      py::arg("matrix"), "4x4 rigid transform -> [x, y, z, a, b, c] (mm, degrees)");
  m.def("_sample_errors", &sampleErrors, py::arg("scenario"), py::arg("arm"), py::arg("samples"),
        py::arg("seed"), py::arg("threads"), py::arg("inputs"));
  m.def("_form_json", &armFormJson, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none());
  m.def("_arm_reliability", &armReliability, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none());
  m.def(
      "_sensitivity_json",
      [](const Scenario& scenario, bool sample, const std::string& estimator,
         std::optional<std::uint64_t> samples, std::uint64_t seed, int threads) {
        const mc::SensitivityOptions o = sensitivityOptions(sample, estimator, samples);
        py::gil_scoped_release release;
        return mc::toJson(mc::analyzeSensitivity(scenario, o, mc::RunControl::of(seed, threads)), scenario);
      },
      py::arg("scenario"), py::arg("sample"), py::arg("estimator"), py::arg("samples"), py::arg("seed"),
      py::arg("threads"));
  m.def(
      "_design_json",
      [](const Scenario& scenario, double target_pf, const std::string& figure, const std::string& tolerances,
         bool verify, std::optional<std::uint64_t> samples, std::uint64_t seed, int threads, bool sample,
         const std::string& estimator) {
        const mc::SensitivityOptions sampling = sensitivityOptions(sample, estimator, samples);
        const mc::RunControl run = mc::RunControl::of(seed, threads);
        const mc::ToleranceScope scope = choice<mc::ToleranceScope>("tolerances", tolerances);
        mc::DesignOptions o;
        o.target_pf = target_pf;
        o.figure = figure;
        o.scope = scope;
        o.verify = verify;
        if (samples) o.verify_options.setSamples(*samples);
        py::gil_scoped_release release;
        const mc::SensitivityReport report = mc::analyzeSensitivity(scenario, sampling, run);
        return mc::toJson(report, scenario, mc::designToleranceScale(scenario, o, run));
      },
      py::arg("scenario"), py::arg("target_pf"), py::arg("figure"), py::arg("tolerances"), py::arg("verify"),
      py::arg("samples"), py::arg("seed"), py::arg("threads"), py::arg("sample"), py::arg("estimator"));
  m.def("bivariate_normal_cdf", py::vectorize(&bivariateNormalCdf), py::arg("h"), py::arg("k"),
        py::arg("rho"), "P(X <= h, Y <= k) of standard normals with correlation rho, over broadcast arrays");
  m.def("trivariate_normal_cdf", py::vectorize(&trivariateNormalCdf), py::arg("h1"), py::arg("h2"),
        py::arg("h3"), py::arg("r12"), py::arg("r13"), py::arg("r23"),
        "P(X1 <= h1, X2 <= h2, X3 <= h3) of standard normals, over broadcast arrays");
  m.def("normal_cdf", py::vectorize(&normalCdf), py::arg("x"));
  m.def("normal_quantile", py::vectorize(&normalQuantile), py::arg("p"));
}
