"""Unit conversion (the paper's Section 3.6 scope utilities): exact to the units' definitions.

::

    rda.units.convert(3.0, "knot", "m/s")          # 1.5433333333333332 (= 3 * 1852 / 3600)
    rda.units.convert(90, "deg", "rad")            # pi / 2
    rda.units.convert(1200, "rpm", "rad/s")        # 40 pi
    rda.units.convert(10, "m", "bar", rho=1025)    # depth -> gauge pressure, p = rho g h
    rda.units.convert(50, "kgf", "N")              # 490.3325

Every unit is a rational multiple of an SI unit times a power of pi, so a
conversion is one exact rational factor (:class:`fractions.Fraction`) and at
most one multiplication by pi: a scalar is converted with a single rounding
(the correctly rounded result of the exact rational product, times pi when
angles are involved); arrays are multiplied by the factor rounded once.

Definitions: knot = 1852/3600 m/s (international nautical mile 1852 m), ft =
0.3048 m, in = 0.0254 m, lb = 0.45359237 kg, standard gravity g0 =
9.80665 m/s^2 (kgf = g0 N, lbf = 0.45359237 g0 N), bar = 1e5 Pa, atm =
101325 Pa, psi = lbf/in^2, deg = pi/180 rad, rev = 2 pi rad, rpm = rev/min,
Hz = rev/s (a rotation rate: 1 Hz = 2 pi rad/s), hp (mechanical) = 550 ft lbf/s.

Depth and pressure: a length converts to a pressure (and back) as the
hydrostatic *gauge* pressure of a water column, ``p = rho g h``, with the
water density ``rho`` [kg/m^3] (default 1025, sea water, RDA's default) and
``g`` [m/s^2] (default g0); add 1 atm for the absolute pressure.
"""

import math
from fractions import Fraction

import numpy as np

from rda_core.errors import ConfigurationError

#: standard gravity [m/s^2] (exact by definition, CGPM 1901)
G0 = Fraction("9.80665")
_FT, _IN, _LB = Fraction("0.3048"), Fraction("0.0254"), Fraction("0.45359237")
_LBF = _LB * G0

# dimension exponents (length, mass, time, angle)
_DIM_NAMES = {(1, 0, 0, 0): "length", (1, 0, -1, 0): "speed", (1, 0, -2, 0): "acceleration",
              (0, 0, 0, 1): "angle", (0, 0, -1, 1): "angular speed", (0, 0, 1, 0): "time",
              (-1, 1, -2, 0): "pressure", (1, 1, -2, 0): "force", (2, 1, -2, 0): "moment or energy",
              (2, 1, -3, 0): "power", (0, 1, 0, 0): "mass", (-3, 1, 0, 0): "density"}

_L, _S, _A, _T, _P, _F, _E, _W, _M, _RHO, _ACC = ((1, 0, 0, 0), (1, 0, -1, 0), (0, 0, 0, 1), (0, 0, 1, 0),
                                                   (-1, 1, -2, 0), (1, 1, -2, 0), (2, 1, -2, 0), (2, 1, -3, 0),
                                                   (0, 1, 0, 0), (-3, 1, 0, 0), (1, 0, -2, 0))
_AV = (0, 0, -1, 1)

#: unit -> (dimension, rational factor to SI, power of pi)
UNITS = {
    # length
    "m": (_L, Fraction(1), 0), "km": (_L, Fraction(1000), 0), "cm": (_L, Fraction(1, 100), 0),
    "mm": (_L, Fraction(1, 1000), 0), "ft": (_L, _FT, 0), "in": (_L, _IN, 0), "yd": (_L, 3 * _FT, 0),
    "fathom": (_L, 6 * _FT, 0), "nmi": (_L, Fraction(1852), 0),
    # speed
    "m/s": (_S, Fraction(1), 0), "km/h": (_S, Fraction(1000, 3600), 0), "knot": (_S, Fraction(1852, 3600), 0),
    "ft/s": (_S, _FT, 0), "mph": (_S, 1760 * 3 * _FT / 3600, 0), "cm/s": (_S, Fraction(1, 100), 0),
    # acceleration
    "m/s^2": (_ACC, Fraction(1), 0), "g0": (_ACC, G0, 0),
    # angle
    "rad": (_A, Fraction(1), 0), "deg": (_A, Fraction(1, 180), 1), "rev": (_A, Fraction(2), 1),
    # angular speed
    "rad/s": (_AV, Fraction(1), 0), "deg/s": (_AV, Fraction(1, 180), 1), "rpm": (_AV, Fraction(2, 60), 1),
    "Hz": (_AV, Fraction(2), 1), "rps": (_AV, Fraction(2), 1),
    # time
    "s": (_T, Fraction(1), 0), "min": (_T, Fraction(60), 0), "h": (_T, Fraction(3600), 0),
    # pressure
    "Pa": (_P, Fraction(1), 0), "kPa": (_P, Fraction(1000), 0), "MPa": (_P, Fraction(10 ** 6), 0),
    "bar": (_P, Fraction(10 ** 5), 0), "mbar": (_P, Fraction(100), 0), "dbar": (_P, Fraction(10 ** 4), 0),
    "atm": (_P, Fraction(101325), 0), "psi": (_P, _LBF / (_IN * _IN), 0),
    # force
    "N": (_F, Fraction(1), 0), "kN": (_F, Fraction(1000), 0), "kgf": (_F, G0, 0), "lbf": (_F, _LBF, 0),
    # moment / energy
    "N m": (_E, Fraction(1), 0), "kN m": (_E, Fraction(1000), 0), "J": (_E, Fraction(1), 0),
    "kJ": (_E, Fraction(1000), 0), "Wh": (_E, Fraction(3600), 0), "kWh": (_E, Fraction(3600000), 0),
    # power
    "W": (_W, Fraction(1), 0), "kW": (_W, Fraction(1000), 0), "hp": (_W, 550 * _FT * _LBF, 0),
    # mass, density
    "kg": (_M, Fraction(1), 0), "g": (_M, Fraction(1, 1000), 0), "t": (_M, Fraction(1000), 0),
    "lb": (_M, _LB, 0), "kg/m^3": (_RHO, Fraction(1), 0),
}
#: other spellings
ALIASES = {"kn": "knot", "kt": "knot", "kts": "knot", "knots": "knot", "degree": "deg", "degrees": "deg",
           "°": "deg", "radian": "rad", "radians": "rad", "meter": "m", "metre": "m", "feet": "ft", "foot": "ft",
           "rev/min": "rpm", "r/min": "rpm", "rev/s": "rps", "hz": "Hz", "Nm": "N m", "N*m": "N m",
           "kNm": "kN m", "m s^-1": "m/s", "kph": "km/h", "sec": "s", "msw": "m"}


def _lookup(unit):
    if not isinstance(unit, str):
        raise ConfigurationError(f"a unit must be a string, got {type(unit).__name__} {unit!r}")
    key = unit.strip()
    key = ALIASES.get(key, key)
    if key not in UNITS:
        raise ConfigurationError(f"unknown unit {unit!r}; known units: {', '.join(UNITS)}")
    return key, UNITS[key]


def dimension(unit):
    """The quantity a unit measures (``"speed"``, ``"pressure"``, ...)."""
    return _DIM_NAMES[_lookup(unit)[1][0]]


def known():
    """The known units and their quantities ``{unit: quantity}``."""
    return {u: _DIM_NAMES[d] for u, (d, _, _) in UNITS.items()}


def _number(name, value, default):
    v = default if value is None else value
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ConfigurationError(f"{name} must be finite and > 0, got {v}")
    return Fraction(v)


def factor(from_unit, to_unit, rho=None, g=None):
    """``(rational, pi_power)``: ``value_to = value_from * rational * pi**pi_power`` (see :func:`convert`)."""
    a, (da, fa, pa) = _lookup(from_unit)
    b, (db, fb, pb) = _lookup(to_unit)
    ratio = fa / fb
    if da != db:
        pair = {da, db}
        if pair != {_L, _P}:
            raise ConfigurationError(f"cannot convert {from_unit!r} ({_DIM_NAMES[da]}) to {to_unit!r} "
                                     f"({_DIM_NAMES[db]}): incompatible units")
        rg = _number("rho", rho, 1025.0) * (G0 if g is None else _number("g", g, None))
        ratio = ratio * rg if da == _L else ratio / rg          # p = rho g h
    elif rho is not None or g is not None:
        raise ConfigurationError("rho and g apply only to a depth <-> pressure conversion")
    return ratio, pa - pb


def convert(value, from_unit, to_unit, rho=None, g=None):
    """Convert a value (scalar or array) between units, exactly to their definitions.

    Parameters
    ----------
    value : float or array_like
    from_unit, to_unit : str
        Unit names of :data:`UNITS` (or :data:`ALIASES`), e.g. ``"knot"``, ``"m/s"``.
    rho, g : float, optional
        Water density [kg/m^3] (default 1025) and gravity [m/s^2] (default
        9.80665) of a depth <-> pressure conversion (``p = rho g h``, gauge).

    Raises
    ------
    ConfigurationError
        An unknown unit or incompatible units (both named).
    """
    ratio, k = factor(from_unit, to_unit, rho, g)
    pi_k = math.pi ** abs(k)
    if np.ndim(value) == 0 and not isinstance(value, (bool, np.bool_)):
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ConfigurationError(f"value must be a number, got {value!r}") from None
        if not math.isfinite(v):
            return v * float(ratio)
        out = float(Fraction(v) * ratio)
        return out * pi_k if k > 0 else out / pi_k if k < 0 else out
    arr = np.asarray(value, dtype=float)
    return arr * (float(ratio) * pi_k) if k >= 0 else arr * float(ratio) / pi_k


__all__ = ["convert", "factor", "dimension", "known", "UNITS", "ALIASES", "G0"]
