"""The Python boundary's argument checks: each names the argument, the value and what is expected, so
that a wrong argument never reaches pybind11 (whose error lists the private function's signature).
The library checks the ranges it owns (a confidence in (0, 1), an estimator's name) and names them too.
"""

import math
import numbers
import os

import numpy as np

from . import _mmrel

_UINT64_MAX = 2**64 - 1
_INT_MAX = 2**31 - 1


def _shown(value):
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _got(value):
    return "got %s %s" % (type(value).__name__, _shown(value))


def scenario(value, load):
    """A Scenario; a dict or a path is loaded with load (mmrel.load_scenario)."""
    if isinstance(value, _mmrel.Scenario):
        return value
    if isinstance(value, (dict, str, os.PathLike)):
        return load(value)
    raise TypeError("scenario: expected a mmrel.Scenario (mmrel.default_scenario(), or "
                    "mmrel.load_scenario(path or dict)), " + _got(value))


def count(name, value, least=0, most=_UINT64_MAX, optional=False):
    """A whole number in [least, most]; an integral float (1e6) is accepted."""
    if value is None and optional:
        return None
    if isinstance(value, (bool, np.bool_)):
        raise TypeError("%s: expected a whole number, %s" % (name, _got(value)))
    if isinstance(value, numbers.Integral):
        number = int(value)
    elif isinstance(value, numbers.Real):
        if not (math.isfinite(value) and float(value).is_integer()):
            raise ValueError("%s: expected a whole number, %s" % (name, _got(value)))
        number = int(value)
    else:
        raise TypeError("%s: expected a whole number, %s" % (name, _got(value)))
    if not least <= number <= most:
        raise ValueError("%s: must lie in [%d, %d], got %d" % (name, least, most, number))
    return number


def seed(value):
    return count("seed", value, 0, _UINT64_MAX)


def threads(value):
    return count("threads", value, 0, _INT_MAX)


def real(name, value, optional=False):
    """A real number (a float, an int or a numpy scalar; not a bool)."""
    if value is None and optional:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError("%s: expected a number, %s" % (name, _got(value)))
    return float(value)


def text(name, value):
    if not isinstance(value, str):
        raise TypeError("%s: expected a str, %s" % (name, _got(value)))
    return value


def flag(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError("%s: expected True or False, %s" % (name, _got(value)))
    return bool(value)


def arm(value, names_only=False):
    """An arm's name or index (the library checks that the scenario has it); names_only: a name."""
    if names_only and not isinstance(value, str):
        raise TypeError("arm: expected an arm's name (str; \"R2'\" for follower R2), " + _got(value))
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (str, numbers.Integral)):
        raise TypeError("arm: expected an arm's name (str) or index (int), " + _got(value))
    if isinstance(value, str):
        return value
    if not -_INT_MAX <= int(value) <= _INT_MAX:
        raise ValueError("arm: the index %d is out of range" % int(value))
    return int(value)


def array(name, value, optional=False):
    """Numbers as a float array (the library checks the shape and names it)."""
    if value is None and optional:
        return None
    if isinstance(value, (str, bytes, dict)):
        raise TypeError("%s: expected numbers (a float or an array of them), %s" % (name, _got(value)))
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("%s: expected numbers (a float or an array of them), %s" % (name, _got(value))) from None
