"""mmrel: Monte Carlo verification of the kinematic reliability bounds of multi-manipulator systems.

    import mmrel
    report = mmrel.verify(mmrel.default_scenario(), samples=10_000_000, seed=7)
    for figure in report.figures:
        print(figure.name, figure.estimate.p, figure.verdicts)

Every number comes from the C++ library, the same one the ``mmrel`` command line runs: the same
scenario, seed and options give the same bits, and ``report.to_json()`` is the command line's JSON.
"""

import json
import os
import sys
import time

import functools

from ._mmrel import (  # noqa: F401  (re-exported)
    Check,
    Estimate,
    Figure,
    Report,
    Scenario,
    UnreachablePoseError,
    __version__,
    default_scenario,
)
from . import _mmrel
from . import _arguments as _a

__all__ = [
    "Check", "Estimate", "Figure", "Report", "Scenario", "UnreachablePoseError", "__version__",
    "bivariate_normal_cdf", "bounds", "default_scenario", "form", "fosm", "inverse_kinematics",
    "linear_exact_pf", "load_scenario", "matrix_to_pose", "normal_cdf", "normal_quantile",
    "pose_to_matrix", "random_input_jacobian", "sample_errors", "sensitivity", "tool_points", "tool_poses",
    "trivariate_normal_cdf",
    "verify", "verify_settings",
]


def load_scenario(path_or_dict):
    """A Scenario from a JSON file path or from a dict with the file's content.

    A dict is validated exactly like a file; errors raise ValueError naming the JSON path and the
    value, with the command line's message.
    """
    if isinstance(path_or_dict, dict):
        return _mmrel._parse_scenario(json.dumps(path_or_dict), "dict")
    if isinstance(path_or_dict, (str, os.PathLike)):
        path = os.fspath(path_or_dict)
        if isinstance(path, bytes):
            path = os.fsdecode(path)
        if "\x00" in path:
            raise ValueError("load_scenario: the path %r contains a NUL character" % path)
        return _mmrel._load_scenario_file(path)
    raise TypeError("load_scenario: expected a path or a dict, got " + type(path_or_dict).__name__)


class _TextProgress:
    """progress=True: a one-line bar on stderr, redrawn at most ten times a second."""

    def __init__(self, stream=None):
        self._stream = stream if stream is not None else sys.stderr
        self._last = 0.0

    def __call__(self, done, planned, seconds):
        now = time.monotonic()
        if done < planned and now - self._last < 0.1:
            return
        self._last = now
        fraction = done / planned if planned else 1.0
        bar = "#" * int(30 * fraction)
        self._stream.write("\r[%-30s] %5.1f%%  %.4g of %.4g  %.1f s" %
                           (bar, 100.0 * fraction, done, planned, seconds))
        if done >= planned:
            self._stream.write("\n")
        self._stream.flush()


def verify(scenario, samples=None, seed=1, threads=0, estimator="auto", target_cov=None,
           confidence=0.95, progress=None, target_rel_halfwidth=0.0, target="",
           control_variate=False, analytic_only=False, task_samples=1000000, task_estimator="crude",
           sampled_sensitivities=False, settings=None, per_check_confidence=False):
    """Verify every analytic interval of the scenario by sampling; returns a Report.

    The options are the command line's (``mmrel run``): samples (crude: the sample count, default
    2e8; is / subset: the maximum per figure), seed, threads (0: all cores), estimator ("auto",
    "crude", "is", "subset"), target_cov, confidence, target_rel_halfwidth and target (crude:
    stop at that relative half-width of the target figure), control_variate, analytic_only, and
    task_samples (a scenario whose arms follow trajectories: the samples of its first-passage run,
    each evaluating every arm at every step; the report's to_dict()["trajectory"]), and
    task_estimator ("crude", "is": importance sampling of each first passage at the design points of
    its steps, "auto": is where the crude run saw fewer than 100 failures), and
    sampled_sensitivities (crude: also every figure's score-function dPf/dsigma from the same
    samples, as importance sampling always gives; to_dict()["arms"][i]["sensitivity"][k]["sampled"]).
    confidence holds for the whole report (family-wise: every interval at Sidak's per-check level,
    to_dict()["run"]["multiple_testing"]); per_check_confidence=True takes it for each check instead.
    settings: any setting of the run by its path, applied after the keywords, as the command line's
    ``--set PATH=VALUE``: ``{"rare.importance.block_size": 8192, "form.compute_sorm": False}``
    (verify_settings() lists every path with its type and default).
    progress: None, True for a text bar on stderr, or a callable (done, planned, seconds) called
    after every wave of crude sampling (samples), or after every figure of is / subset (figures).
    The GIL is released while sampling; Ctrl-C stops the run at the next block boundary and raises
    KeyboardInterrupt.
    """
    if progress is True:
        progress = _TextProgress()
    elif progress is False:
        progress = None
    elif progress is not None and not callable(progress):
        raise TypeError("progress: expected None, True or a callable (done, planned, seconds)")
    if _a.flag("per_check_confidence", per_check_confidence) and (settings is None or isinstance(settings, dict)):
        settings = {"multiple_testing": "none", **(settings or {})}
    return _mmrel._verify(
        _a.scenario(scenario, load_scenario), _a.count("samples", samples, 1, optional=True), _a.seed(seed),
        _a.threads(threads), _a.text("estimator", estimator), _a.real("target_cov", target_cov, optional=True),
        _a.real("confidence", confidence), _a.real("target_rel_halfwidth", target_rel_halfwidth),
        _a.text("target", target), _a.flag("control_variate", control_variate),
        _a.flag("analytic_only", analytic_only), _a.count("task_samples", task_samples, 1),
        _a.text("task_estimator", task_estimator), _a.flag("sampled_sensitivities", sampled_sensitivities),
        _setting_texts(settings), progress)


def _setting_text(path, value):
    """A setting's value as the library reads it: true / false, integers, shortest round-trip floats."""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()  # a numpy scalar
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, str)):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    raise TypeError("settings[%r]: expected a number, a bool or a str, got %r" % (path, value))


def _setting_texts(settings):
    if settings is None:
        return []
    if not isinstance(settings, dict):
        raise TypeError("settings: expected a dict {path: value}, got %s" % type(settings).__name__)
    return [(str(path), _setting_text(path, value)) for path, value in settings.items()]


def verify_settings():
    """Every setting verify(settings=...) takes: a list of dicts with path, type, default (the text
    the library reads), names (for a closed set) and description, in the order of the documentation."""
    return _mmrel._verify_settings()


def _report_to_dict(self):
    """The command line's JSON report as a dict."""
    return json.loads(self.to_json())


Report.to_dict = _report_to_dict


def fosm(scenario, arm, q=None):
    """The paper's FOSM reliability of an arm (Eq. 7-9, with the exact moments of the error norm).

    q: joint angles in degrees, an (N, n) array or one configuration (default: the arm's desired
    one). Returns a dict of arrays (scalars for one configuration): beta, pf, mu_rho, sigma_rho (mm).
    """
    r = _arm_reliability(scenario, arm, q)
    return {"beta": r["fosm_beta"], "pf": r["fosm_pf"], "mu_rho": r["mu_rho"], "sigma_rho": r["sigma_rho"]}


def linear_exact_pf(scenario, arm, q=None):
    """P(|e| > delta) exactly under the first-order error model e ~ N(0, J Sigma J^T).

    q as for fosm(); returns an array of N probabilities (a scalar for one configuration).
    """
    return _arm_reliability(scenario, arm, q)["linear_exact_pf"]


def form(scenario, arm, q=None):
    """Multi-point FORM / SORM of the exact limit state of one arm at one configuration.

    q: joint angles in degrees (default: the arm's desired configuration). Returns the report's
    "form" block as a dict: every design point (beta, alpha, local_minimum, pf_form, sorm_breitung,
    sorm_tvedt), pf_single, pf_multi, multi_is_upper_bound, the multi-point SORM values, searches.
    """
    return json.loads(_mmrel._form_json(_a.scenario(scenario, load_scenario), _a.arm(arm), _a.array("q", q, True)))


def sensitivity(scenario, target_pf=None, figure="series", tolerances="clearance", verify=True, samples=None,
                seed=1, threads=0, sample=False, estimator="auto"):
    """Which tolerance drives each component's failure probability: `mmrel sensitivity --json` as a dict.

    "arms" and (with a leader) "followers", each {"name", "pf_linear_exact", "sensitivity": [...]} with
    every random input ranked by the elasticity of the linear-exact Pf: input ("a2", "d4",
    "clearance3"), sigma and sigma_unit ("mm" or "deg"), dpf_dsigma per that unit, elasticity,
    form_importance (FORM's alpha^2 at the nearest design point).

    With target_pf, also "design": the largest common scale of the clearance sigmas (tolerances=
    "clearance") or of every sigma ("all") for which `figure` ("series", "parallel", "system", "R1",
    "R2'") has at most that probability under the first-order model, sampled there unless verify=False
    (`mmrel sensitivity --target-pf`).

    With sample=True, also sampled (`mmrel sensitivity --sample`, estimator "crude", "is" or "auto",
    samples, seed, threads): each input's "sampled" {dpf_dsigma, standard_error}, each component's
    "mc", "estimator", and "figures" (pairs, series, parallel, system), each {"name", "mc",
    "sensitivity": [{"arm", "input", "sigma", "sigma_unit", "elasticity", "sampled"}]}.
    """
    scenario = _a.scenario(scenario, load_scenario)
    sample, estimator = _a.flag("sample", sample), _a.text("estimator", estimator)
    samples, seed, threads = _a.count("samples", samples, 1, optional=True), _a.seed(seed), _a.threads(threads)
    if target_pf is None:
        return json.loads(_mmrel._sensitivity_json(scenario, sample, estimator, samples, seed, threads))
    return json.loads(_mmrel._design_json(scenario, _a.real("target_pf", target_pf), _a.text("figure", figure),
                                          _a.text("tolerances", tolerances), _a.flag("verify", verify), samples,
                                          seed, threads, sample, estimator))


def sample_errors(scenario, arm, n, seed=1, threads=0, inputs=False):
    """The sampled position errors |e| (mm) of one arm in samples 0 .. n-1 of the crude sampler.

    arm: an arm's name (its desired configuration) or a follower's ("R2'"). The numbers come from the
    same counter-based stream and arithmetic as the engine: for the same seed, the count of
    |e| > delta equals verify(..., estimator="crude", samples=n)'s failure count of that arm, for
    any thread count. Ctrl-C stops it at the next block boundary. With inputs=True, returns
    (errors, deviations): deviations is (n, 3 joints), the sampled deviations of the arm's random
    inputs as the kernel applies them, [a_1..a_n, d_1..d_n] in mm and [zeta_1..zeta_n] in radians
    (0 for an input without randomness), the order of random_input_jacobian.
    """
    return _mmrel._sample_errors(_a.scenario(scenario, load_scenario), _a.arm(arm, names_only=True), _a.count("n", n),
                                 _a.seed(seed), _a.threads(threads), _a.flag("inputs", inputs))


def bounds(beta, rho, method="all"):
    """System bounds from reliability indices: the dict of ``mmrel bounds --json``.

    beta: a sequence or array of m reliability indices; rho: one correlation for every pair, or an
    (m, m) matrix; method: "classic" (the paper's wide and narrow bounds) or "all" (also Kounias,
    Hunter and the LP bounds).
    """
    beta = _a.array("beta", beta)
    if beta.ndim != 1:
        raise ValueError("beta: expected a sequence of m reliability indices, got an array of shape %s"
                         % (beta.shape,))
    rho = _a.array("rho", rho)
    if rho.ndim not in (0, 2):
        raise ValueError("rho: expected one correlation or an (m, m) matrix, got an array of shape %s" % (rho.shape,))
    return json.loads(_mmrel._bounds_json(beta, float(rho) if rho.ndim == 0 else rho, _a.text("method", method)))


def _arm_reliability(scenario, arm, q):
    return _mmrel._arm_reliability(_a.scenario(scenario, load_scenario), _a.arm(arm), _a.array("q", q, True))


def _with_arm_and_angles(native):
    """native(scenario, arm, q=None) with its arguments checked, and its documentation."""
    @functools.wraps(native)
    def checked(scenario, arm, q=None):
        return native(_a.scenario(scenario, load_scenario), _a.arm(arm), _a.array("q", q, True))
    return checked


def _with_arrays(native, *names):
    """native(*arrays) with each converted to a float array, or a TypeError naming it."""
    @functools.wraps(native)
    def checked(*values, **named):
        given = dict(zip(names, values))
        unknown = [n for n in named if n not in names or n in given]
        if len(values) > len(names) or unknown:
            raise TypeError("%s: takes %s, got %d positional and %s" % (
                native.__name__, ", ".join(names), len(values), sorted(named) or "no keywords"))
        given.update(named)
        missing = [n for n in names if n not in given]
        if missing:
            raise TypeError("%s: missing %s" % (native.__name__, ", ".join(missing)))
        arrays = [_a.array(n, given[n]) for n in names]
        try:
            return native(*arrays)
        except ValueError as error:  # the library's name for a single argument may be another one
            if len(names) == 1 and not str(error).startswith(names[0]):
                raise ValueError("%s: %s" % (names[0], error)) from None
            raise
    return checked


tool_points = _with_arm_and_angles(_mmrel.tool_points)
tool_poses = _with_arm_and_angles(_mmrel.tool_poses)
random_input_jacobian = _with_arm_and_angles(_mmrel.random_input_jacobian)
pose_to_matrix = _with_arrays(_mmrel.pose_to_matrix, "pose")
matrix_to_pose = _with_arrays(_mmrel.matrix_to_pose, "matrix")
normal_cdf = _with_arrays(_mmrel.normal_cdf, "x")
normal_quantile = _with_arrays(_mmrel.normal_quantile, "p")
bivariate_normal_cdf = _with_arrays(_mmrel.bivariate_normal_cdf, "h", "k", "rho")
trivariate_normal_cdf = _with_arrays(_mmrel.trivariate_normal_cdf, "h1", "h2", "h3", "r12", "r13", "r23")


@functools.wraps(_mmrel.inverse_kinematics)
def inverse_kinematics(scenario, arm, pose, q_reference=None):
    try:
        return _mmrel.inverse_kinematics(_a.scenario(scenario, load_scenario), _a.arm(arm), _a.array("pose", pose),
                                         _a.array("q_reference", q_reference, True))
    except ValueError as error:  # the library names its joint-angle argument q
        if str(error).startswith("q: "):
            raise ValueError("q_reference: " + str(error)[3:]) from None
        raise
