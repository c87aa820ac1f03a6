"""Ocean current (Fossen 2021, section 10.3): constant and irrotational in NED."""

import math
import numbers
from dataclasses import dataclass

from rda_core.errors import ConfigurationError

#: Fastest current accepted [m/s]: the strongest tidal races run at about 8 m/s.
MAX_CURRENT_SPEED = 20.0


@dataclass(frozen=True)
class Current:
    """A constant, irrotational ocean current.

    Parameters
    ----------
    speed : float
        Horizontal speed V_c [m/s], >= 0.
    direction : float
        Direction beta_c the water flows towards, from north towards east [rad].
    w : float
        Vertical component w_c in NED (positive down) [m/s].
    """

    speed: float = 0.0
    direction: float = 0.0
    w: float = 0.0

    def __post_init__(self):
        for name in ("speed", "direction", "w"):
            value = getattr(self, name)
            if not isinstance(value, numbers.Real) or isinstance(value, bool):
                raise ConfigurationError(f"Current.{name} must be a number, got {type(value).__name__} {value!r}")
            if not math.isfinite(value):
                raise ConfigurationError(f"Current.{name} must be finite, got {value}")
            object.__setattr__(self, name, float(value))
        if self.speed < 0:
            raise ConfigurationError(f"Current.speed must be >= 0 m/s (give the direction it flows towards "
                                     f"instead of a negative speed), got {self.speed}")
        for name in ("speed", "w"):
            if abs(getattr(self, name)) > MAX_CURRENT_SPEED:
                raise ConfigurationError(
                    f"Current.{name}: {getattr(self, name):g} m/s is a current no sea has: |{name}| must be <= "
                    f"{MAX_CURRENT_SPEED:g} m/s (the strongest tidal races run at about 8 m/s)")
        if abs(self.direction) > 1e3:
            raise ConfigurationError(f"Current.direction must be an angle in rad with |direction| <= 1000 "
                                     f"(degrees? use Current.from_degrees), got {self.direction:g}")

    @classmethod
    def from_degrees(cls, speed, direction_deg, w=0.0):
        """Current with its direction given in degrees."""
        if not isinstance(direction_deg, numbers.Real) or isinstance(direction_deg, bool):
            raise ConfigurationError(f"Current.direction must be a number [deg], got "
                                     f"{type(direction_deg).__name__} {direction_deg!r}")
        return cls(speed, math.radians(direction_deg), w)

    @property
    def v_ned(self):
        """Current velocity in NED, ``(north, east, down)`` [m/s]."""
        return (self.speed * math.cos(self.direction), self.speed * math.sin(self.direction), self.w)

    @property
    def is_zero(self):
        return self.speed == 0.0 and self.w == 0.0
