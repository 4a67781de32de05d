"""OpenTURNS peer of the benchmark (bench/peers/run.py): its Monte Carlo on a SymbolicFunction.

    python3 peer_openturns.py ARM_JSON SAMPLES SEED

ARM_JSON is the output of `bench_peer_cpp describe`. The inputs whose sigma is not 0 are independent
standard normals (ot.Normal); the position error eps is one SymbolicFunction (an ExprTk program of
the backward DH recursion, numbers inlined); the event is eps > delta, estimated by
ProbabilitySimulationAlgorithm with a MonteCarloExperiment for exactly SAMPLES samples (blocks of
10^4). Prints one JSON line: {"peer", "samples", "failures", "seconds"}.
"""
import json
import math
import sys
import time

import openturns as ot

BLOCK = 10_000


def nominal_tool_point(arm):
    x, y, z = arm["tool"]
    for j in reversed(range(len(arm["a"]))):
        ca, sa = math.cos(arm["alpha"][j]), math.sin(arm["alpha"][j])
        y, z = ca * y - sa * z, sa * y + ca * z
        x += arm["a"][j]
        theta = arm["q"][j] + arm["offset"][j]
        x, y = math.cos(theta) * x - math.sin(theta) * y, math.sin(theta) * x + math.cos(theta) * y
        z += arm["d"][j]
    return x, y, z


def error_function(arm):
    """eps(u) with u the standard normals of the random inputs, as one SymbolicFunction."""
    names = []

    def value(nominal, sigma):
        if sigma == 0:
            return repr(nominal)
        names.append(f"u{len(names)}")
        return f"({nominal!r} + {sigma!r} * {names[-1]})"

    n = len(arm["a"])
    a = [value(arm["a"][j], arm["sigma_a"][j]) for j in range(n)]
    d = [value(arm["d"][j], arm["sigma_d"][j]) for j in range(n)]
    theta = [value(arm["q"][j] + arm["offset"][j], arm["sigma_clearance"][j]) for j in range(n)]
    tx, ty, tz = arm["tool"]
    program = [f"var x := {tx!r}", f"var y := {ty!r}", f"var z := {tz!r}", "var wy := 0", "var wx := 0",
               "var t := 0"]
    for j in reversed(range(n)):
        ca, sa = math.cos(arm["alpha"][j]), math.sin(arm["alpha"][j])
        program += [f"wy := {ca!r} * y - {sa!r} * z", f"z := {sa!r} * y + {ca!r} * z", f"wx := x + {a[j]}",
                    f"t := {theta[j]}", "x := cos(t) * wx - sin(t) * wy", "y := sin(t) * wx + cos(t) * wy",
                    f"z := z + {d[j]}"]
    nx, ny, nz = nominal_tool_point(arm)
    program.append(f"eps := sqrt((x - {nx!r})^2 + (y - {ny!r})^2 + (z - {nz!r})^2)")
    return ot.SymbolicFunction(names, ["eps"], "; ".join(program)), len(names)


def failures(arm, samples, seed):
    function, dimension = error_function(arm)
    ot.RandomGenerator.SetSeed(seed)
    event = ot.ThresholdEvent(ot.CompositeRandomVector(function, ot.RandomVector(ot.Normal(dimension))),
                              ot.Greater(), arm["delta"])
    algorithm = ot.ProbabilitySimulationAlgorithm(event, ot.MonteCarloExperiment())
    algorithm.setBlockSize(BLOCK)
    algorithm.setMaximumOuterSampling(samples // BLOCK)
    algorithm.setMaximumCoefficientOfVariation(0.0)  # never stop early: exactly the samples asked for
    algorithm.setMaximumStandardDeviation(0.0)
    algorithm.run()
    result = algorithm.getResult()
    done = result.getOuterSampling() * result.getBlockSize()
    return round(result.getProbabilityEstimate() * done), done


def main():
    ot.TBB.SetThreadsNumber(1)  # single-threaded, like every peer
    arm = json.loads(open(sys.argv[1]).read())
    samples, seed = int(sys.argv[2]), int(sys.argv[3])
    if samples % BLOCK:
        sys.exit(f"peer_openturns: SAMPLES must be a multiple of {BLOCK}")
    start = time.perf_counter()
    found, done = failures(arm, samples, seed)
    seconds = time.perf_counter() - start
    print(json.dumps({"peer": "openturns", "samples": done, "failures": found, "seconds": seconds}))


if __name__ == "__main__":
    main()
