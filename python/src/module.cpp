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
#include <string>
#include <vector>

#include "mmrel/core/arm.hpp"
#include "mmrel/core/arm_reliability.hpp"
#include "mmrel/core/bivariate_normal.hpp"
#include "mmrel/core/bound_methods.hpp"
#include "mmrel/core/error.hpp"
#include "mmrel/core/normal.hpp"
#include "mmrel/core/pose.hpp"
#include "mmrel/core/scenario.hpp"
#include "mmrel/core/system_bounds.hpp"
#include "mmrel/core/trivariate_normal.hpp"
#include "mmrel/mc/report_json.hpp"
#include "mmrel/mc/verify.hpp"

namespace py = pybind11;

namespace mmrel::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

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
  const auto index = arm.cast<long long>();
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
    for (py::ssize_t k = 0; k < joints; ++k) q[k] = degrees[r * joints + k] * kPi / 180.0;
  }
  // An array of `columns` values per configuration: (N, columns), (columns,) for one, (N,) / () for 1.
  py::array_t<double> result(py::ssize_t columns) const {
    std::vector<py::ssize_t> shape;
    if (!single) shape.push_back(rows);
    if (columns > 1) shape.push_back(columns);
    return py::array_t<double>(shape);
  }
};

// f(row, q in radians) for every configuration, over the machine's cores: each row writes only its
// own outputs, so the result does not depend on the scheduling. Exceptions propagate (TBB rethrows).
template <class F>
void forEachConfiguration(const Configurations& c, const F& f) {
  tbb::parallel_for(tbb::blocked_range<py::ssize_t>(0, c.rows, 1024),
                    [&](const tbb::blocked_range<py::ssize_t>& range) {
                      Eigen::VectorXd radians(c.joints);
                      for (py::ssize_t r = range.begin(); r != range.end(); ++r) {
                        c.radians(r, radians);
                        f(r, radians);
                      }
                    });
}

py::array_t<double> toolPoints(const Scenario& scenario, const py::object& arm,
                               const std::optional<DoubleArray>& q) {
  const Configurations c(scenario, arm, q);
  const ArmModel model = c.robot->model();
  py::array_t<double> points = c.result(3);
  double* out = points.mutable_data();
  py::gil_scoped_release release;
  forEachConfiguration(c, [&](py::ssize_t r, const Eigen::VectorXd& radians) {
    const Eigen::Vector3d p = toolPoint(model, radians);
    for (int k = 0; k < 3; ++k) out[r * 3 + k] = p[k];
  });
  return points;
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
    arrays.push_back(c.result(1));
    out.push_back(arrays.back().mutable_data());
  }
  {
    py::gil_scoped_release release;
    forEachConfiguration(c, [&](py::ssize_t r, const Eigen::VectorXd& radians) {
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

// verify() with the GIL released; a KeyboardInterrupt pending in the calling (main) thread stops the
// run at the next block boundary and is raised once no worker is left.
mc::VerificationReport verifyScenario(const Scenario& scenario, std::optional<std::uint64_t> samples,
                                      std::uint64_t seed, int threads, const std::string& estimator,
                                      std::optional<double> target_cov, double confidence,
                                      double target_rel_halfwidth, const std::string& target,
                                      bool control_variate, bool analytic_only, const py::object& progress) {
  mc::VerifyOptions o;
  const std::optional<mc::Estimator> chosen = mc::parseEstimator(estimator);
  if (!chosen) throw InputError("estimator: must be auto, crude, is or subset, got \"" + estimator + "\"");
  o.estimator = *chosen;
  o.samples = samples;
  o.seed = seed;
  o.threads = threads;
  o.target_cov = target_cov;
  o.confidence = confidence;
  o.target_rel_halfwidth = target_rel_halfwidth;
  o.target = target;
  o.control_variate = control_variate;
  o.analytic_only = analytic_only;
  o.interrupted = [] {
    py::gil_scoped_acquire gil;
    return PyErr_CheckSignals() != 0;  // leaves the KeyboardInterrupt pending for the raise below
  };
  if (!progress.is_none()) {
    o.progress = [&progress](const mc::SamplerProgress& p) {
      py::gil_scoped_acquire gil;
      progress(p.samples_done, p.samples_planned, p.seconds);
    };
  }
  try {
    py::gil_scoped_release release;
    return mc::verify(scenario, o);
  } catch (const Interrupted&) {
    if (PyErr_Occurred() != nullptr) throw py::error_already_set();
    throw;
  }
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
      .def_readonly("method", &mc::AnalyticCheck::method)
      .def_property_readonly("value", [](const mc::AnalyticCheck& c) { return intervalTuple(c.value); })
      .def_property_readonly("verdict", [](const mc::AnalyticCheck& c) { return mc::toString(c.verdict); })
      .def("__repr__", [](const mc::AnalyticCheck& c) {
        return "Check(" + c.method + ", [" + formatValue(c.value.lower) + ", " + formatValue(c.value.upper) +
               "], " + mc::toString(c.verdict) + ")";
      });
  py::class_<mc::FigureVerification>(m, "Figure",
                                     "A figure, its estimate and the verdict of every analytic value")
      .def_property_readonly("name", [](const mc::FigureVerification& f) { return f.figure.name; })
      .def_property_readonly("kind",
                             [](const mc::FigureVerification& f) { return mc::toString(f.figure.kind); })
      .def_readonly("estimate", &mc::FigureVerification::estimate)
      .def_readonly("checks", &mc::FigureVerification::checks)
      .def_property_readonly("verdicts",
                             [](const mc::FigureVerification& f) {
                               py::dict d;
                               for (const mc::AnalyticCheck& c : f.checks)
                                 d[py::str(c.method)] = mc::toString(c.verdict);
                               return d;
                             })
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
        py::arg("analytic_only"), py::arg("progress"));
  m.def(
      "_bounds_json",
      [](const Eigen::VectorXd& beta, const py::object& rho, const std::string& method) {
        const std::optional<BoundsMethods> methods = parseBoundsMethods(method);
        if (!methods) throw InputError("method: must be classic or all, got \"" + method + "\"");
        const Eigen::MatrixXd matrix =
            py::isinstance<py::float_>(rho) || py::isinstance<py::int_>(rho)
                ? commonCorrelation(static_cast<int>(beta.size()), rho.cast<double>())
                : rho.cast<Eigen::MatrixXd>();
        py::gil_scoped_release release;
        return mc::toJson(computeBounds(beta, matrix, *methods));
      },
      py::arg("beta"), py::arg("rho"), py::arg("method"));
  m.def("tool_points", &toolPoints, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none(),
        "Nominal tool points (mm, in the arm's base frame) of joint angles q (degrees), (N, n) -> (N, 3)");
  m.def("_arm_reliability", &armReliability, py::arg("scenario"), py::arg("arm"), py::arg("q") = py::none());
  m.def("bivariate_normal_cdf", py::vectorize(&bivariateNormalCdf), py::arg("h"), py::arg("k"),
        py::arg("rho"), "P(X <= h, Y <= k) of standard normals with correlation rho, over broadcast arrays");
  m.def("trivariate_normal_cdf", py::vectorize(&trivariateNormalCdf), py::arg("h1"), py::arg("h2"),
        py::arg("h3"), py::arg("r12"), py::arg("r13"), py::arg("r23"),
        "P(X1 <= h1, X2 <= h2, X3 <= h3) of standard normals, over broadcast arrays");
  m.def("normal_cdf", py::vectorize(&normalCdf), py::arg("x"));
  m.def("normal_quantile", py::vectorize(&normalQuantile), py::arg("p"));
}
