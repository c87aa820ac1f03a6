"""Strict checks of the arguments of simulate, linearize and the analysis functions.

Each check raises :class:`~rda_core.errors.ConfigurationError` naming the
argument and the reason.  Strings and booleans are never numbers (``"1e-3"``
and ``True`` are refused, not converted), NaN is never a value, and sizes that
cannot finish are refused up front.
"""

import math
from numbers import Real

import numpy as np

from rda_core.errors import ConfigurationError


def is_real(value):
    """True for a real number (int, float, numpy scalar); False for bool, str and everything else."""
    return isinstance(value, Real) and not isinstance(value, (bool, np.bool_))


def _as_array(name, value):
    """np.asarray, with ragged or unconvertible input refused by name."""
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ConfigurationError(f"{name} must be an array of numbers of one shape, got {type(value).__name__} "
                                 f"({exc})") from None


def _holds_bool(value):
    """True when a (nested) list or tuple holds a bool (numpy turns [1.0, True] into [1.0, 1.0])."""
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "b"
    if isinstance(value, (list, tuple)):
        return any(_holds_bool(v) for v in value)
    return False


def real(name, value, *, low=None, high=None, low_open=False, allow_inf=False, unit=""):
    """A real number within ``[low, high]`` (``(low, high]`` with ``low_open``), as float."""
    u = f" {unit}" if unit else ""
    if not is_real(value):
        raise ConfigurationError(f"{name} must be a number{f' [{unit}]' if unit else ''}, got "
                                 f"{type(value).__name__} {value!r:.40} (strings and booleans are not numbers)")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ConfigurationError(f"{name} must be finite, got {v}")
    if low is not None and (v <= low if low_open else v < low):
        raise ConfigurationError(f"{name} must be {'>' if low_open else '>='} {low:g}{u}, got {v:g}{u}")
    if high is not None and v > high:
        raise ConfigurationError(f"{name} must be <= {high:g}{u}, got {v:g}{u}")
    return v


def count(name, value, low, high):
    """An integer (not a bool, not a float) within ``[low, high]``."""
    if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
        raise ConfigurationError(f"{name} must be an integer, got {type(value).__name__} {value!r:.40}")
    if not low <= value <= high:
        raise ConfigurationError(f"{name} must be between {low} and {high}, got {value}")
    return int(value)


def array(name, value, shape=None, bound=None, unit=""):
    """A float array of real numbers (no strings, no booleans, finite, ``|x| <= bound``)."""
    raw = _as_array(name, value)
    booleans = _holds_bool(value)
    if raw.dtype.kind not in "iuf" or booleans:
        raise ConfigurationError(f"{name} must hold numbers, got {'booleans' if booleans else 'values'} "
                                 f"{np.asarray(value, dtype=object).ravel()[:6].tolist()!r:.60} "
                                 "(strings and booleans are not numbers)")
    arr = raw.astype(float)
    if shape is not None and arr.shape != shape:
        raise ConfigurationError(f"{name} needs shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigurationError(f"{name} must be finite, got {arr.ravel().tolist()!r:.80}")
    if bound is not None and arr.size and np.abs(arr).max() > bound:
        raise ConfigurationError(f"{name}: {np.abs(arr).max():g}{' ' + unit if unit else ''} is beyond "
                                 f"{bound:g}{' ' + unit if unit else ''}, a magnitude no vehicle has")
    return arr


def vector(name, value, max_size, bound=None, unit="", what="values"):
    """A 1-D array of 1 to ``max_size`` real numbers (checked as :func:`array`)."""
    arr = array(name, value, bound=bound, unit=unit)
    if arr.ndim != 1 or not 1 <= arr.size <= max_size:
        raise ConfigurationError(f"{name} must be a 1-D list of 1 to {max_size:,} {what}"
                                 f"{f' [{unit}]' if unit else ''}, got shape {arr.shape}")
    return arr


def callback(name, value, attribute=None):
    """None, a callable, or (with ``attribute``) an object with that method (e.g. a ``threading.Event``)."""
    if value is None:
        return None
    ok = callable(getattr(value, attribute, None)) if attribute else callable(value)
    if not ok:
        what = f"an object with {attribute}()" if attribute else "a callable"
        raise ConfigurationError(f"{name} must be None or {what}, got {type(value).__name__}")
    return value


#: Most points a frequency grid may hold: every analysis solves one complex linear system per
#: frequency (and several measures do so in turn), so 100,000 points already take seconds and
#: 1e7 would take minutes.
MAX_FREQUENCIES = 100_000


def frequencies(name, value, max_points=MAX_FREQUENCIES, unit="rad/s"):
    """A frequency grid: a 1-D array of 1 .. ``max_points`` finite, non-negative, strictly increasing
    numbers (no strings, no booleans), as float.

    ``0`` is a valid frequency (the analyses then report an integrator's infinite gain by name).
    """
    raw = _as_array(name, value)
    if raw.ndim != 1:
        raise ConfigurationError(f"{name} must be a 1-D sequence of frequencies [{unit}], got "
                                 f"{'a single number' if raw.ndim == 0 else f'an array of shape {raw.shape}'}; "
                                 f"pass e.g. [0.1, 1.0, 10.0] or numpy.logspace(-2, 2, 200)")
    if raw.size == 0:
        raise ConfigurationError(f"{name} is empty: give at least one frequency [{unit}], or omit it for "
                                 "the default grid around the model's modes")
    if raw.size > max_points:
        raise ConfigurationError(f"{name} has {raw.size:,} frequencies; at most {max_points:,} are evaluated "
                                 f"(each costs a complex linear solve): use a coarser grid, e.g. "
                                 f"numpy.logspace(..., {min(max_points, 1000)})")
    arr = array(name, value, unit=unit)
    if np.any(arr < 0):
        bad = arr[arr < 0][0]
        raise ConfigurationError(f"{name} must hold frequencies >= 0 {unit}, got {bad:g}; a negative frequency "
                                 "gives the complex conjugate response: use |omega|")
    if arr.size > 1 and np.any(np.diff(arr) <= 0):
        k = int(np.nonzero(np.diff(arr) <= 0)[0][0])
        raise ConfigurationError(f"{name} must be strictly increasing, but {name}[{k + 1}] = {arr[k + 1]:g} "
                                 f"follows {arr[k]:g}: sort it and remove repeated points (numpy.unique)")
    return arr


def tolerance(name, value, relative=True, unit=""):
    """A tolerance: a finite number ``>= 0`` (``< 1`` when ``relative``), as float."""
    if relative:
        v = real(name, value, low=0.0)
        if v >= 1.0:
            raise ConfigurationError(f"{name} is a relative tolerance and must be below 1, got {v:g}; "
                                     "typical values are 1e-12 .. 1e-3")
        return v
    return real(name, value, low=0.0, unit=unit)


def names(name, value, allowed, what="names", allow_empty=False):
    """A sequence of distinct strings, each one of ``allowed``, as a tuple."""
    if isinstance(value, str) or not isinstance(value, (list, tuple, np.ndarray)):
        raise ConfigurationError(f"{name} must be a list of {what}, e.g. [{', '.join(map(repr, list(allowed)[:2]))}]"
                                 f", got {type(value).__name__} {value!r:.40}")
    items = list(value.tolist() if isinstance(value, np.ndarray) else value)
    wrong = [v for v in items if not isinstance(v, str)]
    if wrong:
        raise ConfigurationError(f"{name} must hold strings ({what}), got {wrong[0]!r:.40}")
    if not items and not allow_empty:
        raise ConfigurationError(f"{name} is empty: give at least one of {tuple(allowed)}")
    unknown = [v for v in items if v not in allowed]
    if unknown:
        raise ConfigurationError(f"{name} {unknown} are not {what} of the model ({', '.join(allowed)})")
    if len(set(items)) != len(items):
        twice = sorted({v for v in items if items.count(v) > 1})
        raise ConfigurationError(f"{name} names {twice} more than once")
    return tuple(items)


__all__ = ["is_real", "real", "count", "array", "vector", "callback", "frequencies", "tolerance", "names",
           "MAX_FREQUENCIES"]
