# Scenarios from files and dicts (validated like a file), bounds equal to `mmrel bounds --json`.
import copy
import json

import numpy as np
import pytest

import mmrel
from conftest import cli_json, source_path, without_timing


def paper_dict():
    with open(source_path("examples", "paper-section-4.json")) as f:
        return json.load(f)


def test_default_scenario_is_the_paper_example():
    s = mmrel.default_scenario()
    assert s.name == "paper-section-4"
    assert s.delta == 2.5
    assert s.arms == ["R1", "R2", "R3"]
    assert s.joints == {"R1": 6, "R2": 6, "R3": 6}


def test_a_dict_loads_like_the_file():
    from_dict = mmrel.load_scenario(paper_dict())
    from_file = mmrel.load_scenario(source_path("examples", "paper-section-4.json"))
    assert from_dict.name == from_file.name and from_dict.arms == from_file.arms
    a = mmrel.verify(from_dict, analytic_only=True).to_dict()
    b = mmrel.verify(from_file, analytic_only=True).to_dict()
    a.pop("scenario", None), b.pop("scenario", None)  # the source differs: "dict" and the path
    assert a == b


def test_a_bad_dict_raises_value_error_naming_the_path_and_value():
    bad = paper_dict()
    bad["delta"] = -1
    with pytest.raises(ValueError, match=r"delta.*-1"):
        mmrel.load_scenario(bad)
    bad = copy.deepcopy(paper_dict())
    bad["robots"]["six-axis"]["clearance_sigma"] = "wide"
    with pytest.raises(ValueError, match="clearance_sigma"):
        mmrel.load_scenario(bad)
    with pytest.raises(ValueError, match="no-such-file"):
        mmrel.load_scenario("no-such-file.json")
    with pytest.raises(TypeError):
        mmrel.load_scenario(42)


def test_bounds_equal_the_cli_json():
    beta = [2.8, 2.9, 3.0, 3.1, 3.2]
    expected = cli_json("bounds", "--beta", ",".join(map(str, beta)), "--rho", "0.8", "--method", "all")
    assert mmrel.bounds(beta, 0.8, method="all") == expected
    assert mmrel.bounds(np.array(beta), np.full((5, 5), 0.8) + 0.2 * np.eye(5)) == expected


def test_bounds_reject_a_bad_correlation():
    with pytest.raises(ValueError):
        mmrel.bounds([3.0, 3.1], 1.5)
    with pytest.raises(ValueError, match="method"):
        mmrel.bounds([3.0, 3.1], 0.5, method="best")


def test_design_equals_the_cli_json():
    path = source_path("examples", "clearance-0.05.json")
    args = ["sensitivity", path, "--target-pf", "1e-4", "--figure", "R2", "--samples", "20000", "--threads", "2"]
    expected = without_timing(cli_json(*args))
    got = mmrel.sensitivity(mmrel.load_scenario(path), target_pf=1e-4, figure="R2", samples=20000, threads=2)
    assert without_timing(got)["design"]["scale"] == expected["design"]["scale"]
    assert abs(got["design"]["pf_linear_exact"] / 1e-4 - 1) < 1e-6
    assert got["design"]["mc"] == expected["design"]["mc"]
    with pytest.raises(ValueError, match="tolerances"):
        mmrel.sensitivity(mmrel.default_scenario(), target_pf=1e-6, tolerances="links")


def test_sensitivity_equals_the_cli_json():
    expected = without_timing(cli_json("sensitivity"))
    got = mmrel.sensitivity(mmrel.default_scenario())
    assert without_timing(got) == expected
    r1 = got["arms"][0]
    assert r1["name"] == "R1" and len(r1["sensitivity"]) == 12
    elasticities = [abs(k["elasticity"]) for k in r1["sensitivity"]]
    assert elasticities == sorted(elasticities, reverse=True)


def test_sampled_sensitivity_equals_the_cli_json():
    path = source_path("examples", "clearance-0.05.json")
    args = ["sensitivity", path, "--sample", "--estimator", "crude", "--samples", "262144", "--seed", "2",
            "--threads", "2"]
    expected = without_timing(cli_json(*args))
    got = mmrel.sensitivity(mmrel.load_scenario(path), sample=True, estimator="crude", samples=262144, seed=2,
                            threads=2)
    assert without_timing(got) == expected
    assert got["estimator"] == "crude"
    assert "sampled" in got["arms"][1]["sensitivity"][0]
    assert [f["name"] for f in got["figures"]][-2:] == ["series", "parallel"]
    report = mmrel.verify(mmrel.load_scenario(path), estimator="crude", samples=262144, seed=2, threads=2,
                          sampled_sensitivities=True).to_dict()
    by_input = {k["input"]: k["sampled"] for k in report["arms"][1]["sensitivity"]}  # stacked order there
    assert all(by_input[k["input"]] == k["sampled"] for k in got["arms"][1]["sensitivity"])
    with pytest.raises(ValueError, match="sample.estimator"):
        mmrel.sensitivity(mmrel.default_scenario(), sample=True, estimator="subset")
