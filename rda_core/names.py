"""One home for the names and units of DOFs, states, set points and forces.

Notation of Fossen (2021) and SNAME (1950): ``eta = [x y z phi theta psi]``
(NED position [m] and zyx Euler angles [rad]), ``nu = [u v w p q r]`` (body
velocities [m/s, rad/s]), ``tau = [X Y Z K M N]`` (body forces [N] and
moments [N m]).  Every module imports these names from here.
"""

#: body-velocity DOFs nu
NU_NAMES = ("u", "v", "w", "p", "q", "r")
NU_UNITS = ("m/s",) * 3 + ("rad/s",) * 3
#: NED position and Euler angles eta
ETA_NAMES = ("x", "y", "z", "phi", "theta", "psi")
ETA_UNITS = ("m",) * 3 + ("rad",) * 3
#: generalised force components tau
TAU_NAMES = ("X", "Y", "Z", "K", "M", "N")
TAU_UNITS = ("N",) * 3 + ("N m",) * 3
#: the 12 states of a 6-DOF Euler-angle vehicle, velocities first
STATE_NAMES = NU_NAMES + ETA_NAMES
STATE_UNITS = NU_UNITS + ETA_UNITS
#: the 13 states of a quaternion vehicle
QUATERNION_STATE_NAMES = NU_NAMES + ("x", "y", "z", "q0", "q1", "q2", "q3")
QUATERNION_STATE_UNITS = NU_UNITS + ("m",) * 3 + ("-",) * 4
#: body DOF names (surge, sway, heave, roll, pitch, yaw) in the vehicle files' [dofs] sense
DOF_NAMES = NU_NAMES
DOF_TITLES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: set points of the position controllers, eta_d
SETPOINT_NAMES = tuple(f"{n}_d" for n in ETA_NAMES)
SETPOINT_UNITS = ETA_UNITS
DOF_TO_ETA = dict(zip(NU_NAMES, ETA_NAMES))
ETA_TO_DOF = dict(zip(ETA_NAMES, NU_NAMES))


def eta_unit(dof):
    """Unit of an eta DOF name (``"m"`` or ``"rad"``)."""
    return ETA_UNITS[ETA_NAMES.index(dof)]


def is_angle(dof):
    """True for ``phi``, ``theta``, ``psi``."""
    return dof in ETA_NAMES[3:]


def short_names(names):
    """Short labels for per-thruster signals: the first word of each name, or T1..Tn if they clash."""
    short = [n.split()[0] for n in names]
    return short if len(set(short)) == len(short) else [f"T{i + 1}" for i in range(len(names))]


__all__ = ["NU_NAMES", "NU_UNITS", "ETA_NAMES", "ETA_UNITS", "TAU_NAMES", "TAU_UNITS", "STATE_NAMES",
           "STATE_UNITS", "QUATERNION_STATE_NAMES", "QUATERNION_STATE_UNITS", "DOF_NAMES", "DOF_TITLES",
           "SETPOINT_NAMES", "SETPOINT_UNITS", "DOF_TO_ETA", "ETA_TO_DOF", "eta_unit", "is_angle",
           "short_names"]
