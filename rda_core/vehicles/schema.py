"""The TOML vehicle-file format (schema version 1) and its validation.

A file is parsed with :mod:`tomllib` into a plain dict, checked key by key
here, and turned into a :class:`VehicleParameters`.  Every error is a
:class:`~rda_core.errors.VehicleFileError` naming the dotted key and the
reason.  Conventions (SNAME 1950; Fossen 2021): SI units fixed per key, SNAME signs
for hydrodynamic derivatives (negative for a stable, damped vehicle),
products of inertia as the integrals ``I_xy = int(x y dm)`` (the tensor holds
``-I_xy`` off the diagonal).

The keys, their units and meaning are listed in :data:`SCHEMA` (used for
validation and for the README's table) and annotated in
``examples/vehicle-annotated.toml``.
"""

import math
from dataclasses import dataclass

import numpy as np

from rda_core.arguments import is_real
from rda_core.errors import VehicleFileError
from rda_core.names import DOF_NAMES
from rda_core.thrusters.vehicle_file import KEYS as _THRUSTER_MODEL_KEYS
from rda_core.thrusters.vehicle_file import validate as _thruster_models

SCHEMA_VERSION = 1
ADDED_MASS_KEYS = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")
LINEAR_DAMPING_KEYS = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")
QUADRATIC_DAMPING_KEYS = ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr")

_LIN_UNITS = ("N s/m",) * 3 + ("N m s/rad",) * 3
_QUAD_UNITS = ("N s^2/m^2",) * 3 + ("N m s^2/rad^2",) * 3
_AM_UNITS = ("kg",) * 3 + ("kg m^2/rad",) * 3

# ----------------------------------------------------------------------------- limits
#: Largest vehicle file [bytes] :func:`rda_core.vehicles.load` reads (1 MiB; the
#: built-in files are under 5 kB, a designer file with a hundred components under 50 kB).
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of tables and arrays (the top-level table counts as 1;
#: ``thrusters.T`` reaches 4, a designer component's ``size`` 5).
MAX_DEPTH = 10
#: Most keys plus array elements in one file (a 64-thruster vehicle has about 1,000).
MAX_ENTRIES = 100_000
#: Most thrusters: the largest work-class ROVs carry a dozen, BlueROV2 Heavy 8;
#: 64 keeps allocation, linearisation and the per-thruster plots and CSV columns usable.
MAX_THRUSTERS = 64
#: Longest vehicle name and thruster name [characters].
MAX_NAME_LENGTH = 200
MAX_THRUSTER_NAME_LENGTH = 64
#: Most coefficients of ``thrust_curve``, ``dynamics_num`` and ``dynamics_den``.
MAX_POLYNOMIAL_COEFFICIENTS = 16
#: Largest condition number of the mass matrix M = M_RB + M_A (inverted at every step).
MAX_MASS_CONDITION = 1e12


@dataclass(frozen=True)
class Bound:
    """Magnitude bound of a physical value: magnitudes no vehicle has are refused.

    Parameters
    ----------
    high : float
        Largest magnitude ``|value|`` [the key's SI unit].
    low : float
        Smallest value of a positive quantity (0: only the key's sign rule).
    unit : str
    reason : str
        Why no vehicle lies outside (shown in the error message).
    """

    high: float
    low: float = 0.0
    unit: str = ""
    reason: str = ""

    def text(self):
        """The bound as shown in the README table, e.g. ``"1e-03 .. 1e+08"``."""
        return f"{self.low:g} .. {self.high:g}" if self.low else f"|x| <= {self.high:g}"


_LENGTH = Bound(1e3, unit="m", reason="no vehicle is a kilometre long")
_INERTIA = Bound(1e15, unit="kg m^2", reason="a 200 m, 1e8 kg vessel has moments below 1e13 kg m^2")
_DERIV = Bound(1e15, unit="SI", reason="a 200 m vessel's derivatives, which scale like rho L^5, stay below 1e15")
_WEIGHT = Bound(1e10, unit="N", reason="the weight of 1e8 kg is 1e9 N")
_THRUST = Bound(1e8, unit="N", reason="the largest ship propellers deliver about 4e6 N")

#: (table, key) -> Bound.  Keys not listed are not physical magnitudes.
BOUNDS = {
    ("environment", "rho"): Bound(2000.0, 500.0, "kg/m^3", "water is 998-1,030 kg/m^3, dense brines 1,300"),
    ("environment", "g"): Bound(30.0, 0.1, "m/s^2", "from Enceladus (0.11 m/s^2) to Jupiter (24.8 m/s^2)"),
    ("rigid_body", "mass"): Bound(1e8, 1e-3, "kg",
                                  "from one gram to twice the heaviest submarine ever built (4.8e7 kg)"),
    ("rigid_body", "r_G"): _LENGTH,
    **{("rigid_body", k): _INERTIA for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")},
    ("hydrostatics", "W"): _WEIGHT,
    ("hydrostatics", "B"): _WEIGHT,
    ("hydrostatics", "volume"): Bound(1e6, unit="m^3", reason="1e8 kg of vehicle displaces 1e5 m^3"),
    ("hydrostatics", "r_B"): _LENGTH,
    **{("added_mass", k): _DERIV for k in ADDED_MASS_KEYS + ("matrix",)},
    **{("damping", k): _DERIV for k in LINEAR_DAMPING_KEYS + QUADRATIC_DAMPING_KEYS + ("linear_matrix",)},
    ("thrusters", "T"): Bound(1e3, unit="-, m", reason="rows X Y Z are unit directions, rows K M N moment "
                                                      "arms of a vehicle under 1 km"),
    ("thrusters", "position"): _LENGTH,
    ("thrusters", "direction"): Bound(1e6, unit="-", reason="a direction is normalised on load; "
                                                            "write it with components near 1"),
    ("thrusters", "max_force"): _THRUST,
    ("thrusters", "min_force"): _THRUST,
    ("thrusters", "time_constant"): Bound(1e4, 1e-4, "s", "a lag under 0.1 ms is no thruster's "
                                                          "(drop the thrusters' dynamics with actuators=None)"),
    ("thrusters", "gain"): Bound(1e6, 1e-6, "-", "a static gain beyond 1e+-6 is a unit mistake"),
    ("thrusters", "thrust_curve"): _THRUST,
    ("thrusters", "command_limits"): Bound(1e6, unit="-", reason="commands are normalised, rpm or volts"),
    ("thrusters", "dynamics_num"): Bound(1e12, unit="-", reason="coefficients of a thruster's G(s)"),
    ("thrusters", "dynamics_den"): Bound(1e12, unit="-", reason="coefficients of a thruster's G(s)"),
}
#: Fastest pole of a thruster's G(s) [rad/s].
MAX_POLE = 1e6

#: table -> key -> (unit, meaning).  ``None`` as table means the top level.
SCHEMA = {
    None: {
        "schema_version": ("-", "format version, must be 1"),
        "name": ("-", "display name of the vehicle"),
        "description": ("-", "one paragraph shown in the app (optional)"),
    },
    "provenance": {"*": ("-", "free-form strings: source, table, equation, notes")},
    "design": {"*": ("-", "free-form: the parameter calculator's inputs")},
    "environment": {
        "rho": ("kg/m^3", "water density (default 1025)"),
        "g": ("m/s^2", "gravitational acceleration (default 9.81)"),
    },
    "rigid_body": {
        "mass": ("kg", "dry mass m > 0"),
        "r_G": ("m", "centre of gravity in the body frame [x, y, z] (default 0)"),
        "Ixx": ("kg m^2", "moment of inertia about x"),
        "Iyy": ("kg m^2", "moment of inertia about y"),
        "Izz": ("kg m^2", "moment of inertia about z"),
        "Ixy": ("kg m^2", "product of inertia int(x y dm) (default 0)"),
        "Ixz": ("kg m^2", "product of inertia int(x z dm) (default 0)"),
        "Iyz": ("kg m^2", "product of inertia int(y z dm) (default 0)"),
        "inertia_about": ("-", '"CG" (default) or "origin": point the inertias are taken about'),
    },
    "hydrostatics": {
        "W": ("N", "weight (default mass * g)"),
        "B": ("N", "buoyancy; give B or volume"),
        "volume": ("m^3", "displaced volume; B = rho g volume"),
        "r_B": ("m", "centre of buoyancy in the body frame (default 0)"),
    },
    "added_mass": {
        **{k: (u, f"added-mass derivative {k} (SNAME sign, <= 0)")
           for k, u in zip(ADDED_MASS_KEYS, _AM_UNITS)},
        "matrix": ("SI", "full 6x6 matrix of derivatives instead of the diagonal keys; M_A = -matrix"),
    },
    "damping": {
        **{k: (u, f"linear damping derivative {k} (<= 0)")
           for k, u in zip(LINEAR_DAMPING_KEYS, _LIN_UNITS)},
        **{k: (u, f"quadratic damping derivative {k[0]}_{k[2]}|{k[2]}| (<= 0)")
           for k, u in zip(QUADRATIC_DAMPING_KEYS, _QUAD_UNITS)},
        "linear_matrix": ("SI", "full 6x6 linear damping derivatives instead of the diagonal keys"),
    },
    "thrusters": {
        "names": ("-", "one name per thruster (default T1..Tn)"),
        "T": ("-, m", "6 x n configuration matrix, tau = T f (rows X Y Z K M N)"),
        "position": ("m", "n x 3 thruster positions (instead of T, with direction)"),
        "direction": ("-", "n x 3 thrust directions (normalised on load)"),
        "max_force": ("N", "largest thrust command, scalar or one per thruster"),
        "min_force": ("N", "most negative thrust command (default -max_force)"),
        "time_constant": ("s", "first-order thruster lag (default 0.02)"),
        "gain": ("-", "static gain command -> force (default 1)"),
        "actuated_dofs": ("-", "body DOFs the thrusters control, e.g. [\"u\", \"v\", \"w\", \"r\"]"),
        # polynomial thrusters (rda_core.thrusters.polynomial), instead of time_constant/gain
        "thrust_curve": ("N", "polynomial F(V) from normalised command V to thrust, coefficients in "
                              "ascending powers [c0, c1, ...]; selects the polynomial thruster block"),
        "command_limits": ("-", "[lower, upper] normalised command, or one pair per thruster "
                                "(with thrust_curve; default [-1, 1])"),
        "dynamics_num": ("-", "numerator of the unity-gain force dynamics G(s), descending powers of s "
                              "(with thrust_curve; default [1])"),
        "dynamics_den": ("-", "denominator of G(s), descending powers of s, stable, G(0) = 1 "
                              "(with thrust_curve; default [1])"),
        # thruster models and controllers (rda_core.thrusters.vehicle_file)
        **_THRUSTER_MODEL_KEYS,
    },
}


@dataclass(frozen=True)
class VehicleParameters:
    """Validated parameters of a matrix vehicle, SI units, radians.

    Attributes
    ----------
    name, description : str
    mass : float  [kg]
    r_G, r_B : ndarray (3,)  [m]
    I_g : ndarray (3, 3)  inertia tensor about CG [kg m^2]
    M_A : ndarray (6, 6)  added-mass matrix (positive) [SI]
    D_lin : ndarray (6, 6)  linear damping matrix D_L (positive) [SI]
    D_quad : ndarray (6,)  quadratic damping magnitudes -X_u|u| ... [SI]
    W, B : float  [N]
    rho, g : float  [kg/m^3, m/s^2]
    T : ndarray (6, n)
    thruster_names : tuple of str
    f_min, f_max : ndarray (n,)  [N]
    time_constant, gain : float  [s, -]
    actuated_dofs : tuple of str
    data : dict
        The normalised file contents (what :func:`save` writes).
    """

    name: str
    description: str
    mass: float
    r_G: np.ndarray
    I_g: np.ndarray
    M_A: np.ndarray
    D_lin: np.ndarray
    D_quad: np.ndarray
    W: float
    B: float
    r_B: np.ndarray
    rho: float
    g: float
    T: np.ndarray
    thruster_names: tuple
    f_min: np.ndarray
    f_max: np.ndarray
    time_constant: float
    gain: float
    actuated_dofs: tuple
    data: dict
    #: the validated thruster models (:func:`rda_core.thrusters.vehicle_file.validate`), None without ``model``
    thruster_spec: dict | None = None

    @property
    def thruster_model(self):
        """The polynomial thruster block's parameters, or None for first-order lags.

        Returns
        -------
        dict or None
            ``thrust_curve`` (ascending coefficients) [N], ``command_limits``
            (n, 2) [-], ``dynamics_num``, ``dynamics_den`` (descending powers
            of s), read from the validated ``[thrusters]`` table.
        """
        t = self.data.get("thrusters", {})
        if "thrust_curve" not in t:
            return None
        n = len(self.thruster_names)
        limits = np.array(t.get("command_limits", [-1.0, 1.0]), dtype=float)
        return {"thrust_curve": [float(c) for c in t["thrust_curve"]],
                "command_limits": np.tile(limits, (n, 1)) if limits.shape == (2,) else limits,
                "dynamics_num": [float(c) for c in t.get("dynamics_num", [1.0])],
                "dynamics_den": [float(c) for c in t.get("dynamics_den", [1.0])]}


# ----------------------------------------------------------------------------- helpers

def _key(table, key):
    return f"{table}.{key}" if table else key


def _check_known(table, values):
    allowed = SCHEMA[table]
    if "*" in allowed:
        return
    for key in values:
        if key not in allowed:
            known = ", ".join(sorted(allowed))
            raise VehicleFileError(_key(table, key), f"unknown key (allowed: {known})")


def _type_text(value):
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"


def _check_bound(full, bound, value):
    """Refuse a finite value outside ``bound`` (a scalar or an ndarray)."""
    arr = np.abs(np.asarray(value, dtype=float))
    if arr.size and arr.max() > bound.high:
        got = float(np.asarray(value, dtype=float).reshape(-1)[int(np.argmax(arr))])
        raise VehicleFileError(
            full, f"{got:g} {bound.unit} is a magnitude no vehicle has: |value| must be <= {bound.high:g} "
                  f"{bound.unit} ({bound.reason})")
    if bound.low and arr.size and arr.min() < bound.low:
        got = float(np.asarray(value, dtype=float).reshape(-1)[int(np.argmin(arr))])
        raise VehicleFileError(
            full, f"{got:g} {bound.unit} is a magnitude no vehicle has: must be >= {bound.low:g} {bound.unit} "
                  f"({bound.reason})")


def _number(table, values, key, default=None, *, positive=False, nonpositive=False):
    full = _key(table, key)
    if key not in values:
        if default is None:
            raise VehicleFileError(full, "required key is missing")
        return float(default)
    value = values[key]
    if not is_real(value):
        raise VehicleFileError(full, f"must be a number, got {_type_text(value)} (write it without quotes; "
                                     "true/false are not numbers)")
    value = float(value)
    if not math.isfinite(value):
        raise VehicleFileError(full, f"must be finite, got {value}")
    if positive and value <= 0:
        raise VehicleFileError(full, f"must be > 0, got {value:g}")
    if nonpositive and value > 0:
        raise VehicleFileError(
            full, f"must be <= 0 (SNAME sign: a stable vehicle has negative derivatives), got {value:g}")
    bound = BOUNDS.get((table, key))
    if bound is not None:
        _check_bound(full, bound, value)
    return value


def _strict_array(full, raw, shape):
    """ndarray of ``raw`` (nested lists of real numbers only) or VehicleFileError."""
    if isinstance(raw, np.ndarray):
        if raw.dtype.kind not in "iuf":
            raise VehicleFileError(full, f"must be an array of numbers of shape {_shape_text(shape)}, "
                                         f"got an array of {raw.dtype}")
        return raw.astype(float)
    if not isinstance(raw, (list, tuple)):
        raise VehicleFileError(full, f"must be an array of numbers of shape {_shape_text(shape)}, "
                                     f"got {_type_text(raw)}")
    stack = [(raw, 1)]
    while stack:
        item, depth = stack.pop()
        for v in item:
            if isinstance(v, (list, tuple)):
                if depth >= len(shape):
                    raise VehicleFileError(full, f"must have shape {_shape_text(shape)}: "
                                                 f"too deeply nested ({depth + 1} levels)")
                stack.append((v, depth + 1))
            elif not is_real(v):
                raise VehicleFileError(full, f"must contain only numbers, got {_type_text(v)} "
                                             "(write numbers without quotes; true/false are not numbers)")
    try:
        return np.array(raw, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise VehicleFileError(full, f"must be a rectangular array of numbers of shape {_shape_text(shape)}") \
            from None


def _array(table, values, key, shape, default=None):
    full = _key(table, key)
    if key not in values:
        if default is None:
            raise VehicleFileError(full, "required key is missing")
        return np.array(default, dtype=float)
    arr = _strict_array(full, values[key], shape)
    if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        raise VehicleFileError(full, f"must have shape {_shape_text(shape)}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise VehicleFileError(full, "must contain only finite numbers")
    bound = BOUNDS.get((table, key))
    if bound is not None:
        _check_bound(full, bound, arr)
    return arr


def check_structure(data, source="<dict>"):
    """Refuse a parsed file whose structure exceeds the documented limits.

    Walks the nested tables and arrays without recursion (so a cyclic or
    deeply nested Python object cannot exhaust the stack).

    Parameters
    ----------
    data : dict
    source : str
        Where the data came from (for messages).

    Raises
    ------
    VehicleFileError
        Nesting deeper than :data:`MAX_DEPTH`, more than :data:`MAX_ENTRIES`
        keys and array elements, or a key that is not a string.
    """
    entries = 0
    stack = [(data, 1, "")]
    while stack:
        node, depth, path = stack.pop()
        if depth > MAX_DEPTH:
            raise VehicleFileError(path, f"tables and arrays nest deeper than {MAX_DEPTH} levels "
                                         "(the schema needs at most 5): flatten the file")
        if isinstance(node, dict):
            items = node.items()
        elif isinstance(node, np.ndarray):
            entries += node.size
            items = ()
        else:
            items = enumerate(node)
        for k, v in items:
            entries += 1
            if entries > MAX_ENTRIES:
                raise VehicleFileError("", f"{source}: more than {MAX_ENTRIES} keys and array elements "
                                           "(a vehicle file needs about 1,000): is this a vehicle file?")
            if isinstance(node, dict) and not isinstance(k, str):
                raise VehicleFileError(path, f"keys must be strings, got {_type_text(k)}")
            if isinstance(v, (dict, list, tuple, np.ndarray)):
                sub = f"{path}.{k}" if isinstance(node, dict) and path else (str(k) if not path else f"{path}[{k}]")
                stack.append((v, depth + 1, sub))


def _shape_text(shape):
    return str(tuple("n" if s is None else s for s in shape)).replace("'", "")


def _table(data, name, required=False):
    if name not in data:
        if required:
            raise VehicleFileError(name, "required table is missing")
        return {}
    table = data[name]
    if not isinstance(table, dict):
        raise VehicleFileError(name, f"must be a table, got {type(table).__name__}")
    _check_known(name, table)
    return table


def _is_spd(A):
    try:
        np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        return False
    return True


# ----------------------------------------------------------------------------- parsing

def inertia_tensor(Ixx, Iyy, Izz, Ixy=0.0, Ixz=0.0, Iyz=0.0):
    """Inertia tensor from moments and products ``I_xy = int(x y dm)`` [kg m^2]."""
    return np.array([[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]], dtype=float)


def check_inertia(I, key="rigid_body"):
    """Raise VehicleFileError unless ``I`` is a physically possible inertia tensor.

    A rigid body's tensor is symmetric positive-definite and its principal
    moments satisfy the triangle inequalities ``I1 + I2 >= I3`` (each pair).
    """
    if not np.allclose(I, I.T, rtol=0, atol=1e-12 * max(1.0, np.abs(I).max())):
        raise VehicleFileError(key, "inertia tensor is not symmetric")
    principal = np.linalg.eigvalsh(I)
    if principal[0] <= 0:
        raise VehicleFileError(
            key, f"inertia tensor is not positive-definite (principal moments {principal.round(6).tolist()})")
    tol = 1e-9 * principal.sum()
    a, b, c = principal
    if a + b < c - tol:
        raise VehicleFileError(
            key, "principal moments violate the triangle inequality I1 + I2 >= I3 "
                 f"({a:.6g} + {b:.6g} < {c:.6g}): no rigid body has this inertia")


def _rigid_body(data, g):
    t = _table(data, "rigid_body", required=True)
    mass = _number("rigid_body", t, "mass", positive=True)
    r_G = _array("rigid_body", t, "r_G", (3,), default=[0, 0, 0])
    moments = [_number("rigid_body", t, k, positive=True) for k in ("Ixx", "Iyy", "Izz")]
    products = [_number("rigid_body", t, k, default=0.0) for k in ("Ixy", "Ixz", "Iyz")]
    about = t.get("inertia_about", "CG")
    if about not in ("CG", "origin"):
        raise VehicleFileError("rigid_body.inertia_about", f'must be "CG" or "origin", got {about!r}')
    I = inertia_tensor(*moments, *products)
    if about == "origin":
        # parallel-axis theorem back to CG: I_g = I_o + m S(r_G)^2
        S = np.array([[0, -r_G[2], r_G[1]], [r_G[2], 0, -r_G[0]], [-r_G[1], r_G[0], 0]])
        I = I + mass * S @ S
    check_inertia(I, "rigid_body (Ixx..Iyz)")
    return mass, r_G, I


def _hydrostatics(data, mass, rho, g):
    t = _table(data, "hydrostatics", required=True)
    W = _number("hydrostatics", t, "W", default=mass * g, positive=True)
    if ("B" in t) == ("volume" in t):
        raise VehicleFileError("hydrostatics", "give exactly one of B [N] or volume [m^3]")
    if "B" in t:
        B = _number("hydrostatics", t, "B", positive=True)
    else:
        B = rho * g * _number("hydrostatics", t, "volume", positive=True)
    r_B = _array("hydrostatics", t, "r_B", (3,), default=[0, 0, 0])
    return W, B, r_B


def _diag_or_matrix(table, t, keys, matrix_key):
    has_keys = [k for k in keys if k in t]
    if matrix_key in t:
        if has_keys:
            raise VehicleFileError(f"{table}.{matrix_key}",
                                   f"give either the matrix or the diagonal keys, not both ({has_keys[0]})")
        return _array(table, t, matrix_key, (6, 6))
    return np.diag([_number(table, t, k, default=0.0, nonpositive=True) for k in keys])


def _added_mass(data):
    t = _table(data, "added_mass")
    A = _diag_or_matrix("added_mass", t, ADDED_MASS_KEYS, "matrix")
    M_A = -A
    if not np.allclose(M_A, M_A.T, rtol=1e-9, atol=1e-12):
        raise VehicleFileError("added_mass.matrix", "added-mass matrix must be symmetric")
    if np.linalg.eigvalsh(M_A)[0] < -1e-12 * max(1.0, np.abs(M_A).max()):
        raise VehicleFileError("added_mass", "added-mass matrix -A must be positive semi-definite")
    return M_A


def _damping(data):
    t = _table(data, "damping")
    lin = -_diag_or_matrix("damping", t, LINEAR_DAMPING_KEYS, "linear_matrix")
    sym_eig = np.linalg.eigvalsh(0.5 * (lin + lin.T))
    if sym_eig[0] < -1e-12 * max(1.0, np.abs(lin).max()):
        raise VehicleFileError("damping.linear_matrix",
                               "linear damping must dissipate energy (D_L + D_L^T positive semi-definite)")
    quad = np.array([-_number("damping", t, k, default=0.0, nonpositive=True) for k in QUADRATIC_DAMPING_KEYS])
    return lin, quad


def _polynomial_thrusters(t, n):
    """Validate the polynomial-thruster keys; the (n,) thrust range [N] they reach, or None."""
    keys = ("command_limits", "dynamics_num", "dynamics_den")
    if "thrust_curve" not in t:
        for key in keys:
            if key in t:
                raise VehicleFileError(f"thrusters.{key}", "only allowed together with thrusters.thrust_curve")
        return None
    for key in ("time_constant", "gain"):
        if key in t:
            raise VehicleFileError(f"thrusters.{key}",
                                   "give either time_constant/gain (first-order lag) or thrust_curve, not both")
    coef = _array("thrusters", t, "thrust_curve", (None,))
    if coef.size == 0 or not np.any(coef):
        raise VehicleFileError("thrusters.thrust_curve", "needs at least one non-zero coefficient")
    for key in ("thrust_curve", "dynamics_num", "dynamics_den"):
        if key in t and np.size(t[key]) > MAX_POLYNOMIAL_COEFFICIENTS:
            raise VehicleFileError(f"thrusters.{key}", f"at most {MAX_POLYNOMIAL_COEFFICIENTS} coefficients "
                                                       f"(degree {MAX_POLYNOMIAL_COEFFICIENTS - 1}), "
                                                       f"got {np.size(t[key])}")
    raw_limits = t.get("command_limits", [])
    flat = isinstance(raw_limits, (list, tuple)) and not any(isinstance(v, (list, tuple)) for v in raw_limits)
    limits = _array("thrusters", t, "command_limits", (None,) if flat else (n, 2), default=[-1.0, 1.0])
    if limits.ndim == 1:
        if limits.shape != (2,):
            raise VehicleFileError("thrusters.command_limits", f"must be [lower, upper] or {n} such pairs")
        limits = np.tile(limits, (n, 1))
    if np.any(limits[:, 0] >= limits[:, 1]):
        raise VehicleFileError("thrusters.command_limits", "lower limit must be below the upper limit")
    if ("dynamics_num" in t) != ("dynamics_den" in t):
        raise VehicleFileError("thrusters.dynamics_den" if "dynamics_num" in t else "thrusters.dynamics_num",
                               "give both dynamics_num and dynamics_den")
    num = np.trim_zeros(_array("thrusters", t, "dynamics_num", (None,), default=[1.0]), "f")
    den = np.trim_zeros(_array("thrusters", t, "dynamics_den", (None,), default=[1.0]), "f")
    if num.size == 0 or den.size == 0:
        raise VehicleFileError("thrusters.dynamics_num", "numerator and denominator must be non-zero")
    if num.size > den.size:
        raise VehicleFileError("thrusters.dynamics_num", "G(s) must be proper (deg num <= deg den)")
    if den[-1] == 0 or abs(num[-1] / den[-1] - 1.0) > 1e-9:
        raise VehicleFileError("thrusters.dynamics_num",
                               "G(s) must have unity DC gain (num[-1] == den[-1]): the curve is the static thrust")
    if den.size > 1:
        poles = np.roots(den)
        if not np.all(np.isfinite(poles)) or np.any(np.abs(poles) > MAX_POLE):
            raise VehicleFileError("thrusters.dynamics_den",
                                   f"G(s) has a pole faster than {MAX_POLE:g} rad/s (no thruster responds in "
                                   "under a microsecond): check the coefficients' powers of s")
        if np.any(poles.real >= 0):
            raise VehicleFileError("thrusters.dynamics_den", "G(s) must be stable (all poles in the left half-plane)")
    curve = np.polynomial.Polynomial(coef)
    roots = curve.deriv().roots() if coef.size > 1 else np.zeros(0)
    real = roots[np.abs(np.imag(roots)) < 1e-12].real
    lo, hi = [], []
    for a, b in limits:
        pts = np.concatenate([[a, b], real[(real > a) & (real < b)]])
        vals = curve(pts)
        lo.append(vals.min())
        hi.append(vals.max())
    lo, hi = np.array(lo), np.array(hi)
    reach = np.abs(np.concatenate([lo, hi]))
    if not np.all(np.isfinite(reach)) or reach.max() > _THRUST.high:
        raise VehicleFileError("thrusters.thrust_curve",
                               f"reaches {reach.max():.3g} N within command_limits; |thrust| must be <= "
                               f"{_THRUST.high:g} N ({_THRUST.reason})")
    return lo, hi


def _thrusters(data):
    t = _table(data, "thrusters", required=True)
    if "T" in t:
        if "position" in t or "direction" in t:
            raise VehicleFileError("thrusters.T", "give either T or position + direction, not both")
        T = _array("thrusters", t, "T", (6, None))
        key_n = "thrusters.T"
    else:
        pos = _array("thrusters", t, "position", (None, 3))
        dirs = _array("thrusters", t, "direction", (None, 3))
        if pos.shape != dirs.shape:
            raise VehicleFileError("thrusters.direction",
                                   f"needs one row per position ({pos.shape[0]}), got {dirs.shape[0]}")
        norms = np.linalg.norm(dirs, axis=1)
        if np.any(norms < 1e-9):
            raise VehicleFileError("thrusters.direction",
                                   f"thruster {int(np.argmin(norms)) + 1} has a zero direction vector "
                                   "(length below 1e-9)")
        dirs = dirs / norms[:, None]
        T = np.vstack([dirs.T, np.cross(pos, dirs).T])
        key_n = "thrusters.position"
    n = T.shape[1]
    if n == 0:
        raise VehicleFileError(key_n, "needs at least one thruster column")
    if n > MAX_THRUSTERS:
        raise VehicleFileError(key_n, f"at most {MAX_THRUSTERS} thrusters, got {n} (the largest ROVs carry a "
                                      "dozen; allocation, linearisation and the per-thruster plots are sized "
                                      "for a few dozen)")
    names = t.get("names", [f"T{i + 1}" for i in range(n)])
    if not (isinstance(names, (list, tuple)) and len(names) == n
            and all(isinstance(s, str) and s.strip() for s in names)):
        raise VehicleFileError("thrusters.names", f"must be a list of {n} non-empty strings")
    for s in names:
        _check_signal_name("thrusters.names", s, MAX_THRUSTER_NAME_LENGTH)
    if len(set(names)) != n:
        raise VehicleFileError("thrusters.names", "names must be unique")
    names = list(names)

    def per_thruster(key, default=None):
        if key not in t:
            if default is None:
                raise VehicleFileError(f"thrusters.{key}", "required key is missing")
            return np.array(default, dtype=float)
        if isinstance(t[key], (list, tuple, np.ndarray)):
            return _array("thrusters", t, key, (n,))
        return np.full(n, _number("thrusters", t, key))

    curve_range = _polynomial_thrusters(t, n)
    f_max = per_thruster("max_force", None if curve_range is None else curve_range[1].tolist())
    if np.any(f_max <= 0):
        raise VehicleFileError("thrusters.max_force", "must be > 0")
    f_min = per_thruster("min_force", (-f_max if curve_range is None else curve_range[0]).tolist())
    if np.any(f_min >= f_max):
        raise VehicleFileError("thrusters.min_force", "must be below max_force")
    tc = _number("thrusters", t, "time_constant", default=0.02, positive=True)
    gain = _number("thrusters", t, "gain", default=1.0, positive=True)
    dofs = t.get("actuated_dofs", None)
    if dofs is None:
        rank = np.linalg.matrix_rank(T)
        if rank < 6:
            hint = independent_dofs(T)
            raise VehicleFileError("thrusters.actuated_dofs",
                                   f"T has rank {rank} < 6: list the {rank} body DOFs the thrusters control, "
                                   f"e.g. actuated_dofs = {hint!r} (independent rows of T, in the order u..r)")
        dofs = list(DOF_NAMES)
    if not (isinstance(dofs, (list, tuple)) and dofs and all(isinstance(d, str) and d in DOF_NAMES for d in dofs)):
        raise VehicleFileError("thrusters.actuated_dofs", f"must be a non-empty list drawn from {DOF_NAMES}")
    if len(set(dofs)) != len(dofs):
        raise VehicleFileError("thrusters.actuated_dofs", f"lists a DOF twice: {list(dofs)}")
    idx = [DOF_NAMES.index(d) for d in dofs]
    if np.linalg.matrix_rank(T[idx, :]) < len(idx):
        raise VehicleFileError("thrusters.actuated_dofs",
                               f"T cannot produce independent forces in {dofs} (rank of those rows < {len(idx)}); "
                               f"DOFs it can control independently: {independent_dofs(T)!r}")
    spec = _thruster_models(t, names, curve_range is not None)
    return T, tuple(names), f_min, f_max, tc, gain, tuple(dofs), spec


def independent_dofs(T):
    """The body DOFs (in the order u..r) whose rows of T are linearly independent, taken greedily."""
    chosen = []
    for i, name in enumerate(DOF_NAMES):
        rows = [DOF_NAMES.index(d) for d in chosen] + [i]
        if np.linalg.matrix_rank(np.asarray(T, dtype=float)[rows, :]) == len(rows):
            chosen.append(name)
    return chosen


def parse(data, source="<dict>"):
    """Validate a vehicle-file dict and return :class:`VehicleParameters`.

    Parameters
    ----------
    data : dict
        As returned by ``tomllib.load``.
    source : str
        Where the data came from (for messages).

    Raises
    ------
    VehicleFileError
        Naming the first offending key.
    """
    if not isinstance(data, dict):
        raise VehicleFileError("", f"{source}: a vehicle file must be a TOML table")
    check_structure(data, source)
    for key in data:
        if key not in SCHEMA[None] and key not in SCHEMA:
            raise VehicleFileError(key, "unknown key or table (allowed: "
                                   + ", ".join(sorted(set(SCHEMA[None]) | {k for k in SCHEMA if k})) + ")")
    version = data.get("schema_version")
    if not (isinstance(version, int) and not isinstance(version, bool) and version == SCHEMA_VERSION):
        raise VehicleFileError("schema_version", f"must be {SCHEMA_VERSION} (an integer), got {version!r}")
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise VehicleFileError("name", "required non-empty string")
    _check_signal_name("name", name, MAX_NAME_LENGTH)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise VehicleFileError("description", "must be a string")
    for free in ("provenance", "design"):
        _table(data, free)

    env = _table(data, "environment")
    rho = _number("environment", env, "rho", default=1025.0, positive=True)
    g = _number("environment", env, "g", default=9.81, positive=True)
    mass, r_G, I_g = _rigid_body(data, g)
    W, B, r_B = _hydrostatics(data, mass, rho, g)
    M_A = _added_mass(data)
    D_lin, D_quad = _damping(data)
    T, names, f_min, f_max, tc, gain, dofs, spec = _thrusters(data)
    params = VehicleParameters(
        name=name, description=description, mass=mass, r_G=r_G, I_g=I_g, M_A=M_A,
        D_lin=D_lin, D_quad=D_quad, W=W, B=B, r_B=r_B, rho=rho, g=g, T=T,
        thruster_names=names, f_min=f_min, f_max=f_max, time_constant=tc, gain=gain,
        actuated_dofs=dofs, data=data, thruster_spec=spec)
    M = rigid_body_mass_matrix(mass, r_G, I_g) + M_A
    if not np.all(np.isfinite(M)) or not _is_spd(M):
        raise VehicleFileError("added_mass", "M = M_RB + M_A is not positive-definite")
    cond = np.linalg.cond(M)
    if not cond <= MAX_MASS_CONDITION:
        raise VehicleFileError("rigid_body", f"the mass matrix M = M_RB + M_A is ill-conditioned (condition number "
                                             f"{cond:.3g} > {MAX_MASS_CONDITION:g}): its inverse, used at every "
                                             "step, would lose all precision; check that mass, inertias and "
                                             "added mass are in kg and kg m^2")
    return params


def _check_signal_name(key, name, limit):
    """A name used in signal and system names: one line, no '.', at most ``limit`` characters."""
    if len(name) > limit:
        raise VehicleFileError(key, f"at most {limit} characters, got {len(name)}")
    if "." in name:
        raise VehicleFileError(key, f"must not contain '.' (python-control, used for linearisation and "
                                    f"analysis, reserves it in system and signal names), got {name!r}; "
                                    "write e.g. '_' or ',' instead")
    if any(not c.isprintable() for c in name):
        raise VehicleFileError(key, f"must be one line of printable characters, got {name!r}")


def rigid_body_mass_matrix(mass, r_G, I_g):
    """M_RB about the body origin (Fossen 2021, eq. 3.44).

    Parameters
    ----------
    mass : float  [kg]
    r_G : array_like (3,)  CG in the body frame [m]
    I_g : array_like (3, 3)  inertia tensor about CG [kg m^2]
    """
    r = np.asarray(r_G, dtype=float)
    S = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * S
    M[3:, :3] = mass * S
    M[3:, 3:] = np.asarray(I_g, dtype=float) - mass * S @ S
    return M


def schema_markdown():
    """The vehicle-file keys as a Markdown table (for the README and the app).

    The ``bounds`` column shows :data:`BOUNDS` (SI units of the key):
    ``a .. b`` for a positive quantity, ``|x| <= b`` for a signed one.
    """
    rows = ["| table | key | unit | meaning | bounds |", "|---|---|---|---|---|"]
    for table, keys in SCHEMA.items():
        for key, (unit, meaning) in keys.items():
            bound = BOUNDS.get((table, key))
            rows.append(f"| {table or '(top)'} | `{key}` | {unit} | {meaning} | "
                        f"{bound.text() if bound else ''} |")
    return "\n".join(rows)


def limits_markdown():
    """The structure limits of a vehicle file as a Markdown list (for the README)."""
    return "\n".join([
        f"- file size: at most {MAX_FILE_BYTES:,} bytes (1 MiB); only regular files are read (a device such "
        "as `/dev/zero`, a FIFO or a directory is refused), and never more than the limit plus one byte;",
        f"- nesting: at most {MAX_DEPTH} levels of tables and arrays (the schema uses 5);",
        f"- size: at most {MAX_ENTRIES:,} keys and array elements in the whole file;",
        f"- thrusters: at most {MAX_THRUSTERS} (the largest work-class ROVs carry a dozen; allocation, "
        "linearisation and the per-thruster plots and CSV columns are sized for a few dozen);",
        f"- names: the vehicle name at most {MAX_NAME_LENGTH} characters, thruster names at most "
        f"{MAX_THRUSTER_NAME_LENGTH}, one line, without `.` (python-control reserves it in system and signal "
        "names);",
        f"- polynomials: at most {MAX_POLYNOMIAL_COEFFICIENTS} coefficients in `thrust_curve`, `dynamics_num`, "
        f"`dynamics_den`; poles of G(s) at most {MAX_POLE:g} rad/s;",
        f"- mass matrix: M = M_RB + M_A positive-definite with condition number at most {MAX_MASS_CONDITION:g};",
        "- numbers: strings (`\"1.5\"`) and booleans (`true`) are not numbers; physical values must be finite "
        "and within the `bounds` column (magnitudes no vehicle has are refused, the message gives the bound "
        "and its reason).",
    ])
