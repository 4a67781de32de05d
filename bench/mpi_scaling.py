#!/usr/bin/env python3
"""MPI scaling of `mmrel run` (crude sampling of the default scenario): 1 rank x 1 thread, 2 ranks x 1
thread (mpirun) and 1 rank x 2 threads, repeated and interleaved; prints the median sampling rates, their
ratios, and the bytes and time of one exchange of a wave's results (the reduction). A benchmark, not a
test: CI does not run it.

    python3 bench/mpi_scaling.py [--mmrel build/release/mmrel] [--samples 100000000] [--repeats 5]
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

CONFIGS = [  # (label, ranks (0: without mpirun), threads per rank)
    ("1 rank x 1 thread", 0, 1),
    ("2 ranks x 1 thread", 2, 1),
    ("1 rank x 2 threads", 0, 2),
]


def run_once(mmrel, ranks, threads, samples, seed):
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "r.json")
        command = [mmrel, "run", "--estimator", "crude", "--samples", str(samples), "--seed", str(seed),
                   "--threads", str(threads), "--quiet", "--json", report]
        if ranks > 0:
            command = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + command
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        with open(report) as f:
            return json.load(f)["run"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mmrel", default="build/release/mmrel")
    parser.add_argument("--samples", type=int, default=100_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    rates = {label: [] for label, _, _ in CONFIGS}
    exchanges = []
    for _ in range(args.repeats):  # interleaved: a slow spell of the machine hits every configuration
        for label, ranks, threads in CONFIGS:
            run = run_once(args.mmrel, ranks, threads, args.samples, args.seed)
            rates[label].append(run["samples_per_second"])
            if ranks > 1:
                exchanges.append(run["exchange"])

    base = statistics.median(rates[CONFIGS[0][0]])
    print(f"mmrel run, default scenario, {args.samples} crude samples, {args.repeats} interleaved repeats")
    print(f"{'configuration':<22}{'median samples/s':>18}{'x 1 rank x 1 thread':>22}")
    for label, _, _ in CONFIGS:
        median = statistics.median(rates[label])
        print(f"{label:<22}{median:>18.4g}{median / base:>22.3f}")
    two_ranks = statistics.median(rates[CONFIGS[1][0]])
    two_threads = statistics.median(rates[CONFIGS[2][0]])
    print(f"2 ranks x 1 thread / 1 rank x 2 threads: {two_ranks / two_threads:.3f}")
    per_exchange_bytes = statistics.median(e["bytes"] / e["exchanges"] for e in exchanges)
    per_exchange_seconds = statistics.median(e["seconds"] / e["exchanges"] for e in exchanges)
    per_reduction_seconds = statistics.median(e["reduction_seconds"] / e["exchanges"] for e in exchanges)
    waves = statistics.median(e["exchanges"] for e in exchanges)
    print(f"one exchange (2 ranks, a wave of 2 x 64 blocks, {waves:.0f} per run): {per_exchange_bytes:.0f} bytes; "
          f"its own cost {per_reduction_seconds * 1e6:.0f} us, rank 0's time in it "
          f"{per_exchange_seconds * 1e6:.0f} us (waiting for the slower rank included)")


if __name__ == "__main__":
    main()
