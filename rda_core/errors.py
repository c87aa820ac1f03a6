"""Exceptions raised by rda_core.

Every error the package raises on purpose derives from :class:`RDAError`, so a
script (or the app) can catch one type and show its message.  Messages name the
offending field and the reason.
"""


class RDAError(Exception):
    """Base class of every error raised by rda_core."""


class VehicleFileError(RDAError, ValueError):
    """A vehicle file or parameter set is invalid.

    Parameters
    ----------
    key : str
        Dotted name of the offending key (``"inertia.Ixx"``), or ``""`` for the
        file as a whole.
    reason : str
        Why the value is rejected.
    """

    def __init__(self, key, reason):
        self.key = key
        self.reason = reason
        super().__init__(f"{key}: {reason}" if key else reason)


class SingularityError(RDAError, ArithmeticError):
    """The Euler-angle kinematics are singular (pitch at +-90 deg)."""


class SimulationError(RDAError, RuntimeError):
    """A simulation diverged or its integrator failed.

    Attributes
    ----------
    t : float or None
        Simulation time [s] at which the failure was detected.
    state : str or None
        Name of the offending state, when one can be named.
    """

    def __init__(self, message, t=None, state=None):
        self.t = t
        self.state = state
        super().__init__(message)


class SimulationCancelled(RDAError):
    """The caller set the cancel event of a running simulation."""


class ConfigurationError(RDAError, ValueError):
    """Blocks that cannot be composed (wrong sizes, unknown DOF names, ...)."""


class DesignError(RDAError, ValueError):
    """An input of the parameter calculator (:mod:`rda_core.design`) is invalid.

    Parameters
    ----------
    field : str
        The offending field (``"length"``, ``"mass"``, ``"tether.EA"``).
    reason : str
        Why the value is rejected.
    component : str or None
        Name of the offending component, or None for inputs that are not a
        component's (the message is then ``"field: reason"``).
    """

    def __init__(self, field, reason, component=None):
        self.field = field
        self.reason = reason
        self.component = component
        where = f"component {component!r}.{field}" if component is not None else field
        super().__init__(f"{where}: {reason}")


class TrimError(RDAError, ValueError):
    """No exact trim (steady operating point) exists.

    Attributes
    ----------
    unbalanced : dict
        State name -> remaining derivative at the best point found (in the
        state's rate unit, e.g. m/s^2 for a velocity), for the states that
        cannot be held steady.
    forces : dict
        Body DOF -> the unbalanced generalised force M * nu_dot [N or N m]
        (matrix vehicles only; empty otherwise).
    x, u : ndarray or None
        The best (least-squares) state and input found.
    """

    def __init__(self, message, unbalanced=None, forces=None, x=None, u=None):
        self.unbalanced = dict(unbalanced or {})
        self.forces = dict(forces or {})
        self.x = x
        self.u = u
        super().__init__(message)


class SingularFrequencyError(RDAError, ArithmeticError):
    """A frequency response was asked for at a pole of G(s) (e.g. omega = 0 with integrators).

    Attributes
    ----------
    omega : float
        The offending frequency [rad/s].
    """

    def __init__(self, message, omega=None):
        self.omega = omega
        super().__init__(message)


class RiccatiError(ConfigurationError):
    """A Riccati equation (LQR design) could not be solved to the documented accuracy.

    Attributes
    ----------
    residual : float or None
        Relative residual reached.
    """

    def __init__(self, message, residual=None):
        self.residual = residual
        super().__init__(message)


class UnknownSignalError(RDAError, KeyError):
    """A result was asked for a signal it does not have (the message lists those it has)."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


class KernelNotCachedError(RDAError, LookupError):
    """A compiled kernel was asked for inside :func:`rda_core.jit.cached_only` and has not been
    generated in the kernel cache yet (so it would have to be compiled).

    Attributes
    ----------
    module : str
        Name of the generated kernel module (``rda_<kind>_<digest>``).
    """

    def __init__(self, module):
        self.module = module
        super().__init__(f"kernel {module} is not in the kernel cache yet (it is compiled by its first use "
                         "outside cached_only)")
