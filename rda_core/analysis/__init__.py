"""Linear MIMO analysis of linearised models (see rda_core.linear.linearize)."""

from rda_core.analysis._common import default_omega, frequency_response
from rda_core.analysis.dashboard import Dashboard, analyse
from rda_core.analysis.frequency import (
                                         BANDWIDTH_DEFINITIONS,
                                         bandwidth,
                                         condition_number,
                                         dc_gain,
                                         rga,
                                         singular_values,
)
from rda_core.analysis.gershgorin import coupling_discs, gershgorin_bands
from rda_core.analysis.modes import modes
from rda_core.analysis.plants import build_analysis_plant, operating_points, plant_kinds
from rda_core.analysis.rank import normal_rank
from rda_core.analysis.reduction import balanced_reduction, hankel_singular_values
from rda_core.analysis.riccati import lqr_gain
from rda_core.analysis.structure import controllability, minimal_order, observability
from rda_core.analysis.sweep import input_sweep
from rda_core.analysis.zeros import transmission_zeros

__all__ = ["analyse", "Dashboard", "modes", "transmission_zeros", "controllability", "observability",
           "condition_number",
           "singular_values", "bandwidth", "BANDWIDTH_DEFINITIONS", "gershgorin_bands", "coupling_discs",
           "rga", "balanced_reduction", "hankel_singular_values", "input_sweep", "frequency_response",
           "default_omega", "dc_gain", "normal_rank", "lqr_gain", "minimal_order", "operating_points",
           "plant_kinds", "build_analysis_plant"]
