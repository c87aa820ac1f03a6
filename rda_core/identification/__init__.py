"""System identification (issue 15): the frequency response analyser, comparison and fits.

``rda.identification`` is imported on first use (like ``rda.analysis``)::

    fra = rda.identification.frequency_response(rov, input="c_T1", output="u",
                                                omega=np.logspace(-2, 1, 20), amplitude=5.0)
    fra.frd                                         # python-control FrequencyResponseData
    cmp = rda.identification.compare_with_linear(fra)   # analytic response of rda.linearize, error table
    fit = rda.identification.fit_transfer_function(fra, n_poles=2, n_zeros=0)
    dmp = rda.identification.fit_damping(log, dof="u")  # linear + quadratic damping from logged runs
"""

from rda_core.identification.analyser import CorrelatorTrace, FrequencyAnalysis, frequency_response, measurable_outputs
from rda_core.identification.compare import Comparison, compare_with_linear
from rda_core.identification.damping import DampingFit, damping_runs, fit_damping, read_log, vehicle_damping
from rda_core.identification.describing import deadzone_df, describing_function_numeric, nonlinearity, saturation_df
from rda_core.identification.fit import TransferFunctionFit, fit_transfer_function

__all__ = ["frequency_response", "measurable_outputs", "FrequencyAnalysis", "CorrelatorTrace",
           "compare_with_linear", "Comparison", "fit_transfer_function", "TransferFunctionFit", "fit_damping",
           "DampingFit", "read_log", "vehicle_damping", "damping_runs", "saturation_df", "deadzone_df",
           "describing_function_numeric", "nonlinearity"]
