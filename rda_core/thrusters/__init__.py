"""Thruster models, thruster controllers and thrust allocation.

``available()`` lists the six propeller models of the RDA paper (Section 3.3);
``model(name, **params)`` builds one (``.default_for("rrc_rov2")`` for the
default parameter sets); ``controller(mode, thrusters=th, **params)`` a
thruster controller (Section 3.6) to put between a vehicle controller and
the thrusters (``rda.build_plant(rov, thrusters=th, thruster_controller=ctrl, controller=...)``).
"""

from rda_core.errors import ConfigurationError
from rda_core.thrusters.allocation import METHODS, Allocator
from rda_core.thrusters.control import MODES as CONTROLLERS
from rda_core.thrusters.control import ThrusterController, controller
from rda_core.thrusters.lag import FirstOrderThrusters
from rda_core.thrusters.propellers import (
    AdvanceRatioThrusters,
    AmbientFlowThrusters,
    AxialFlowThrusters,
    FirstOrderPropeller,
    MotorLagThrusters,
    PropellerThrusters,
    ShaftOneStateThrusters,
    ShaftTwoStateThrusters,
)

_MODELS = {"axial_flow": AxialFlowThrusters, "ambient_flow": AmbientFlowThrusters,
           "shaft": ShaftOneStateThrusters, "advance_ratio": AdvanceRatioThrusters,
           "first_order": FirstOrderPropeller, "motor_lag": MotorLagThrusters}


def available():
    """The six thruster models (``axial_flow``, ``ambient_flow``, ``shaft``, ``advance_ratio``, ``first_order``,
    ``motor_lag``)."""
    return list(_MODELS)


def model_class(name, form="one_state"):
    """The class of a thruster model (``shaft``: ``form="one_state"`` or ``"two_state"``)."""
    if name not in _MODELS:
        raise ConfigurationError(f"unknown thruster model {name!r}; choose from {', '.join(_MODELS)}")
    if name == "shaft":
        if form not in ("one_state", "two_state"):
            raise ConfigurationError(f"shaft form must be 'one_state' or 'two_state', got {form!r}")
        return ShaftOneStateThrusters if form == "one_state" else ShaftTwoStateThrusters
    return _MODELS[name]


def model(name, form="one_state", **params):
    """A thruster model by name with its parameters (defaults: RRC ROV II's, one thruster on surge).

    ``rda.thrusters.model("ambient_flow").default_for("rrc_rov2")`` gives the
    vehicle's thrusters with the default parameter set.
    """
    return model_class(name, form)(**params)


__all__ = ["Allocator", "FirstOrderThrusters", "METHODS", "available", "model", "model_class", "controller",
           "CONTROLLERS", "ThrusterController", "PropellerThrusters", "AmbientFlowThrusters", "AxialFlowThrusters",
           "ShaftOneStateThrusters", "ShaftTwoStateThrusters", "AdvanceRatioThrusters", "MotorLagThrusters",
           "FirstOrderPropeller"]
