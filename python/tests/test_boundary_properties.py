# Property tests of the Python boundary (issue 33), with Debian's python3-hypothesis: every public
# function, called with one argument replaced by a value of a random type or shape, gives a result or a
# TypeError / ValueError whose message names that argument, never pybind11's signature dump, a
# RuntimeError or a crash.
import math
import os

import numpy as np
import pytest

import mmrel

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

SCENARIO = mmrel.default_scenario()

# Values of every kind a notebook might pass. Numbers stay small or out of range, so that an accepted
# count never asks for hours of sampling.
ODD = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from([-2**70, -1, 0, 1, 2, 7, 2**64, 2**70]) | st.integers(0, 50),
    st.sampled_from([math.nan, math.inf, -math.inf, -0.5, 0.0, 0.5, 2.5, 1.0, 3.0, 1e300, -1e300])
    | st.floats(-10, 10),
    st.text(max_size=6),
    st.lists(st.one_of(st.floats(-5, 5), st.text(max_size=2)), max_size=7),
    st.dictionaries(st.text(max_size=3), st.integers(0, 3), max_size=2),
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=7),
               elements=st.floats(allow_nan=True, allow_infinity=True)),
    st.builds(object),
)

POSE = [500.0, 100.0, 400.0, 180.0, 0.0, 180.0]

# Each public function with a valid call: (function, keyword arguments).
CALLS = {
    "tool_points": (mmrel.tool_points, dict(scenario=SCENARIO, arm="R1", q=None)),
    "tool_poses": (mmrel.tool_poses, dict(scenario=SCENARIO, arm="R2", q=[0.0] * 6)),
    "random_input_jacobian": (mmrel.random_input_jacobian, dict(scenario=SCENARIO, arm=0, q=None)),
    "inverse_kinematics": (mmrel.inverse_kinematics, dict(scenario=SCENARIO, arm="R1", pose=POSE, q_reference=None)),
    "pose_to_matrix": (mmrel.pose_to_matrix, dict(pose=POSE)),
    "matrix_to_pose": (mmrel.matrix_to_pose, dict(matrix=np.eye(4))),
    "normal_cdf": (mmrel.normal_cdf, dict(x=0.5)),
    "normal_quantile": (mmrel.normal_quantile, dict(p=0.25)),
    "bivariate_normal_cdf": (mmrel.bivariate_normal_cdf, dict(h=0.1, k=0.2, rho=0.3)),
    "trivariate_normal_cdf": (mmrel.trivariate_normal_cdf, dict(h1=0.0, h2=0.1, h3=0.2, r12=0.1, r13=0.2, r23=0.3)),
    "fosm": (mmrel.fosm, dict(scenario=SCENARIO, arm="R1", q=None)),
    "linear_exact_pf": (mmrel.linear_exact_pf, dict(scenario=SCENARIO, arm="R3", q=None)),
    "form": (mmrel.form, dict(scenario=SCENARIO, arm="R1", q=None)),
    "sample_errors": (mmrel.sample_errors, dict(scenario=SCENARIO, arm="R1", n=100, seed=1, threads=1, inputs=False)),
    "bounds": (mmrel.bounds, dict(beta=[1.0, 2.0, 2.5], rho=0.5, method="all")),
    "sensitivity": (mmrel.sensitivity, dict(scenario=SCENARIO, seed=1, threads=1)),
    "verify": (mmrel.verify, dict(scenario=SCENARIO, samples=1000, seed=1, threads=1, estimator="crude",
                                  confidence=0.95, analytic_only=True, control_variate=False)),
}

FORBIDDEN = ("incompatible function arguments", "Unable to cast", "Invoked with")


def _names_the_argument(name, value, message):
    if name in message:
        return True
    # A scenario given as a dict or a path is loaded: its errors name the JSON path or the file.
    return name == "scenario" and isinstance(value, (dict, str)) and (message.startswith("dict: ") or
                                                                       str(value) in message)


def _call_with(function, baseline, name, value):
    arguments = dict(baseline)
    arguments[name] = value
    try:
        function(**arguments)
    except (TypeError, ValueError) as error:
        message = str(error)
        assert not any(text in message for text in FORBIDDEN), "%s(%s=%r): %s" % (
            function.__name__, name, value, message)
        assert _names_the_argument(name, value, message), "%s(%s=%r): %s" % (
            function.__name__, name, value, message)


@pytest.mark.parametrize("call", sorted(CALLS))
def test_the_valid_calls_give_results(call):
    function, arguments = CALLS[call]
    function(**arguments)


@pytest.mark.parametrize("call", sorted(CALLS))
@settings(max_examples=int(os.environ.get("MMREL_HYPOTHESIS_EXAMPLES", "60")), deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_one_odd_argument_is_a_result_or_an_error_naming_it(call, data):
    function, baseline = CALLS[call]
    name = data.draw(st.sampled_from(sorted(baseline)), label="argument")
    _call_with(function, baseline, name, data.draw(ODD, label="value"))
