"""Strict input checks shared by the parameter calculator (one message style).

Every check raises :class:`~rda_core.errors.DesignError` naming the field (and
the component, when there is one) and the reason.  Strings and booleans are
never numbers: ``"1.5"`` and ``True`` are refused, not converted.  Physical
values beyond the bounds below are magnitudes no vehicle has; the bound and
its reason are in the message.
"""

import math

import numpy as np

from rda_core.errors import DesignError
from rda_core.vehicles.schema import is_real  # noqa: F401 - re-exported

#: Largest length or coordinate [m]: no vehicle is a kilometre long.
MAX_LENGTH = 1e3
#: Largest mass [kg]: twice the heaviest submarine ever built (4.8e7 kg).
MAX_MASS = 1e8
#: Largest density [kg/m^3]: osmium, the densest element, is 22,590 kg/m^3.
MAX_DENSITY = 1e5
#: Largest volume [m^3]: 1e8 kg of vehicle displaces 1e5 m^3.
MAX_VOLUME = 1e6
#: Largest moment or product of inertia [kg m^2].
MAX_INERTIA = 1e15
#: Largest drag coefficient [-]: bluff bodies have 0.1 to 2.
MAX_DRAG_COEFFICIENT = 100.0
#: Longest component or design name [characters].
MAX_NAME_LENGTH = 200
#: Most components in one design (a detailed ROV has a few dozen).
MAX_COMPONENTS = 1000


def number(field, value, component=None, *, positive=False, nonnegative=False, high=None, low=None,
           unit="", reason=""):
    """A finite real number within bounds, as float.

    Parameters
    ----------
    field : str
        Name of the input (for the message).
    value : object
    component : str or None
        Name of the component the field belongs to.
    positive, nonnegative : bool
        Sign rule: > 0 or >= 0.
    high : float or None
        Largest magnitude ``|value|``.
    low : float or None
        Smallest value.
    unit, reason : str
        Unit of the bound and why it holds (for the message).

    Returns
    -------
    float
    """
    if not is_real(value):
        text = repr(value)
        raise DesignError(field, f"must be a number{f' [{unit}]' if unit else ''}, got {type(value).__name__} "
                                 f"{text if len(text) <= 40 else text[:37] + '...'} (strings and true/false "
                                 "are not numbers)", component)
    v = float(value)
    if not math.isfinite(v):
        raise DesignError(field, f"must be finite, got {v}", component)
    if positive and v <= 0:
        raise DesignError(field, f"must be > 0, got {v:g}", component)
    if nonnegative and v < 0:
        raise DesignError(field, f"must be >= 0, got {v:g}", component)
    if high is not None and abs(v) > high:
        raise DesignError(field, f"{v:g} {unit} is a magnitude no vehicle has: |value| must be <= {high:g} {unit}"
                                 f"{f' ({reason})' if reason else ''}", component)
    if low is not None and v < low:
        raise DesignError(field, f"must be >= {low:g} {unit}{f' ({reason})' if reason else ''}, got {v:g}",
                          component)
    return v


def numbers(field, value, n, component=None, *, what="numbers", **bounds):
    """``n`` numbers (a list, tuple or 1-D array) checked with :func:`number`, as a tuple of float."""
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise DesignError(field, f"must be {n} {what}, got an array of shape {value.shape}", component)
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise DesignError(field, f"must be {n} {what}, got {type(value).__name__} {value!r}", component)
    if len(value) != n:
        raise DesignError(field, f"must be {n} {what}, got {len(value)}", component)
    out = []
    for i, v in enumerate(value):
        try:
            out.append(number(field, v, component, **bounds))
        except DesignError as exc:
            raise DesignError(field, f"element {i}: {exc.reason}", component) from None
    return tuple(out)


def flag(field, value, component=None):
    """A bool (``True``/``False`` only; 0, 1 and strings are refused)."""
    if not isinstance(value, (bool, np.bool_)):
        raise DesignError(field, f"must be true or false, got {type(value).__name__} {value!r}", component)
    return bool(value)


def name(field, value, component=None):
    """A non-empty one-line name of at most :data:`MAX_NAME_LENGTH` characters."""
    if not isinstance(value, str) or not value.strip():
        raise DesignError(field, f"must be a non-empty string, got {value!r}", component)
    if len(value) > MAX_NAME_LENGTH:
        raise DesignError(field, f"at most {MAX_NAME_LENGTH} characters, got {len(value)}", component)
    if any(not c.isprintable() for c in value):
        raise DesignError(field, f"must be one line of printable characters, got {value!r}", component)
    return value


def choice(field, value, options, component=None):
    """One of ``options`` (compared as strings only)."""
    if not isinstance(value, str) or value not in options:
        raise DesignError(field, f"must be one of {', '.join(repr(o) for o in options)}, got {value!r}", component)
    return value


LENGTH = dict(high=MAX_LENGTH, unit="m", reason="no vehicle is a kilometre long")
