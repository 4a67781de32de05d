"""numpy peer of the benchmark (bench/peers/run.py): vectorized batches of 10^6 samples.

    python3 peer_numpy.py ARM_JSON SAMPLES SEED

ARM_JSON is the output of `bench_peer_cpp describe`. Normals from numpy's default generator (PCG64),
every input whose sigma is not 0 drawn; the tool point by the backward DH recursion on arrays; a
failure is |p - p_nominal| > delta. Prints one JSON line: {"peer", "samples", "failures", "seconds"}.
"""
import json
import sys
import time

import numpy as np

BATCH = 1_000_000


def tool_points(arm, a, d, theta):
    """Tool point of T = prod_j Rz(theta_j) Tz(d_j) Tx(a_j) Rx(alpha_j), applied to the tool point."""
    shape = np.shape(theta[0])
    x, y, z = (np.full(shape, float(c)) for c in arm["tool"])
    for j in reversed(range(len(arm["a"]))):
        ca, sa = np.cos(arm["alpha"][j]), np.sin(arm["alpha"][j])
        y, z = ca * y - sa * z, sa * y + ca * z
        x = x + a[j]
        ct, st = np.cos(theta[j]), np.sin(theta[j])
        x, y = ct * x - st * y, st * x + ct * y
        z = z + d[j]
    return x, y, z


def inputs(arm, rng, count):
    """Link lengths, offsets and joint angles of `count` samples (nominal where the sigma is 0)."""
    def perturbed(nominal, sigma):
        return [n + s * rng.standard_normal(count) if s > 0 else np.full(count, n) for n, s in zip(nominal, sigma)]
    nominal_theta = [q + o for q, o in zip(arm["q"], arm["offset"])]
    return (perturbed(arm["a"], arm["sigma_a"]), perturbed(arm["d"], arm["sigma_d"]),
            perturbed(nominal_theta, arm["sigma_clearance"]))


def failures(arm, samples, seed):
    rng = np.random.default_rng(seed)
    nominal = tool_points(arm, arm["a"], arm["d"], [q + o for q, o in zip(arm["q"], arm["offset"])])
    count = 0
    done = 0
    while done < samples:
        n = min(BATCH, samples - done)
        x, y, z = tool_points(arm, *inputs(arm, rng, n))
        eps2 = (x - nominal[0]) ** 2 + (y - nominal[1]) ** 2 + (z - nominal[2]) ** 2
        count += int(np.count_nonzero(eps2 > arm["delta"] ** 2))
        done += n
    return count


def main():
    arm = json.loads(open(sys.argv[1]).read())
    samples, seed = int(sys.argv[2]), int(sys.argv[3])
    start = time.perf_counter()
    found = failures(arm, samples, seed)
    seconds = time.perf_counter() - start
    print(json.dumps({"peer": "numpy", "samples": samples, "failures": found, "seconds": seconds}))


if __name__ == "__main__":
    main()
