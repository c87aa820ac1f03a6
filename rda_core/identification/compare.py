"""The measured response against the analytic response of :func:`rda_core.linearize`.

:func:`compare_with_linear` linearises the analysed plant at the analyser's
operating point ``(x0, u0)``, evaluates ``C (j omega I - A)^-1 B + D`` for the
analysed input and output at the measured frequencies and tabulates the gain
(dB) and phase (deg) errors.  An output that is not a state (a force, tau)
gets its ``C``, ``D`` rows by central differences of the plant's output map.
With a saturation or dead zone on, the model prediction ``N(A) G(j omega)``
(the describing function of :mod:`rda_core.identification.describing`) is
tabulated too: with the ideal input the measurement follows it, not ``G``.
"""

import numpy as np

from rda_core.errors import ConfigurationError


class Comparison:
    """What :func:`compare_with_linear` returns.

    Attributes
    ----------
    omega : ndarray (n,)  [rad/s]
    measured, model, predicted : ndarray (n,) complex
        The analyser's G, the linear model's G(j omega), and ``N(A) G(j omega)``
        (equal to ``model`` without nonlinearity or with ``measured_input``).
    describing_function : complex
    linearization : rda_core.linear.Linearization
    gain_error_db, phase_error_deg : ndarray (n,)  measured - predicted
    relative_error : ndarray (n,)  |measured - predicted| / |predicted|
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def rows(self):
        """The error table as a list of dicts (one per frequency)."""
        out = []
        for k, w in enumerate(self.omega):
            out.append({"omega [rad/s]": float(w),
                        "measured gain [dB]": float(20 * np.log10(abs(self.measured[k]))),
                        "model gain [dB]": float(20 * np.log10(abs(self.model[k]))),
                        "predicted gain [dB]": float(20 * np.log10(abs(self.predicted[k]))),
                        "gain error [dB]": float(self.gain_error_db[k]),
                        "measured phase [deg]": float(np.degrees(np.angle(self.measured[k]))),
                        "model phase [deg]": float(np.degrees(np.angle(self.model[k]))),
                        "phase error [deg]": float(self.phase_error_deg[k]),
                        "relative error": float(self.relative_error[k])})
        return out

    def to_dataframe(self):
        import pandas as pd
        return pd.DataFrame(self.rows())


def _output_rows(plant, output, x0, u0, lin):
    """C row and D row of ``output`` (a state or a signal) at (x0, u0)."""
    names = tuple(plant.state_names)
    n, m = len(names), len(plant.input_names)
    if output in names:
        C = np.zeros(n)
        C[names.index(output)] = 1.0
        return C, np.zeros(m)
    from rda_core.identification.analyser import _signal_map
    key, col = _signal_map(plant)[output]

    def h(x, u):
        return float(plant.outputs(np.zeros(1), x[None, :], u[None, :])[key][0, col])

    def diff(vec, f):
        out = np.zeros(vec.size)
        for i in range(vec.size):
            step = 1e-6 * max(1.0, abs(vec[i]))
            e = np.zeros_like(vec)
            e[i] = step
            out[i] = (f(vec + e) - f(vec - e)) / (2 * step)
        return out
    return diff(x0, lambda x: h(x, u0)), diff(u0, lambda u: h(x0, u))


def compare_with_linear(fra, linearization=None):
    """Compare a :class:`~rda_core.identification.FrequencyAnalysis` with ``rda.linearize`` at its operating point.

    Parameters
    ----------
    fra : FrequencyAnalysis
    linearization : Linearization, optional
        Default ``rda.linearize(fra.plant, x0=fra.x0, u0=fra.u0)``.

    Returns
    -------
    Comparison
    """
    from rda_core.identification.analyser import FrequencyAnalysis
    from rda_core.linear import linearize
    if not isinstance(fra, FrequencyAnalysis):
        raise ConfigurationError(f"fra must be a FrequencyAnalysis (rda.identification.frequency_response), "
                                 f"got {type(fra).__name__}")
    plant = fra.plant
    lin = linearization if linearization is not None else linearize(plant, x0=fra.x0, u0=fra.u0,
                                                                    outputs=[plant.state_names[0]])
    A = np.asarray(lin.sys.A, dtype=float)
    B_all = np.asarray(lin.sys.B, dtype=float)
    in_names = list(lin.sys.input_labels)
    if fra.input not in in_names:
        raise ConfigurationError(f"linearization: it has no input {fra.input!r}")
    b = B_all[:, in_names.index(fra.input)]
    C, D = _output_rows(plant, fra.output, np.asarray(lin.x0, dtype=float), np.asarray(lin.u0, dtype=float), lin)
    d = D[list(plant.input_names).index(fra.input)]
    eye = np.eye(A.shape[0])
    model = np.array([C @ np.linalg.solve(1j * w * eye - A, b) + d for w in fra.omega])
    N = 1.0 + 0j if fra.measured_input else complex(fra.describing_function)
    predicted = N * model
    meas = fra.response
    return Comparison(omega=fra.omega, measured=meas, model=model, predicted=predicted, describing_function=N,
                      linearization=lin, gain_error_db=20 * np.log10(np.abs(meas) / np.abs(predicted)),
                      phase_error_deg=np.degrees(np.angle(meas / predicted)),
                      relative_error=np.abs(meas - predicted) / np.abs(predicted))


__all__ = ["compare_with_linear", "Comparison"]
