#!/usr/bin/env python3
"""Writes bvn_reference.csv (next to this script): reference values of the bivariate normal CDF

    Phi2(h, k; rho) = P(X <= h, Y <= k),   X, Y standard normal with correlation rho,

for tests/core/normal/test_normal.cpp. Run it with `python3 tests/data/generate_bvn_reference.py` (needs only
mpmath, Debian python3-mpmath; about 15 minutes on one core).

Everything is computed with mpmath at mp.dps = 40, by two methods of different character, and the
script stops unless they agree to 1e-25 relative on every row:

A. Plackett's identity d Phi2 / d rho = phi2(h, k; rho), the bivariate density, integrated over the
   correlation (as an angle, r = sin t) from a point where Phi2 is known in closed form: from rho0 = 0
   (Phi(h) Phi(k)) when rho >= 0, from rho0 = -1 (max(0, Phi(h) - Phi(-k))) when rho < 0. Every term
   is positive, so no digit cancels even where the value is 1e-600. This is the value written out.
B. The conditional form: with m = min(h, k), n = max(h, k), s = sqrt(1 - rho^2),
   Phi2 = int_{-inf}^{m} phi(x) Phi((n - rho x) / s) dx.

Both integrals use tanh-sinh quadrature (mpmath.quad) over pieces split at the features of the
integrand (its peak, the ends it concentrates at), refined by halving any piece whose error estimate is
not negligible. Method A shares nothing with the C++ code (Genz's Drezner-Wesolowsky formula, and
for values below 1e-3 the conditional form B by Gauss-Kronrod quadrature in double precision); B is the
same integral as the C++ small-value path but evaluated independently, at 40 digits, by tanh-sinh.

Inputs are the exact binary doubles: h, k and rho are written with repr(), which round-trips, and the
reference value is computed at that double, so it is the value at exactly the input the test parses.
Values are written to 25 significant digits.
"""
import pathlib
import sys

from mpmath import mp, mpf, ncdf, npdf, pi, quad, sqrt

from mp_normal import approaching, correlation_angle_form

mp.dps = 40

GRID = [-37, -20, -12, -8, -5, -3, -2, -1, -0.5, 0, 0.5, 1, 2, 3, 5, 8]
RHOS = [-0.999, -0.99, -0.9, -0.8, -0.5, -0.2, 0, 0.2, 0.5, 0.8, 0.9, 0.95, 0.99, 0.999]
# The paper's limit-state pairs (-beta_i, -beta_j) at rho = 0.8 (Eq. 28), and P_f23' of the follower.
PAPER = [(-3.0564, -3.1241), (-3.0564, -3.0124), (-3.1241, -3.0124), (-3.1534, -3.0426)]
AGREEMENT = mpf("1e-25")
PIECE_TOL = mpf("1e-34")  # refine a piece whose error estimate exceeds this times the whole value


def integrate(f, points):
    """Sum of tanh-sinh integrals of f over consecutive points, halving pieces with a large error.

    f is divided by its largest value at the inner points and midpoints first: mpmath's error
    estimates have an absolute floor, so the integrand must be of order 1 for a relative tolerance to
    be reachable. Pieces reaching to infinity are not split (their tanh-sinh mapping covers them).
    """
    pieces = [(points[i], points[i + 1]) for i in range(len(points) - 1) if points[i] < points[i + 1]]
    inside = points[1:-1] + [(a + b) / 2 for a, b in pieces if mp.isfinite(a) and mp.isfinite(b)]
    scale = max(f(p) for p in inside)
    if scale == 0:
        raise RuntimeError("the integrand vanishes at every point")
    g = lambda x: f(x) / scale  # noqa: E731
    results = []
    for a, b in pieces:
        v, e = quad(g, [a, b], error=True)
        results.append((a, b, v, e))
    for _ in range(30):
        total = sum(v for _, _, v, _ in results)
        bad = [r for r in results
               if r[3] > PIECE_TOL * abs(total) and mp.isfinite(r[0]) and mp.isfinite(r[1])]
        if not bad:
            return total * scale
        for r in bad:
            results.remove(r)
            a, b = r[0], r[1]
            mid = (a + b) / 2
            for lo, hi in ((a, mid), (mid, b)):
                v, e = quad(g, [lo, hi], error=True)
                results.append((lo, hi, v, e))
    raise RuntimeError("quadrature did not converge")


def by_correlation(h, k, rho):
    """Method A: Phi2(h, k; rho0) + int_{rho0}^{rho} phi2(h, k; r) dr, over an angle
    (mp_normal.correlation_angle_form)."""
    base, top, peak, f = correlation_angle_form(h, k, rho)
    if top == 0:
        return base
    points = [mpf(0), top] + approaching(top, top, 0, top, 12) + approaching(mpf(0), top, 0, top, 12)
    if peak is not None and 0 < peak < top:
        points += [peak] + approaching(peak, top, 0, top, 12)
    return base + integrate(f, sorted(set(points))) / (2 * pi)


def by_conditioning(h, k, rho):
    """Method B: int_{-inf}^{m} phi(x) Phi((n - rho x) / s) dx, m = min(h, k), n = max(h, k)."""
    m, n = min(h, k), max(h, k)
    s = sqrt((1 - rho) * (1 + rho))
    scale = 1 / max(mpf(1), -m)  # the decay length of phi left of m
    points = [-mp.inf, m] + [m - scale * mpf(2) ** j for j in range(-10, 8)]
    if rho != 0:  # Phi((n - rho x) / s) switches around x0 = n / rho over a length s / |rho|
        x0 = n / rho
        points += [x0] + approaching(x0, 64 * s / abs(rho), -mp.inf, m, 16)
    if m > 0:
        points += [mpf(0)]
    points = sorted(set(p for p in points if p <= m))
    return integrate(lambda x: npdf(x) * ncdf((n - rho * x) / s), points)


def reference(h_double, k_double, rho_double):
    h, k, rho = mpf(h_double), mpf(k_double), mpf(rho_double)  # exact binary values
    a = by_correlation(h, k, rho)
    b = by_conditioning(h, k, rho)
    if not (a > 0 and abs(a - b) <= AGREEMENT * a):
        raise AssertionError(f"methods disagree at h={h_double!r} k={k_double!r} rho={rho_double!r}: "
                             f"{mp.nstr(a, 30)} vs {mp.nstr(b, 30)}")
    return a


def main():
    cases = []
    for i, h in enumerate(GRID):
        for k in GRID[i:]:  # h <= k; the test checks the symmetry Phi2(h, k) = Phi2(k, h) separately
            for rho in RHOS:
                cases.append((float(h), float(k), rho))
    cases += [(h, k, 0.8) for h, k in PAPER]
    out = pathlib.Path(__file__).resolve().parent / "bvn_reference.csv"
    lines = ["h,k,rho,value"]
    for count, (h, k, rho) in enumerate(cases, 1):
        value = reference(h, k, rho)
        lines.append(f"{h!r},{k!r},{rho!r},{mp.nstr(value, 25, strip_zeros=False)}")
        if count % 100 == 0:
            print(f"{count}/{len(cases)}", file=sys.stderr, flush=True)
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {len(cases)} rows to {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
