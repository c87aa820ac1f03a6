"""Describing functions of the analyser's input nonlinearities (saturation, dead zone).

For a memoryless nonlinearity ``n`` driven by ``u0 + A sin(theta)``, the
describing function is the complex gain of the fundamental::

    N(A) = 1 / (pi A) int_0^{2 pi} n(u0 + A sin theta) (sin theta + j cos theta) d theta

(real for an odd nonlinearity).  A linear plant behind it then measures
``N(A) G(j omega)`` with the ideal input, and ``G(j omega)`` with the measured
input (its own fundamental).  Closed forms for the symmetric cases (u0 = 0):

* saturation at +-L: ``N = 1`` for ``A <= L``, else
  ``(2/pi) (asin(L/A) + (L/A) sqrt(1 - (L/A)^2))``;
* dead zone of half-width d (``u - d sign(u)`` beyond d): ``N = 0`` for
  ``A <= d``, else ``1 - (2/pi) (asin(d/A) + (d/A) sqrt(1 - (d/A)^2))``.
"""

import math

import numpy as np

from rda_core import arguments as Arg

#: samples per period of the numerical describing function (the rule is exact for
#: harmonics below this; the kinks of clipping leave errors ~ 1 / n^2)
_N_THETA = 1 << 16


def nonlinearity(v, lo=-math.inf, hi=math.inf, dead=0.0):
    """Dead zone of half-width ``dead`` (``v - dead sign(v)`` beyond it), then clipping to ``[lo, hi]`` (arrays)."""
    v = np.asarray(v, dtype=float)
    if dead > 0:
        v = np.where(v > dead, v - dead, np.where(v < -dead, v + dead, 0.0))
    return np.clip(v, lo, hi)


def nonlinearity_scalar(v, lo, hi, dead):
    """:func:`nonlinearity` of one float."""
    if dead > 0.0:
        v = v - dead if v > dead else v + dead if v < -dead else 0.0
    return lo if v < lo else hi if v > hi else v


def saturation_df(amplitude, limit):
    """Describing function of a symmetric saturation at +-limit for a sine of this amplitude."""
    A = Arg.real("amplitude", amplitude, low=0.0, low_open=True)
    L = Arg.real("limit", limit, low=0.0, low_open=True)
    if A <= L:
        return 1.0
    r = L / A
    return 2.0 / math.pi * (math.asin(r) + r * math.sqrt(1.0 - r * r))


def deadzone_df(amplitude, width):
    """Describing function of a dead zone of half-width ``width`` (slope 1 beyond it)."""
    A = Arg.real("amplitude", amplitude, low=0.0, low_open=True)
    d = Arg.real("width", width, low=0.0)
    if A <= d:
        return 0.0
    r = d / A
    return 1.0 - 2.0 / math.pi * (math.asin(r) + r * math.sqrt(1.0 - r * r))


def describing_function_numeric(u0, amplitude, lo=-math.inf, hi=math.inf, dead=0.0):
    """N(A) of the dead zone + saturation driven by ``u0 + A sin`` (biased or not), by quadrature.

    Returns a complex number (its imaginary part is zero for these memoryless
    nonlinearities up to round-off); 1 without nonlinearity.
    """
    if dead == 0 and math.isinf(lo) and math.isinf(hi):
        return 1.0 + 0j
    theta = (np.arange(_N_THETA) + 0.5) * (2 * math.pi / _N_THETA)
    y = nonlinearity(u0 + amplitude * np.sin(theta), lo, hi, dead)
    a = 2.0 / (amplitude * _N_THETA) * float(y @ np.sin(theta))
    b = 2.0 / (amplitude * _N_THETA) * float(y @ np.cos(theta))
    return complex(a, b if abs(b) > 1e-12 else 0.0)


__all__ = ["nonlinearity", "saturation_df", "deadzone_df", "describing_function_numeric"]
