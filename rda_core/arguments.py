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
    raw = np.asarray(value)
    if raw.dtype.kind not in "iuf":
        raise ConfigurationError(f"{name} must hold numbers, got {raw.dtype.kind == 'b' and 'booleans' or 'values'} "
                                 f"{np.asarray(value, dtype=object).ravel()[:6].tolist()!r:.60}")
    arr = raw.astype(float)
    if shape is not None and arr.shape != shape:
        raise ConfigurationError(f"{name} needs shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigurationError(f"{name} must be finite, got {arr.ravel().tolist()!r:.80}")
    if bound is not None and arr.size and np.abs(arr).max() > bound:
        raise ConfigurationError(f"{name}: {np.abs(arr).max():g}{' ' + unit if unit else ''} is beyond "
                                 f"{bound:g}{' ' + unit if unit else ''}, a magnitude no vehicle has")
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


__all__ = ["is_real", "real", "count", "array", "callback"]
