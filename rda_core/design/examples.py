"""Example designs: the RRC ROV II from its five cylinders (Chin et al. 2006, the RDA toolbox's added-mass routine).

The paper's added-mass routine used five slender cylinders along x, centred at
x = 0 (one thruster, two barrels, two floats); its quadratic drag was scaled
from the Oxford ROV with the vehicle's overall length, width and height
(0.92, 0.655, 0.538) m.  The cylinders' lateral positions and the masses of
the parts are not given in the paper: the values here are plausible
assumptions (about the paper's 113.2 kg in total).  A foam float and lead
ballast, sized by :func:`rda_core.design.calculator.trim_design`, make the
example neutrally buoyant with the paper's BG = 48 mm.
"""

import tomllib

from rda_core.design.calculator import Design, trim_design
from rda_core.design.components import Component
from rda_core.vehicles import builtin_path

RRC_RHO = 1024.0
RRC_SCALE_LENGTHS = (0.92, 0.655, 0.538)
RRC_BG = 0.048


def rrc_rov2_cylinders():
    """The five cylinders of the RDA toolbox's added-mass routine.

    Lengths and diameters of that routine: one thruster, two barrels, two floats.

    Returns
    -------
    tuple of Component
    """
    return (
        Component("thruster", "cylinder", (0.2, 0.09), mass=4.2, position=(0.0, 0.0, 0.0), axis="x"),
        Component("barrel port", "cylinder", (0.9, 0.22), mass=24.4315, position=(0.0, -0.16, 0.10), axis="x"),
        Component("barrel starboard", "cylinder", (0.9, 0.22), mass=24.4315, position=(0.0, 0.16, 0.10), axis="x"),
        Component("float port", "cylinder", (0.92, 0.12), mass=4.5, position=(0.0, -0.22, -0.15), axis="x"),
        Component("float starboard", "cylinder", (0.92, 0.12), mass=4.5, position=(0.0, 0.22, -0.15), axis="x"),
    )


def _rrc_thrusters():
    with open(builtin_path("rrc_rov2"), "rb") as fh:
        return tomllib.load(fh)["thrusters"]


def rrc_rov2_design(trim=True):
    """The RRC ROV II as a design: five cylinders, a flooded frame, electronics, float and ballast.

    Parameters
    ----------
    trim : bool
        Add the foam float and lead ballast that make it neutral with BG = 48 mm.

    Returns
    -------
    Design
        Water density 1024 kg/m^3, the toolbox's scaling lengths, the RRC
        ROV II thruster table.
    """
    comps = rrc_rov2_cylinders() + (
        Component("frame", "box", (0.92, 0.6, 0.5), mass=16.0, position=(0.0, 0.0, 0.0),
                  flooded=True, hydrodynamic=False),
        Component("electronics", "point", (), mass=8.0, position=(0.05, 0.0, 0.12)),
    )
    design = Design(name="RRC ROV II (designer)", components=comps, water=RRC_RHO, damping_method="scaled",
                    scale_lengths=RRC_SCALE_LENGTHS, thrusters=_rrc_thrusters(),
                    description="RRC ROV II rebuilt in the vehicle designer from the toolbox's five-cylinder "
                                "geometry (the RDA toolbox's added-mass routine); part masses and positions assumed.")
    if not trim:
        return design
    return trim_design(design, RRC_BG, (0.0, 0.0, -0.1), (0.0, 0.0, 0.2), float_footprint=(0.8, 0.3),
                       ballast_footprint=(0.3, 0.1), names=("foam float", "lead ballast"))[0]

