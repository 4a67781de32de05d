"""Python benchmarks of mmrel (a script, not a timed test): the overhead of verify() against the
command line on the same run, and vectorized forward kinematics against the numpy DH a user would
write. Medians of interleaved repetitions, measured in one run.

    PYTHONPATH=build/release/python python3 python/bench/bench_python.py [--cli build/release/mmrel]
"""
import argparse
import json
import os
import statistics
import subprocess
import time

import sys

import numpy as np

import mmrel

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
from numpy_dh import numpy_tool_points  # noqa: E402  (the tests' numpy reference)


def timed(f):
    start = time.perf_counter()
    f()
    return time.perf_counter() - start


def overhead(cli, samples, repetitions):
    """Two measures: the Python layer's own cost (the wall time of verify() outside the library's
    sampling run, whose seconds the report carries), and verify() against the command line."""
    scenario = mmrel.default_scenario()
    py, py_outside, native, native_run = [], [], [], []
    for _ in range(repetitions):  # interleaved, so that the machine's load hits both alike
        start = time.perf_counter()
        report = mmrel.verify(scenario, estimator="crude", samples=samples, seed=1)
        py.append(time.perf_counter() - start)
        py_outside.append(py[-1] - report.to_dict()["run"]["seconds"])
        start = time.perf_counter()
        out = subprocess.run([cli, "run", "--estimator", "crude", "--samples", str(samples), "--seed", "1",
                              "--quiet", "--json", "-"], check=True, capture_output=True, text=True).stdout
        native.append(time.perf_counter() - start)
        native_run.append(json.loads(out)["run"]["seconds"])
    p, c = statistics.median(py), statistics.median(native)
    print("verify(), %d samples (medians of %d): Python %.3f s, of which %.4f s outside the sampling run "
          "(%.3f %%); command line %.3f s (sampling %.3f s): Python %+.2f %%"
          % (samples, repetitions, p, statistics.median(py_outside), 100.0 * statistics.median(py_outside) / p,
             c, statistics.median(native_run), 100.0 * (p - c) / c))


def kinematics(rows, repetitions):
    with open(os.path.join(SOURCE_DIR, "examples", "paper-section-4.json")) as f:
        robot = json.load(f)["robots"]["six-axis"]
    tool = np.array(robot["tool"][:3], dtype=float)
    q = np.random.default_rng(1).uniform(-170.0, 170.0, size=(rows, 6))
    scenario = mmrel.default_scenario()
    ours, numpy_times = [], []
    for _ in range(repetitions):
        ours.append(timed(lambda: mmrel.tool_points(scenario, "R1", q)))
        numpy_times.append(timed(lambda: numpy_tool_points(robot["dh"], tool, q)))
    assert np.allclose(mmrel.tool_points(scenario, "R1", q), numpy_tool_points(robot["dh"], tool, q), atol=1e-9)
    a, b = statistics.median(ours), statistics.median(numpy_times)
    print("forward kinematics, %d configurations: mmrel.tool_points %.4f s, numpy DH %.4f s (medians of %d): "
          "%.1fx" % (rows, a, b, repetitions, b / a))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", default=os.path.join(SOURCE_DIR, "build", "release", "mmrel"))
    parser.add_argument("--samples", type=int, default=200_000_000)
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    kinematics(1_000_000, 5)
    overhead(args.cli, args.samples, args.repetitions)
