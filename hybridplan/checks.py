"""Checks of numbers, choices and poses: the one place input values are validated.

Every helper returns the value in its checked form or raises a
:class:`~hybridplan.exceptions.ParameterError` (or, with ``error=``, one of its
subclasses such as :class:`~hybridplan.exceptions.SceneError`) whose message
names the value and says what is allowed.  A number is a number: a string is
never read digit by digit, and a boolean is not 0 or 1.

Examples
--------
>>> from hybridplan.checks import number, numbers, whole
>>> number(0.5, "step", low=0, low_open=True)
0.5
>>> whole(8, "moves", low=1)
8
>>> numbers([1, 2.5], 2, "origin")
[1.0, 2.5]
>>> number("25", "start")
Traceback (most recent call last):
...
hybridplan.exceptions.ParameterError: start must be a finite number, got '25'
"""

from __future__ import annotations

import math
import numbers as _abc
import os

from .exceptions import ParameterError
from .text import excerpt as _excerpt

__all__ = ["is_number", "is_finite", "number", "whole", "numbers", "choice", "point", "number_list", "range_text",
           "as_path", "seed_value"]


def is_number(value) -> bool:
    """True for a real number that is not a bool (ints, floats, numpy scalars)."""
    return isinstance(value, _abc.Real) and not isinstance(value, bool) and not hasattr(value, "__len__")


def is_finite(value) -> bool:
    """True for a real number (not a bool) that is finite as a float: an int of 400 digits is not.

    >>> is_finite(3), is_finite(float("inf")), is_finite(10**400), is_finite(True)
    (True, False, False, False)
    """
    if not is_number(value):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _num_text(v) -> str:
    """A bound as people write it: ``10000000`` for a whole number (not ``1e+07``), else ``%g``."""
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e16 else f"{v:g}"


def range_text(low=None, high=None, low_open=False, high_open=False) -> str:
    """``"> 0"``, ``"in [0, 1]"``, ... : the allowed range in words, for messages and specs."""
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{_num_text(low)}, {_num_text(high)}{')' if high_open else ']'}"
    if low is not None:
        return f"{'>' if low_open else '>='} {_num_text(low)}"
    if high is not None:
        return f"{'<' if high_open else '<='} {_num_text(high)}"
    return ""


def _fail(error, what, want, value):
    raise error(f"{what} must be {want}, got {_excerpt(value)}")


def number(value, what: str, *, low=None, high=None, low_open=False, high_open=False, unit: str = "",
           error=ParameterError) -> float:
    """``value`` as a finite float in the range, or ``error`` naming ``what``."""
    rng = range_text(low, high, low_open, high_open)
    want = "a finite number" + (f"{unit}" if unit else "") + (f" {rng}" if rng else "")
    if not is_finite(value):
        _fail(error, what, want, value)
    v = float(value)
    if (low is not None and (v < low or (low_open and v == low))) \
            or (high is not None and (v > high or (high_open and v == high))):
        _fail(error, what, want, value)
    return v


def whole(value, what: str, *, low=None, high=None, error=ParameterError) -> int:
    """``value`` as an int (``3`` or ``3.0``, never ``3.5`` or ``True``) in ``[low, high]``."""
    rng = range_text(low, high)
    want = "a whole number" + (f" {rng}" if rng else "")
    # an int is whole however large (a float cannot hold every int past 2**53, so compare only floats)
    if not (isinstance(value, _abc.Integral) and not isinstance(value, bool)) and \
            (not is_finite(value) or float(value) != int(value)):
        _fail(error, what, want, value)
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        _fail(error, what, want, value)
    return v


def numbers(value, n: int, what: str, *, at_least: int | None = None, error=ParameterError) -> list[float]:
    """A list or tuple of ``n`` (or ``at_least`` to ``n``) finite numbers, as floats."""
    want = f"{n}" if at_least is None else f"{at_least} to {n}"
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__len__") or not hasattr(value, "__iter__"):
        _fail(error, what, f"a list of {want} finite numbers", value)
    vals = list(value)
    ok = len(vals) == n if at_least is None else at_least <= len(vals) <= n
    if not ok or not all(is_finite(v) for v in vals):
        _fail(error, what, f"{want} finite numbers", value)
    return [float(v) for v in vals]


def choice(value, allowed, what: str, *, error=ParameterError):
    """``value`` if it is one of ``allowed``."""
    if isinstance(value, bool) or value not in tuple(allowed):
        raise error(f"{what} must be one of {', '.join(map(repr, allowed))}, got {_excerpt(value)}")
    return value


def point(value, what: str, *, heading: bool = True, error=ParameterError) -> tuple:
    """A world pose ``(x, y)`` or, with ``heading``, ``(x, y, heading)`` of finite numbers, as a tuple."""
    return tuple(numbers(value, 3 if heading else 2, what, at_least=2, error=error))


def number_list(values, what: str, check=None) -> list[float]:
    """A non-empty list of numbers, each passed through ``check(value, what)`` (default :func:`number`)."""
    if is_number(values):
        values = [values]
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
        raise ParameterError(f"{what} must be a non-empty list of numbers, got {_excerpt(values)}")
    vals = list(values)
    if not vals:
        raise ParameterError(f"{what} must be a non-empty list of numbers, got {_excerpt(values)}")
    check = check or number
    return [check(v, what) for v in vals]


def as_path(value, what: str = "path", *, error=ParameterError) -> str:
    """A file name as text: ``str``, ``bytes`` (decoded as the operating system does) or ``os.PathLike``;
    anything else, an empty name or one with a NUL byte is ``error``.

    >>> as_path(b"scene.yaml")
    'scene.yaml'
    >>> as_path(3, "scene")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: scene must be a file name (text, bytes or a path), got 3
    """
    try:
        text = os.fsdecode(os.fspath(value))
    except TypeError:
        raise error(f"{what} must be a file name (text, bytes or a path), got {_excerpt(value)}") from None
    if not text or "\0" in text:
        raise error(f"{what} must be a file name without NUL bytes, got {_excerpt(text)}")
    return text


def seed_value(seed, what: str = "seed"):
    """A seed for :func:`numpy.random.default_rng`: ``None``, a whole number >= 0, or a non-empty list of them.

    >>> seed_value([3, 1])
    [3, 1]
    >>> seed_value(-1)
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: seed must be a whole number >= 0 or a list of them, got -1
    """
    if seed is None:
        return None
    items = list(seed) if isinstance(seed, (list, tuple)) else [seed]
    try:
        out = [whole(v, what, low=0) for v in items]
    except ParameterError:
        out = []
    if not out:
        raise ParameterError(f"{what} must be a whole number >= 0 or a list of them, got {_excerpt(seed)}")
    return out if isinstance(seed, (list, tuple)) else out[0]

