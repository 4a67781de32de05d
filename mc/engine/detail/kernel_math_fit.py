#!/usr/bin/env python3
"""Coefficients of the kernel's polynomials (mc/engine/detail/kernel_math.hpp), as C++ hexadecimal literals.

Each polynomial is a Chebyshev fit (near-minimax) computed with mpmath at 60 digits, then rounded to
double. Rerun to check the literals: python3 mc/engine/detail/kernel_math_fit.py (python3-mpmath).
"""
import mpmath as mp

mp.mp.dps = 60


def fit(function, upper, degree):
    """Coefficients c_0..c_degree (ascending powers of t) of a fit to function(t) on [0, upper]."""
    coefficients, error = mp.chebyfit(function, [0, upper], degree + 1, error=True)
    return list(reversed(coefficients)), error


def hex_literal(x):
    return float(x).hex()


def show(name, function, upper, degree, scale_of_error):
    """Prints the literals; scale_of_error turns the fit's absolute error into one relative to the result."""
    coefficients, error = fit(function, upper, degree)
    print(f"// {name}: degree {degree} in t on [0, {mp.nstr(upper, 6)}], "
          f"fit error {mp.nstr(error * scale_of_error, 3)} relative to the result")
    print(f"inline constexpr double k{name}[{degree + 1}] = {{"
          + ", ".join(hex_literal(c) for c in coefficients) + "};")
    return coefficients


def at(function, value_at_zero):
    return lambda t: function(t) if t > 0 else mp.mpf(value_at_zero)


two_pi = 2 * mp.pi
# sin(2 pi r) = r * S(r^2) and cos(2 pi r) = 1 + r^2 C(r^2) for |r| <= 1/8 (the angle within pi/4).
# The leading 2 pi is kept apart (kTwoPiHi + kTwoPiLo), so S(t) = 2 pi + t T(t) and T is fitted.
show("Sin2PiTail", at(lambda t: (mp.sin(two_pi * mp.sqrt(t)) / mp.sqrt(t) - two_pi) / t, -two_pi**3 / 6),
     mp.mpf(1) / 64, 5, mp.mpf(1) / 64 / two_pi)
show("Cos2Pi", at(lambda t: (mp.cos(two_pi * mp.sqrt(t)) - 1) / t, -two_pi**2 / 2), mp.mpf(1) / 64, 6,
     mp.mpf(1) / 64 / mp.cos(mp.pi / 4))
print(f"inline constexpr double kTwoPiHi = {hex_literal(two_pi)};")
print(f"inline constexpr double kTwoPiLo = {hex_literal(two_pi - mp.mpf(float(two_pi)))};")
# log m = 2 f (1 + s P(s)), f = (m - 1) / (m + 1), s = f^2, m in [sqrt(1/2), sqrt(2)).
s_max = ((mp.sqrt(2) - 1) / (mp.sqrt(2) + 1))**2
show("LogAtanh", at(lambda s: (mp.atanh(mp.sqrt(s)) / mp.sqrt(s) - 1) / s, mp.mpf(1) / 3), s_max, 6, s_max)
# sin z = z + z^3 P(z^2) and cos z - 1 = z^2 Q(z^2) for |z| <= 1/8 (a joint clearance).
z_max = mp.mpf(1) / 8
show("SinSmall", at(lambda t: (mp.sin(mp.sqrt(t)) - mp.sqrt(t)) / t**mp.mpf(1.5), -mp.mpf(1) / 6), z_max**2, 3,
     z_max**2)
# cos z - 1 = z^2 (-1/2 + z^2 R(z^2)): the exact -1/2 kept apart, R fitted.
show("CosSmallTail", at(lambda t: ((mp.cos(mp.sqrt(t)) - 1) / t + mp.mpf(1) / 2) / t, mp.mpf(1) / 24), z_max**2, 2,
     z_max**4 / 2)
