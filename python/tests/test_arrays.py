# The numeric functions on numpy arrays: vectorized kinematics equals single calls, the normal CDFs
# against the committed reference table, shape errors name the expected shape.
import csv
import json
import re

import numpy as np
import pytest

import mmrel
from conftest import source_path
from numpy_dh import numpy_tool_points


def test_vectorized_tool_points_equal_single_calls():
    scenario = mmrel.default_scenario()
    rng = np.random.default_rng(5)
    q = rng.uniform(-180.0, 180.0, size=(200, 6))
    points = mmrel.tool_points(scenario, "R1", q)
    assert points.shape == (200, 3)
    for row in range(0, 200, 17):
        np.testing.assert_array_equal(points[row], mmrel.tool_points(scenario, 0, q[row]))


def test_tool_points_equal_an_independent_numpy_dh():
    with open(source_path("examples", "paper-section-4.json")) as f:
        robot = json.load(f)["robots"]["six-axis"]
    assert robot["tool"][3:] == [0, 0, 0]  # a translation only, as numpy_tool_points assumes
    q = np.random.default_rng(9).uniform(-170.0, 170.0, size=(500, 6))
    expected = numpy_tool_points(robot["dh"], np.array(robot["tool"][:3], dtype=float), q)
    np.testing.assert_allclose(mmrel.tool_points(mmrel.default_scenario(), "R1", q), expected, rtol=0, atol=1e-9)


def test_wrong_shape_names_the_expected_shape():
    scenario = mmrel.default_scenario()
    with pytest.raises(ValueError, match=r"\(N, 6\).*\(4, 5\)"):
        mmrel.tool_points(scenario, "R1", np.zeros((4, 5)))
    bad = np.zeros((3, 6))
    bad[2, 4] = np.nan
    with pytest.raises(ValueError, match=r"finite.*nan at \[2, 4\]"):
        mmrel.tool_points(scenario, "R1", bad)
    with pytest.raises(ValueError, match="arm"):
        mmrel.tool_points(scenario, "R9", np.zeros(6))


def test_bivariate_normal_against_the_reference_table():
    rows = []
    with open(source_path("tests", "data", "bvn_reference.csv")) as f:
        for r in csv.DictReader(f):
            value = float(r["value"])
            if value > 1e-300:
                rows.append((float(r["h"]), float(r["k"]), float(r["rho"]), value))
    assert len(rows) > 1000
    h, k, rho, value = (np.array(c) for c in zip(*rows))
    got = mmrel.bivariate_normal_cdf(h, k, rho)
    assert got.shape == h.shape
    assert np.max(np.abs(got - value) / value) < 1e-10


def test_normal_cdfs_broadcast():
    x = np.linspace(-5.0, 5.0, 11)
    lower = np.linspace(-8.0, 0.0, 17)  # the lower tail, where Phi keeps its relative precision
    np.testing.assert_allclose(mmrel.normal_quantile(mmrel.normal_cdf(lower)), lower, rtol=1e-14, atol=1e-15)
    grid = mmrel.bivariate_normal_cdf(x[:, None], x[None, :], 0.0)
    np.testing.assert_allclose(grid, np.outer(mmrel.normal_cdf(x), mmrel.normal_cdf(x)), rtol=1e-13, atol=0)
    t = mmrel.trivariate_normal_cdf(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert abs(float(t) - 0.125) < 1e-14


def test_fosm_and_linear_exact_equal_the_report_and_vectorize():
    scenario = mmrel.default_scenario()
    report = mmrel.verify(scenario, analytic_only=True).to_dict()
    for arm in scenario.arms:
        expected = next(c for c in report["arms"] if c["name"] == arm)
        f = mmrel.fosm(scenario, arm)
        assert float(f["beta"]) == expected["fosm"]["beta"]
        assert float(f["pf"]) == expected["fosm"]["pf"]
        assert float(mmrel.linear_exact_pf(scenario, arm)) == expected["linear_exact"]["pf"]
    q = np.stack([scenario.configuration("R1"), scenario.configuration("R2")])
    many = mmrel.linear_exact_pf(scenario, "R1", q)
    assert many.shape == (2,)
    for row in range(2):  # the same configuration one at a time, through degrees
        assert many[row] == mmrel.linear_exact_pf(scenario, "R1", q[row])
    np.testing.assert_allclose(many[0], mmrel.linear_exact_pf(scenario, "R1"), rtol=1e-12)


def test_tool_poses_carry_the_tool_points():
    scenario = mmrel.default_scenario()
    q = np.random.default_rng(2).uniform(-170.0, 170.0, size=(50, 6))
    poses = mmrel.tool_poses(scenario, "R1", q)
    assert poses.shape == (50, 4, 4)
    np.testing.assert_allclose(poses[:, :3, 3], mmrel.tool_points(scenario, "R1", q), rtol=0, atol=1e-9)
    rotations = poses[:, :3, :3]
    np.testing.assert_allclose(rotations @ rotations.transpose(0, 2, 1), np.broadcast_to(np.eye(3), (50, 3, 3)),
                               atol=1e-12)


def test_every_ik_branch_reaches_the_pose():
    scenario = mmrel.default_scenario()
    q = np.array([10.0, -30.0, 20.0, 40.0, 35.0, -60.0])
    target = mmrel.tool_poses(scenario, "R1", q)
    ik = mmrel.inverse_kinematics(scenario, "R1", target, q_reference=q)
    assert ik["method"] == "closed-form"
    assert 2 <= ik["solutions"].shape[0] <= 8 and ik["solutions"].shape[1] == 6
    for reached in mmrel.tool_poses(scenario, "R1", ik["solutions"]):
        np.testing.assert_allclose(reached, target, rtol=0, atol=1e-8)
    chosen = ik["solutions"][ik["chosen"]]
    np.testing.assert_allclose((chosen - q + 180.0) % 360.0 - 180.0, 0.0, atol=1e-8)
    far = mmrel.pose_to_matrix([5000.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(mmrel.UnreachablePoseError):
        mmrel.inverse_kinematics(scenario, "R1", far)


def test_pose_matrix_round_trip_and_bad_matrices():
    pose = np.array([100.0, -20.0, 300.0, 10.0, -35.0, 120.0])
    np.testing.assert_allclose(mmrel.matrix_to_pose(mmrel.pose_to_matrix(pose)), pose, rtol=0, atol=1e-10)
    sheared = mmrel.pose_to_matrix(pose)
    sheared[0, 1] += 0.1
    with pytest.raises(ValueError, match="rigid"):
        mmrel.matrix_to_pose(sheared)
    with pytest.raises(ValueError, match="shape"):
        mmrel.pose_to_matrix([1.0, 2.0])


def test_jacobian_gives_the_reports_error_covariance():
    with open(source_path("examples", "paper-section-4.json")) as f:
        robot = json.load(f)["robots"]["six-axis"]
    sigma = np.concatenate([robot["sigma"]["a"], robot["sigma"]["d"], np.full(6, np.radians(robot["clearance_sigma"]))])
    scenario = mmrel.default_scenario()
    report = mmrel.verify(scenario, analytic_only=True).to_dict()
    for arm in scenario.arms:
        j = mmrel.random_input_jacobian(scenario, arm)
        assert j.shape == (3, 18)
        covariance = j @ np.diag(sigma ** 2) @ j.T
        expected = next(c for c in report["arms"] if c["name"] == arm)["error_covariance_eigenvalues_mm2"]
        np.testing.assert_allclose(np.linalg.eigvalsh(covariance), expected, rtol=1e-10)


def test_sample_errors_count_the_engines_failures():
    scenario = mmrel.default_scenario()  # failures are frequent, so the count is a strong check
    n, seed = (1 << 18) + 123, 7
    report = mmrel.verify(scenario, estimator="crude", samples=n, seed=seed)
    for name in ["R1", "R2'"]:
        eps = mmrel.sample_errors(scenario, name, n, seed=seed)
        assert eps.shape == (n,)
        assert np.all(eps >= 0.0)
        failures = report.figure(name).estimate.failures
        assert 0 < failures < n
        assert int(np.count_nonzero(eps > scenario.delta)) == failures
        np.testing.assert_array_equal(eps[:1000], mmrel.sample_errors(scenario, name, 1000, seed=seed, threads=1))
    assert not np.array_equal(mmrel.sample_errors(scenario, "R1", 100, seed=8),
                              mmrel.sample_errors(scenario, "R1", 100, seed=seed))
    with pytest.raises(ValueError, match="R9"):
        mmrel.sample_errors(scenario, "R9", 10)


def test_sampled_deviations_give_the_errors_to_first_order():
    # Small errors (clearance 0.05 deg): |e| is |J dev| up to second-order terms.
    scenario = mmrel.load_scenario(source_path("examples", "clearance-0.05.json"))
    eps, deviations = mmrel.sample_errors(scenario, "R1", 2000, seed=3, inputs=True)
    assert deviations.shape == (2000, 18)
    np.testing.assert_array_equal(eps, mmrel.sample_errors(scenario, "R1", 2000, seed=3))
    linear = np.linalg.norm(deviations @ mmrel.random_input_jacobian(scenario, "R1").T, axis=1)
    np.testing.assert_allclose(linear, eps, rtol=1e-2)  # a wrong order or unit is off by O(1)


def test_form_of_an_arm_equals_the_reports_block():
    scenario = mmrel.default_scenario()
    report = mmrel.verify(scenario, analytic_only=True).to_dict()
    expected = next(c for c in report["arms"] if c["name"] == "R1")["form"]
    assert mmrel.form(scenario, "R1") == expected
    moved = mmrel.form(scenario, "R1", scenario.configuration("R1") + 5.0)
    assert moved["design_points"] and moved["pf_single"] != expected["pf_single"]
    with pytest.raises(ValueError, match="one configuration"):
        mmrel.form(scenario, "R1", np.zeros((2, 6)))


def test_an_arm_is_a_name_or_an_index_and_anything_else_says_so():
    # Found by the second hardening campaign: tool_points(S, 1.5) gave pybind's "Unable to cast".
    s = mmrel.default_scenario()
    by_name = mmrel.tool_points(s, "R2")
    assert np.array_equal(mmrel.tool_points(s, 1), by_name)
    assert np.array_equal(mmrel.tool_points(s, np.int64(1)), by_name)
    for bad, shown in ((1.5, "float 1.5"), (True, "bool True"), (None, "NoneType None"), ([0], "list [0]")):
        with pytest.raises(TypeError, match=r"arm: expected an arm's name \(str\) or index \(int\), got " +
                           re.escape(shown)):
            mmrel.tool_points(s, bad)
    with pytest.raises(ValueError, match=r"arm: index 7 outside \[0, 3\)"):
        mmrel.tool_points(s, 7)
