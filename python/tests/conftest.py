# Shared helpers of the Python tests: the command line and the source tree, from ctest's environment.
import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("MMREL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
# Timing fields and the version string: the only keys allowed to differ between two equal runs.
TIMING_KEYS = {"seconds", "samples_per_second", "arm_samples_per_second", "step_evaluations_per_second",
               "mmrel_version"}


def source_path(*parts):
    return os.path.join(SOURCE_DIR, *parts)


def cli_json(*args):
    cli = os.environ.get("MMREL_CLI")
    if not cli:
        pytest.skip("MMREL_CLI is not set (run the tests through ctest)")
    out = subprocess.run([cli, *args, "--json", "-"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def without_timing(value):
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value
