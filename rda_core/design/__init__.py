"""The parameter calculator: from components and geometry to a vehicle file.

>>> import rda_core.design as design
>>> d = design.rrc_rov2_design()
>>> res = design.calculate(d)
>>> round(res.hydro.BG[2], 3)
0.048

Modules (one concept each): :mod:`.components` (solids, point masses, CAD
values), :mod:`.mass_properties`, :mod:`.hydrostatics`, :mod:`.added_mass`,
:mod:`.damping`, :mod:`.tether` (elastic catenary BVP), :mod:`.tether_fit`
(offset sweeps, polynomial fits, fitted disturbance), :mod:`.calculator`
(:class:`Design`, :func:`calculate`), :mod:`.vehicle_file`
(:func:`build_vehicle`), :mod:`.examples` (RRC ROV II).
Units: SI (m, kg, N, s, rad); body frame x forward, y starboard, z down.
"""

from rda_core.design.added_mass import added_mass, toolbox_added_mass
from rda_core.design.calculator import Design, DesignResult, bounding_box, calculate, trim_design
from rda_core.design.components import SHAPES, SIZE_FIELDS, Component
from rda_core.design.damping import OXFORD_ROV, linear_from_quadratic, quadratic_drag, scale_quadratic_damping
from rda_core.design.examples import rrc_rov2_cylinders, rrc_rov2_design
from rda_core.design.hydrostatics import WATER_DENSITY, Hydrostatics, hydrostatics, neutral_trim
from rda_core.design.mass_properties import MassProperties, mass_properties, parallel_axis
from rda_core.design.tether import (
                                     Tether,
                                     TetherSlackError,
                                     TetherSolution,
                                     TetherSolveError,
                                     elastic_catenary,
                                     solve_tether,
                                     tether_force,
)
from rda_core.design.tether_fit import FittedTetherForce, PolynomialFit, TetherSweep, fit_polynomial, tether_sweep
from rda_core.design.vehicle_file import (
                                     build_vehicle,
                                     component_from_dict,
                                     component_to_dict,
                                     design_from_dict,
                                     vehicle_toml,
)
from rda_core.errors import DesignError

__all__ = ["Component", "SHAPES", "SIZE_FIELDS", "mass_properties", "MassProperties", "parallel_axis",
           "hydrostatics", "Hydrostatics", "neutral_trim", "WATER_DENSITY", "added_mass", "toolbox_added_mass",
           "quadratic_drag", "scale_quadratic_damping", "linear_from_quadratic", "OXFORD_ROV",
           "Tether", "TetherSolution", "TetherSlackError", "TetherSolveError", "solve_tether", "tether_force",
           "elastic_catenary", "tether_sweep", "TetherSweep", "fit_polynomial", "PolynomialFit",
           "FittedTetherForce", "Design", "DesignResult", "calculate", "trim_design", "bounding_box", "build_vehicle",
           "vehicle_toml", "design_from_dict", "component_to_dict", "component_from_dict",
           "rrc_rov2_design", "rrc_rov2_cylinders", "DesignError"]
