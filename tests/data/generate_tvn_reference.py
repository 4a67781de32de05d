#!/usr/bin/env python3
"""Writes tvn_reference.csv (next to this script): reference values of the trivariate normal CDF

    Phi3(h1, h2, h3; r12, r13, r23) = P(X1 <= h1, X2 <= h2, X3 <= h3)

for standard normals with the correlations r12, r13, r23, for tests/core/normal/test_trivariate_normal.cpp. Run it
with `python3 tests/data/generate_tvn_reference.py` (needs only mpmath, Debian python3-mpmath; about
10 minutes on one core).

Everything is computed with mpmath, by two methods of different character:

A. Plackett's identity in three dimensions (the reduction Genz, Statistics and Computing 14, 2004,
   uses), worked out in closed form rather than by Genz's code. The variables are labelled so that
   |r23| is the largest correlation; along R(t) (r12 t, r13 t, r23), t from 0 to 1,
       Phi3(R) = Phi(h1) Phi2(h2, h3; r23)
               + int_0^1 [r12 phi2(h1, h2; r12 t) Phi((h3 - m3(t)) / s3(t))
                        + r13 phi2(h1, h3; r13 t) Phi((h2 - m2(t)) / s2(t))] dt,
   with phi2 the bivariate density and m, s the mean and deviation of the third variable given the
   other two at their limits. The integrand is elementary; Phi2 at the start is Plackett's identity
   in two dimensions over the correlation angle (as generate_bvn_reference.py does). With negative
   correlations the integrand is negative and digits cancel when the result is much smaller than the
   start: the working precision, mp.dps = 40, is raised by the number of digits that cancel (some 200
   for the smallest value, 1.9e-241). The integral is Gauss-Legendre quadrature over pieces of [0, 1]
   that crowd towards t = 1. This is the value written out.
B. On a subset (every 10th row, the paper's rows and the far-tail rows with negative correlations),
   the conditional form
       Phi3 = int_{-inf}^{h1} phi(x) Phi2((h2 - r12 x) / s2, (h3 - r13 x) / s3; rho) dx,
   s_j = sqrt(1 - r1j^2), rho = (r23 - r12 r13) / (s2 s3), conditioned on the variable least
   correlated with the others (the C++ code conditions on the most correlated one), with Phi2 again
   by Plackett's identity in two dimensions: a positive integrand, no cancellation (at mp.dps = 32,
   with Gauss-Legendre rather than tanh-sinh quadrature).
   The script stops unless A and B agree to 1e-22 relative.

The C++ code computes the conditional form by Gauss-Kronrod quadrature in double precision over a
double-precision Phi2 (Genz's Drezner-Wesolowsky formula, or its own conditional integral); method A,
the written value, shares neither the formula nor the quadrature with it.

Inputs are exact binary doubles (written with repr(), which round-trips) and the reference value is
computed at exactly that double. Values are written to 20 significant digits.
"""
import pathlib
import random
import sys

from mpmath import exp, log10, mp, mpf, ncdf, npdf, pi, quad, sqrt

from mp_normal import approaching, correlation_angle_form

BASE_DPS = 40
AGREEMENT = mpf("1e-22")

PLACKETT_LEVELS = 4
BVN_LEVELS = 2
PLACKETT_METHOD = "gauss-legendre"
CONDITIONING_DPS = 32
H_GRID = [-6.0, -3.0, -1.5, -0.5, 0.0, 1.0, 2.5]
PAPER_BETAS = (3.0564, 3.1241, 3.0124)


# ---------------------------------------------------------------------------------------------------
# Quadrature: mpmath.quad over pieces, halving any piece whose error estimate is not negligible.

def integrate(f, points, rel_tol, method="tanh-sinh"):
    """Sum of mpmath.quad over consecutive points (ascending), refined until every finite piece's
    error estimate is below rel_tol times the absolute integral. The integrand is scaled by its
    largest absolute value at the inner points and midpoints first (mpmath's error estimates have an
    absolute floor). Returns (integral, integral of |f| as estimated from the pieces)."""
    pieces = [(points[i], points[i + 1]) for i in range(len(points) - 1) if points[i] < points[i + 1]]
    if not pieces:
        return mpf(0), mpf(0)
    inside = list(points[1:-1]) + [(a + b) / 2 for a, b in pieces if mp.isfinite(a) and mp.isfinite(b)]
    scale = max([abs(f(p)) for p in inside] + [mpf(0)])
    if scale == 0:
        scale = mpf(1)
    g = lambda x: f(x) / scale  # noqa: E731
    results = []
    for a, b in pieces:
        v, e = quad(g, [a, b], error=True, method=method)
        results.append((a, b, v, e))
    for _ in range(40):
        size = sum(abs(v) for _, _, v, _ in results)
        bad = [r for r in results
               if r[3] > rel_tol * size and mp.isfinite(r[0]) and mp.isfinite(r[1])]
        if not bad:
            return sum(v for _, _, v, _ in results) * scale, size * scale
        for r in bad:
            results.remove(r)
            a, b = r[0], r[1]
            mid = (a + b) / 2
            for lo, hi in ((a, mid), (mid, b)):
                v, e = quad(g, [lo, hi], error=True, method=method)
                results.append((lo, hi, v, e))
    raise RuntimeError("quadrature did not converge")


# ---------------------------------------------------------------------------------------------------
# The bivariate CDF by Plackett's identity over the correlation angle (positive integrands).

def bvn(h, k, rho, levels=8, method="tanh-sinh"):
    """Phi2(h, k; rho) = base + int phi2 dr, from rho0 = 0 (rho >= 0) or rho0 = -1 (rho < 0), with
    r = sin t; relatively accurate also far in the tails."""
    if h == mp.inf:
        return ncdf(k)
    if k == mp.inf:
        return ncdf(h)
    tol = mpf(10) ** (-(mp.dps - 6))
    base, top, peak, f = correlation_angle_form(h, k, rho)
    if top == 0:
        return base
    points = [mpf(0), top] + approaching(top, top, 0, top, levels)
    points += approaching(mpf(0), top, 0, top, levels)
    if peak is not None and 0 < peak < top:
        points += [peak] + approaching(peak, top, 0, top, levels)
    value, _ = integrate(f, sorted(set(points)), tol, method)
    return base + value / (2 * pi)


# ---------------------------------------------------------------------------------------------------
# Method A: Plackett's identity in three dimensions.

def by_plackett(h, r):
    """h = (h1, h2, h3), r = {(0, 1): r12, (0, 2): r13, (1, 2): r23}, all mpf; returns (value, size)
    where size bounds the terms that were added (base and the integral of |integrand|)."""
    # Label the variables so that the pair (1, 2) (0-based) has the largest |r|.
    pairs = sorted(r, key=lambda p: abs(r[p]))
    j, k = pairs[-1]
    i = 3 - j - k
    h1, h2, h3 = h[i], h[j], h[k]
    r12, r13, r23 = r[tuple(sorted((i, j)))], r[tuple(sorted((i, k)))], r[(j, k)]
    base = ncdf(h1) * bvn(h2, h3, r23, BVN_LEVELS, PLACKETT_METHOD)
    if r12 == 0 and r13 == 0:
        return base, base

    def phi2(x, y, c):
        q = 1 - c * c
        return exp(-(x * x - 2 * c * x * y + y * y) / (2 * q)) / (2 * pi * sqrt(q))

    def f(t):
        c12, c13 = r12 * t, r13 * t
        det = 1 - c12 * c12 - c13 * c13 - r23 * r23 + 2 * c12 * c13 * r23
        total = mpf(0)
        if r12 != 0:
            q = 1 - c12 * c12
            m3 = ((c13 - c12 * r23) * h1 + (r23 - c12 * c13) * h2) / q
            s3 = sqrt(det / q)
            total += r12 * phi2(h1, h2, c12) * ncdf((h3 - m3) / s3)
        if r13 != 0:
            q = 1 - c13 * c13
            m2 = ((c12 - c13 * r23) * h1 + (r23 - c12 * c13) * h3) / q
            s2 = sqrt(det / q)
            total += r13 * phi2(h1, h3, c13) * ncdf((h2 - m2) / s2)
        return total

    points = [mpf(0), mpf(1)] + approaching(mpf(1), mpf(1), 0, 1, PLACKETT_LEVELS)
    tol = mpf(10) ** (-(mp.dps - 6))
    value, size = integrate(f, sorted(set(points)), tol, PLACKETT_METHOD)
    return base + value, base + size


def plackett_reference(h, r):
    """Method A with the precision raised by the digits that cancel."""
    dps = BASE_DPS
    while True:
        with mp.workdps(dps):
            hh = tuple(mpf(x) for x in h)
            rr = {p: mpf(v) for p, v in r.items()}
            value, size = by_plackett(hh, rr)
            if value > 0:
                lost = int(log10(size / value)) + 1
                if lost <= dps - BASE_DPS:
                    return +value
                need = BASE_DPS + lost + 5
            else:
                need = 2 * dps
        if need > 1200:
            raise RuntimeError(f"too much cancellation at h={h} r={r}")
        dps = max(need, dps + 10)


# ---------------------------------------------------------------------------------------------------
# Method B: the conditional form with the inner Phi2 by Plackett's identity.

def by_conditioning(h, r):
    def corr(a, b):
        return r[tuple(sorted((a, b)))]
    i = min(range(3), key=lambda v: max(abs(corr(v, w)) for w in range(3) if w != v))
    j, k = [v for v in range(3) if v != i]
    h1, h2, h3 = h[i], h[j], h[k]
    r12, r13, r23 = corr(i, j), corr(i, k), corr(j, k)
    s2, s3 = sqrt(1 - r12 * r12), sqrt(1 - r13 * r13)
    rho = (r23 - r12 * r13) / (s2 * s3)

    def f(x):
        return npdf(x) * bvn((h2 - r12 * x) / s2, (h3 - r13 * x) / s3, rho, 1, "gauss-legendre")

    points = [-mp.inf, h1] + [h1 - mpf(2) ** e for e in range(-2, 4)]
    for hj, rj, sj in ((h2, r12, s2), (h3, r13, s3)):
        if rj != 0:  # Phi((hj - rj x) / sj) switches at hj / rj over sj / |rj|
            points += [hj / rj] + approaching(hj / rj, 4 * sj / abs(rj), -mp.inf, h1, 1)
    points = sorted(set(p for p in points if p <= h1))
    value, _ = integrate(f, points, mpf(10) ** (-(mp.dps - 8)), "gauss-legendre")
    return value


def conditioning_reference(h, r):
    with mp.workdps(CONDITIONING_DPS):
        return by_conditioning(tuple(mpf(x) for x in h), {p: mpf(v) for p, v in r.items()})


# ---------------------------------------------------------------------------------------------------
# The table.

def det3(r12, r13, r23):
    return 1 - r12 * r12 - r13 * r13 - r23 * r23 + 2 * r12 * r13 * r23


def cases():
    out = []
    sorted_triples = [(a, b, c) for ai, a in enumerate(H_GRID) for bi, b in enumerate(H_GRID[ai:], ai)
                      for c in H_GRID[bi:]]
    all_triples = [(a, b, c) for a in H_GRID for b in H_GRID for c in H_GRID]
    rng = random.Random(20240611)
    # Equicorrelated: every sorted triple of limits (the value is symmetric).
    for rho in (0.5, 0.95, -0.3):
        out += [(t, (rho, rho, rho)) for t in sorted_triples]
    # A few at independence, at 0.8 and near the singular -0.5.
    for rho, n in ((0.0, 10), (0.8, 20), (-0.45, 12)):
        out += [(t, (rho, rho, rho)) for t in rng.sample(sorted_triples, n)]
    # Far tails with negative correlations: values down to 1e-241.
    out += [((-6.0, -6.0, -6.0), (-0.45, -0.45, -0.45)), ((-6.0, -6.0, 1.0), (-0.45, -0.45, -0.45)),
            ((-3.0, -3.0, -3.0), (-0.45, -0.45, -0.45)), ((-6.0, -3.0, 1.0), (-0.45, -0.45, -0.45))]
    # The paper's three arms at the assumed rho = 0.8: P(E1 E2 E3) = Phi3(-beta; 0.8).
    b1, b2, b3 = PAPER_BETAS
    out.append(((-b1, -b2, -b3), (0.8, 0.8, 0.8)))
    out.append(((-b2, -b3, -b1), (0.8, 0.8, 0.8)))
    out.append(((-b1, -b2, -b3), (0.5, 0.5, 0.5)))
    out.append(((-b1, -b2, -b3), (0.95, 0.95, 0.95)))
    out.append(((-b1, -b2, -b3), (0.0, 0.0, 0.0)))
    # Mixed signs and strengths, on ordered triples (the value is not symmetric).
    for corr in ((0.8, -0.4, -0.5), (0.3, -0.6, 0.2), (0.9, 0.6, 0.3), (-0.7, 0.2, 0.5),
                 (0.95, 0.0, 0.0), (0.0, -0.3, 0.95), (0.999, 0.5, 0.5), (-0.9, 0.9, -0.85)):
        assert det3(*corr) > 0, corr
        out += [(t, corr) for t in rng.sample(all_triples, 16)]
    # Random valid matrices: r = D^-1/2 A A^T D^-1/2 for a random 3 x 3 A (fixed seed).
    for _ in range(24):
        a = [[rng.gauss(0.0, 1.0) for _ in range(3)] for _ in range(3)]
        c = [[sum(a[i][m] * a[j][m] for m in range(3)) for j in range(3)] for i in range(3)]
        corr = tuple(round(c[i][j] / (c[i][i] * c[j][j]) ** 0.5, 6) for i, j in ((0, 1), (0, 2), (1, 2)))
        if det3(*corr) <= 1e-4:
            continue
        out += [(t, corr) for t in rng.sample(all_triples, 3)]
    return out


def main():
    rows = cases()
    out = pathlib.Path(__file__).resolve().parent / "tvn_reference.csv"
    lines = ["h1,h2,h3,r12,r13,r23,value"]
    checked = 0
    for count, (h, corr) in enumerate(rows):
        h = tuple(float(x) for x in h)
        corr = tuple(float(x) for x in corr)
        r = {(0, 1): corr[0], (0, 2): corr[1], (1, 2): corr[2]}
        value = plackett_reference(h, r)
        far_tail = h.count(-6.0) >= 2 and min(corr) <= -0.45  # where method A cancels most
        if count % 10 == 0 or far_tail or h[0] == -PAPER_BETAS[0]:
            other = conditioning_reference(h, r)
            if not (value > 0 and abs(value - other) <= AGREEMENT * value):
                raise AssertionError(f"methods disagree at h={h} r={corr}: {mp.nstr(value, 30)} vs "
                                     f"{mp.nstr(other, 30)}")
            checked += 1
        cells = [repr(x) for x in h + corr]
        lines.append(",".join(cells) + "," + mp.nstr(value, 20, strip_zeros=False))
        if (count + 1) % 25 == 0:
            print(f"{count + 1}/{len(rows)} ({checked} cross-checked)", file=sys.stderr, flush=True)
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {len(rows)} rows to {out} ({checked} cross-checked by method B)", file=sys.stderr)


if __name__ == "__main__":
    main()
