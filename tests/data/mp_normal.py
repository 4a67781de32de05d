"""Pieces shared by generate_bvn_reference.py and generate_tvn_reference.py (mpmath, any precision)."""
from mpmath import acos, asin, cos, exp, mp, mpf, ncdf, sin


def approaching(target, span, lo, hi, levels):
    """Points target +- span * 2^-j, j = 0..levels, strictly inside (lo, hi)."""
    out = []
    for j in range(levels + 1):
        for sign in (-1, 1):
            p = target + sign * span * mpf(2) ** (-j)
            if lo < p < hi:
                out.append(p)
    return out


def correlation_angle_form(h, k, rho):
    """Phi2(h, k; rho) = base + (1 / 2 pi) int_0^top f, Plackett's identity over the correlation from
    rho0 = 0 (rho >= 0) or rho0 = -1 (rho < 0), returned as (base, top, peak, f); peak is the angle
    where f peaks, or None.

    With r = sin(t) the density times dr is exp(-(h^2 - 2 h k sin t + k^2) / (2 cos^2 t)) dt / (2 pi),
    free of the 1 / sqrt(1 - r^2) singularity. From rho0 = -1 the angle is u = t + pi/2, in which the
    quadratic form is (h + k)^2 - 4 h k sin^2(u/2) over 2 sin^2 u: no cancellation near r = -1.
    """
    if h * k != 0:  # in r the density peaks at sign(hk) min(|h|, |k|) / max(|h|, |k|)
        peak_r = (1 if h * k > 0 else -1) * min(abs(h), abs(k)) / max(abs(h), abs(k))
    else:
        peak_r = None
    if rho >= 0:
        base, top = ncdf(h) * ncdf(k), asin(rho)
        peak = asin(peak_r) if peak_r is not None else None

        def f(t):
            return exp(-(h * h - 2 * h * k * sin(t) + k * k) / (2 * cos(t) ** 2))
    else:
        with mp.workdps(2 * mp.dps):
            base = max(mpf(0), ncdf(h) - ncdf(-k))
        top = acos(-rho)
        peak = acos(-peak_r) if peak_r is not None else None

        def f(u):
            return exp(-((h + k) ** 2 - 4 * h * k * sin(u / 2) ** 2) / (2 * sin(u) ** 2))
    return base, top, peak, f
