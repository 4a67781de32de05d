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
