# The Python example runs and writes its picture (skipped where matplotlib is not installed).
import runpy
import sys

import pytest

from conftest import source_path


def test_verify_paper_example_writes_its_picture(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    picture = tmp_path / "verify-paper.png"
    monkeypatch.setattr(sys, "argv", ["verify_paper.py", str(picture)])
    runpy.run_path(source_path("examples", "python", "verify_paper.py"), run_name="__main__")
    assert picture.stat().st_size > 10_000


def test_plot_trajectory_draws_a_task_report(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    import json
    from conftest import cli_json
    report = cli_json("run", source_path("examples", "trajectory-transport.json"), "--estimator", "crude",
                      "--samples", "4096", "--task-samples", "20000", "--quiet")
    data = tmp_path / "task.json"
    data.write_text(json.dumps(report))
    picture = tmp_path / "trajectory.png"
    monkeypatch.setattr(sys, "argv", ["plot_trajectory.py", str(data), str(picture)])
    runpy.run_path(source_path("examples", "plot_trajectory.py"), run_name="__main__")
    assert picture.stat().st_size > 10_000
