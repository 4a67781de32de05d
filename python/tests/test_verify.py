# verify() from Python: the same report as the command line, bit for bit; options and bad input.
import json
import threading
import time
import _thread

import pytest

import mmrel
from conftest import cli_json, source_path, without_timing


def test_default_scenario_equals_the_cli_json():
    report = mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=1 << 22, seed=7, threads=2)
    expected = cli_json("run", "--estimator", "crude", "--samples", str(1 << 22), "--seed", "7",
                        "--threads", "2", "--quiet")
    assert without_timing(report.to_dict()) == without_timing(expected)
    assert report.to_dict() == json.loads(report.to_json())


def test_clearance_importance_sampling_equals_the_cli_json():
    path = source_path("examples", "clearance-0.05.json")
    report = mmrel.verify(mmrel.load_scenario(path), estimator="is", samples=20000, seed=11, threads=2)
    expected = cli_json("run", path, "--estimator", "is", "--samples", "20000", "--seed", "11",
                        "--threads", "2", "--quiet")
    assert without_timing(report.to_dict()) == without_timing(expected)
    assert report.estimator == "is"


def test_report_attributes_carry_estimates_analytic_values_and_verdicts():
    report = mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=1 << 20, seed=3)
    names = [f.name for f in report.figures]
    assert names[:3] == ["R1", "R2", "R3"] and "series" in names and "parallel" in names
    series = report.figure("series")
    assert series.kind == "series"
    low, high = series.estimate.interval
    assert low <= series.estimate.p <= high
    assert series.estimate.samples == 1 << 20
    assert set(series.verdicts) == {c.method for c in series.checks if c.basis == "paper"}
    assert all(v in ("inside", "outside", "undecided") for v in series.verdicts.values())
    # The first-order model's intervals and their verdicts, as in the JSON's model_bounds / model_verdict.
    document = report.to_dict()
    assert set(series.model_verdicts) == {"narrow_best_order", "hunter", "lp", "lp3"}
    assert series.model_verdicts == document["series"]["model_verdict"]
    model_lp3 = next(c for c in series.checks if c.basis == "first_order_model" and c.method == "lp3")
    assert list(model_lp3.value) == document["series"]["model_bounds"]["lp3"]
    assert document["run"]["samples"] == 1 << 20
    with pytest.raises(KeyError):
        report.figure("no such figure")


def test_progress_callable_sees_every_wave():
    calls = []
    mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=1 << 23, seed=1,
                 progress=lambda done, planned, seconds: calls.append((done, planned, seconds)))
    assert len(calls) >= 2
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    assert calls[-1][0] == calls[-1][1] == 1 << 23


def test_an_exception_in_progress_propagates():
    def fail(done, planned, seconds):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=1 << 23, progress=fail)


def test_keyboard_interrupt_stops_a_long_run_within_the_current_wave():
    # Counted in waves (progress calls), not seconds: a wave is a fixed number of samples, so its
    # duration is the build's speed (about 0.2 s in release, seconds in the coverage build).
    fired = []
    waves = []

    def interrupt():
        fired.append(len(waves))
        _thread.interrupt_main()

    timer = threading.Timer(0.2, interrupt)

    def record_wave(done, planned, seconds):
        waves.append(done)
        if len(waves) == 1:
            timer.start()  # once sampling runs, so a slow analytic phase does not matter

    with pytest.raises(KeyboardInterrupt):
        mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=1 << 40,  # hours if ignored
                     progress=record_wave)
    timer.join()
    assert len(fired) == 1
    assert len(waves) - fired[0] <= 1, (fired, waves)  # at most the wave in flight finished
    assert waves[-1] < 1 << 40
    assert threading.active_count() == 1  # no thread left running


def test_bad_options_raise_value_error_naming_the_option():
    scenario = mmrel.default_scenario()
    with pytest.raises(ValueError, match="estimator"):
        mmrel.verify(scenario, estimator="fast")
    with pytest.raises(ValueError, match="confidence"):
        mmrel.verify(scenario, confidence=1.5)
    with pytest.raises(ValueError, match="samples"):
        mmrel.verify(scenario, samples=0)
    with pytest.raises(TypeError, match="progress"):
        mmrel.verify(scenario, progress="yes")


def test_a_task_estimator_must_be_crude_is_or_auto():
    scenario = mmrel.load_scenario(source_path("examples", "trajectory-waypoints.json"))
    with pytest.raises(ValueError, match="task_estimator"):
        mmrel.verify(scenario, analytic_only=True, task_estimator="subset")


def test_a_task_equals_the_cli_json_and_reports_first_passage():
    path = source_path("examples", "trajectory-waypoints.json")
    report = mmrel.verify(mmrel.load_scenario(path), estimator="crude", samples=4096, seed=5, threads=2,
                          task_samples=50000)
    expected = cli_json("run", path, "--estimator", "crude", "--samples", "4096", "--seed", "5",
                        "--threads", "2", "--task-samples", "50000", "--quiet")
    assert without_timing(report.to_dict()) == without_timing(expected)
    task = report.to_dict()["trajectory"]
    assert len(task["steps"]) == 201 and task["samples"] == 50000
    for figure in task["components"] + [task["series"]]:
        passage = figure["first_passage"]
        lower, upper = passage["bounds"]["first_order"]
        assert lower <= upper
        assert passage["mc"]["estimator"] == "crude" and passage["mc"]["samples"] == 50000
        assert passage["verdict"]["first_order"] in ("inside", "undecided")
        # The pairs of consecutive steps narrow the bounds, and hold the sample too.
        hunter_lower, hunter_upper = passage["bounds"]["hunter"]
        assert lower <= hunter_lower <= hunter_upper <= upper
        assert passage["verdict"]["hunter"] in ("inside", "undecided")
        assert passage["outcrossing"]["applies"] and passage["outcrossing"]["pf"] >= hunter_lower
        # A union fails at least as often as any of its steps.
        assert all(step["mc"]["pf"] <= passage["mc"]["pf"] for step in figure["steps"])


def test_settings_reach_every_option_as_the_cli_set_does():
    settings = {"rare.importance.block_size": 2048, "rare.importance.defensive_weight": 0.2,
                "form.compute_sorm": False}
    report = mmrel.verify(mmrel.load_scenario(source_path("examples/clearance-0.05.json")), estimator="is",
                          samples=20000, seed=3, threads=2, settings=settings)
    expected = cli_json("run", source_path("examples/clearance-0.05.json"), "--estimator", "is",
                        "--samples", "20000", "--seed", "3", "--threads", "2", "--quiet",
                        "--set", "rare.importance.block_size=2048",
                        "--set", "rare.importance.defensive_weight=0.2", "--set", "form.compute_sorm=false")
    assert without_timing(report.to_dict()) == without_timing(expected)
    plain = mmrel.verify(mmrel.load_scenario(source_path("examples/clearance-0.05.json")), estimator="is",
                         samples=20000, seed=3, threads=2)
    assert report.figures[0].estimate.p != plain.figures[0].estimate.p  # another proposal, other samples


def test_the_confidence_is_family_wise_unless_asked_per_check():
    family = mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=100000, seed=5, threads=2)
    run = family.to_dict()["run"]
    assert run["confidence"] == 0.95
    testing = run["multiple_testing"]
    assert testing["method"] == "sidak" and testing["intervals"] == 11
    assert testing["per_check_confidence"] ** 11 == pytest.approx(0.95, abs=1e-14)
    arm = family.to_dict()["arms"][0]
    assert arm["mc"]["confidence"] == testing["per_check_confidence"]
    assert set(arm["p_value"]) == set(arm["verdict"]) == {"fosm", "linear_exact"}
    each = mmrel.verify(mmrel.default_scenario(), estimator="crude", samples=100000, seed=5, threads=2,
                        per_check_confidence=True)
    expected = cli_json("run", "--estimator", "crude", "--samples", "100000", "--seed", "5", "--threads", "2",
                        "--per-check-confidence", "--quiet")
    assert without_timing(each.to_dict()) == without_timing(expected)
    assert each.to_dict()["run"]["multiple_testing"]["per_check_confidence"] == 0.95
    with pytest.raises(TypeError, match="per_check_confidence: expected True or False"):
        mmrel.verify(mmrel.default_scenario(), analytic_only=True, per_check_confidence="yes")


def test_settings_errors_name_the_path_and_the_value():
    paths = [s["path"] for s in mmrel.verify_settings()]
    assert "rare.subset.first_run.proposal" in paths and "ik.extra_starts" in paths
    with pytest.raises(ValueError, match=r"rare\.block_size: no such setting.*rare\.importance\.block_size"):
        mmrel.verify(mmrel.default_scenario(), analytic_only=True, settings={"rare.block_size": 1})
    with pytest.raises(ValueError, match=r"form\.max_iterations: expected an integer, got 2\.5"):
        mmrel.verify(mmrel.default_scenario(), analytic_only=True, settings={"form.max_iterations": 2.5})
    with pytest.raises(TypeError, match=r"settings\['ik.damping_mm'\]: expected a number"):
        mmrel.verify(mmrel.default_scenario(), analytic_only=True, settings={"ik.damping_mm": [1]})
    with pytest.raises(TypeError, match="settings: expected a dict"):
        mmrel.verify(mmrel.default_scenario(), analytic_only=True, settings=[("ik.damping_mm", 1)])
