"""Everything the Analysis page shows, computed in one call, with JSON/CSV export.

``analyse(linearization, vehicle=None, omega=None)`` runs every measure of
:mod:`rda_core.analysis` that applies to the model (Gershgorin bands and the
RGA need a square system, coupling discs a matrix vehicle) and returns a
:class:`Dashboard`; the app only turns it into plots and tables.
"""

import csv
import io
import json
from dataclasses import dataclass

import numpy as np

from rda_core.analysis._common import as_statespace, default_omega, grid
from rda_core.analysis.frequency import bandwidth, condition_number, rga, singular_values
from rda_core.analysis.gershgorin import coupling_discs, gershgorin_bands
from rda_core.analysis.modes import modes
from rda_core.analysis.rank import normal_rank
from rda_core.analysis.structure import controllability, observability
from rda_core.analysis.zeros import transmission_zeros
from rda_core.errors import ConfigurationError


@dataclass(frozen=True)
class Dashboard:
    """Results of :func:`analyse` (see each field's own type for details).

    Attributes
    ----------
    sys : control.StateSpace
    x0, u0 : ndarray or None   operating point
    omega : ndarray            frequency grid [rad/s]
    modes : list of Mode
    zeros : Zeros
    controllability, observability : PBHResult
    singular_values : SingularValues
    condition : ConditionNumber
    bandwidth : Bandwidth
    gershgorin : list of GershgorinBand or None (non-square)
    rga : ndarray (n, ny, nu) complex or None (non-square)
    coupling : CouplingDiscs or None (not a matrix vehicle)
    normal_rank : NormalRank  rank of G(s) and the dependent inputs/outputs
    input_units : tuple of str  units of the inputs (and of u0)
    """

    sys: object
    x0: object
    u0: object
    omega: np.ndarray
    modes: list
    zeros: object
    controllability: object
    observability: object
    singular_values: object
    condition: object
    bandwidth: object
    gershgorin: object
    rga: object
    coupling: object
    normal_rank: object = None
    input_units: tuple = ()

    def matrices(self):
        """The state-space matrices with their row and column labels."""
        s = self.sys
        return {
            "A": (np.asarray(s.A), list(s.state_labels), list(s.state_labels)),
            "B": (np.asarray(s.B), list(s.state_labels), list(s.input_labels)),
            "C": (np.asarray(s.C), list(s.output_labels), list(s.state_labels)),
            "D": (np.asarray(s.D), list(s.output_labels), list(s.input_labels)),
        }

    def to_json(self):
        """JSON text: matrices, operating point, poles, zeros, ranks, bandwidth."""
        doc = {name: {"rows": rows, "columns": cols, "values": M.tolist()}
               for name, (M, rows, cols) in self.matrices().items()}
        doc["x0"] = None if self.x0 is None else np.asarray(self.x0).tolist()
        doc["u0"] = None if self.u0 is None else np.asarray(self.u0).tolist()
        doc["poles"] = [[m.pole.real, m.pole.imag, m.wn, m.zeta, list(m.states)] for m in self.modes]
        doc["transmission_zeros"] = [[z.real, z.imag] for z in self.zeros.transmission]
        doc["decoupling_zeros"] = [[z.real, z.imag] for z in self.zeros.decoupling]
        doc["input_units"] = list(self.input_units)
        doc["controllable_rank"] = self.controllability.rank
        doc["observable_rank"] = self.observability.rank
        doc["minimal_order"] = self.zeros.minimal_order
        doc["rank_tolerance"] = self.controllability.tol
        for key, res in (("uncontrollable_modes", self.controllability), ("unobservable_modes", self.observability)):
            doc[key] = [{"eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag], "algebraic": m.algebraic,
                         "geometric": m.geometric, "states": list(m.states), "combinations": list(m.combinations),
                         "pbh_ratio": m.pbh_ratio} for m in res.failing]
        nr = self.normal_rank
        if nr is not None:
            doc["normal_rank"] = {"rank": nr.rank, "inputs": nr.n_inputs, "outputs": nr.n_outputs,
                                  "dependencies": [d.text for d in nr.input_dependencies + nr.output_dependencies],
                                  "explanation": nr.explanation}
        doc["zeros_note"] = self.zeros.note
        doc["condition_number_low_frequency"] = self.condition.low_frequency
        doc["bandwidth"] = {"omega_b": self.bandwidth.omega_b, "definition": self.bandwidth.definition}
        if self.gershgorin is not None:
            doc["gershgorin"] = [{"loop": b.loop, "worst_ratio": b.worst_ratio, "verdict": b.verdict,
                                  "tol": b.tol} for b in self.gershgorin]
        return json.dumps(doc, allow_nan=True)

    def to_csv(self):
        """CSV text of A, B, C, D, one labelled block after the other."""
        out = io.StringIO()
        w = csv.writer(out)
        for name, (M, rows, cols) in self.matrices().items():
            w.writerow([name] + cols)
            for label, row in zip(rows, M):
                w.writerow([label] + [repr(float(v)) for v in row])
            w.writerow([])
        return out.getvalue()


def analyse(system, vehicle=None, omega=None):
    """Run every applicable analysis of a linear model.

    Parameters
    ----------
    system : Linearization or StateSpace
    vehicle : MatrixVehicle, optional
        For the coupling discs of -M^-1 (C + D).
    omega : array_like, optional
        Frequency grid [rad/s]; default 200 log-spaced points around the modes.
        Finite, non-negative, strictly increasing, at most
        :data:`rda_core.arguments.MAX_FREQUENCIES` points.

    Returns
    -------
    Dashboard
    """
    sys = as_statespace(system)
    omega = default_omega(sys, 200) if omega is None else grid(sys, omega)
    if vehicle is not None and not hasattr(vehicle, "state_names"):
        raise ConfigurationError(f"vehicle must be None or a vehicle (rda.vehicles.load), got "
                                 f"{type(vehicle).__name__}")
    square = sys.ninputs == sys.noutputs
    coupling = None
    if vehicle is not None and all(hasattr(vehicle, a) for a in ("M", "C", "D")):
        coupling = coupling_discs(vehicle)
    nrank = normal_rank(sys)
    units = tuple(getattr(system, "input_units", ()) or ())
    return Dashboard(
        sys=sys, x0=getattr(system, "x0", None), u0=getattr(system, "u0", None), omega=omega,
        modes=modes(sys), zeros=transmission_zeros(sys, nrank=nrank), controllability=controllability(sys),
        observability=observability(sys), singular_values=singular_values(sys, omega),
        condition=condition_number(sys, omega, nrank=nrank), bandwidth=bandwidth(sys, omega, nrank=nrank),
        gershgorin=gershgorin_bands(sys, omega)[1] if square else None,
        rga=rga(sys, omega)[1] if square else None, coupling=coupling, normal_rank=nrank, input_units=units)
