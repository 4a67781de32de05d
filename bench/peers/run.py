#!/usr/bin/env python3
"""Peer benchmark: mmrel's kernel beside a plain scalar C++ loop, numpy and OpenTURNS, on one event.

    /usr/bin/python3 bench/peers/run.py [--build build/release] [--repetitions 5] [--core 0]

Every peer samples arm R1 of the paper at its desired configuration (its 12 random inputs: link
lengths, offsets and clearances with non-zero sigma) and counts eps > delta = 2.5 mm, on one thread
pinned to one core. The peers run interleaved (the order rotates each repetition) so that the
machine's drifts hit all of them alike; the table gives each peer's median samples/s, its ratio to
mmrel, and its Pf over all repetitions with a 95 % interval, so that one sees they estimate the same
thing. A benchmark, not a test: CI does not run it. Needs bench_peer_cpp (built with the benchmarks),
Debian's python3-numpy and python3-openturns.
"""
import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

# name, what it is, samples per run (about 1.5 s each on a 2024 server core)
PEERS = [
    ("mmrel", "mmrel production kernel (BatchedKernel, SIMD, counter-based Box-Muller)", 100_000_000),
    ("scalar", "plain C++ loop: std::mt19937_64 + std::normal_distribution, Eigen 4x4 DH products", 3_000_000),
    ("numpy", "numpy vectorized, batches of 10^6 (PCG64 normals)", 3_000_000),
    ("openturns", "OpenTURNS Monte Carlo, SymbolicFunction (ExprTk), blocks of 10^4", 2_000_000),
]


def command(peer, program, arm_file, samples, seed):
    if peer in ("mmrel", "scalar"):
        return [program, peer, str(samples), str(seed)]
    return [sys.executable, os.path.join(HERE, f"peer_{peer}.py"), arm_file, str(samples), str(seed)]


def measure(cmd, core):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env,
                         preexec_fn=lambda: os.sched_setaffinity(0, {core}))
    return json.loads(out.stdout.strip().splitlines()[-1])


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def versions():
    found = []
    for module in ("numpy", "openturns"):
        try:
            found.append(f"{module} {__import__(module).__version__}")
        except ImportError:
            found.append(f"{module} missing")
    return ", ".join(found)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default="build/release", help="the CMake build folder (default build/release)")
    parser.add_argument("--repetitions", type=int, default=5, help="runs of each peer (default 5)")
    parser.add_argument("--core", type=int, default=0, help="the core every run is pinned to (default 0)")
    parser.add_argument("--scale", type=float, default=1.0, help="multiplies every peer's samples per run")
    args = parser.parse_args()
    program = os.path.join(args.build, "bench", "bench_peer_cpp")
    if not os.access(program, os.X_OK):
        sys.exit(f"run.py: {program} not found; build it with cmake --build --preset release --target bench_peer_cpp")
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as arm:
        arm.write(subprocess.run([program, "describe"], check=True, capture_output=True, text=True).stdout)
    rates = {name: [] for name, _, _ in PEERS}
    counts = {name: [0, 0] for name, _, _ in PEERS}
    for repetition in range(args.repetitions):
        order = PEERS[repetition % len(PEERS):] + PEERS[:repetition % len(PEERS)]
        for name, _, samples in order:
            samples = max(10_000, int(samples * args.scale) // 10_000 * 10_000)
            result = measure(command(name, program, arm.name, samples, repetition + 1), args.core)
            rates[name].append(result["samples"] / result["seconds"])
            counts[name][0] += result["failures"]
            counts[name][1] += result["samples"]
            print(f"  repetition {repetition + 1}: {name:9s} {rates[name][-1]:.3e} samples/s", file=sys.stderr)
    os.unlink(arm.name)
    reference = statistics.median(rates["mmrel"])
    print(f"{cpu_model()}, one pinned core (core {args.core}), {args.repetitions} interleaved repetitions; "
          f"{versions()}")
    print()
    print("| sampler | samples/s (median) | mmrel / it | Pf (95 % interval) | samples |")
    print("|---|---|---|---|---|")
    for name, what, _ in PEERS:
        rate = statistics.median(rates[name])
        failures, samples = counts[name]
        p = failures / samples
        half = 1.96 * math.sqrt(p * (1 - p) / samples)
        print(f"| {what} | {rate:.3e} | {reference / rate:.1f}x | {p:.5f} [{p - half:.5f}, {p + half:.5f}] | "
              f"{samples:.3g} |")


if __name__ == "__main__":
    main()
