"""Normal rank of G(s) and linearly dependent inputs or outputs.

The normal rank of a transfer matrix G(s) (ny x nu) is its rank at almost every
s.  It is found from G at :data:`N_POINTS` fixed complex test points spread over
the model's frequency range (off the imaginary and real axes, so no pole or
zero of a physical model sits on them; a rank drop at one point is a zero, at
all points a dependency): the rank of the stacked matrix
``[G(s_1); ...; G(s_k)]`` after equilibrating its rows and columns (so the
units of the inputs and outputs, rad next to rpm, do not matter), with singular
values below :data:`RANK_TOL` times the largest counted as zero.

* Input directions v with ``G(s) v = 0`` at every test point are the constant
  input dependencies: the combination ``v`` of inputs has no effect at any
  frequency (NPS AUV: the two bow planes enter the dynamics only through their
  sum, so port - starboard does nothing).  Output directions w with
  ``w' G(s) = 0`` are outputs that are combinations of the others.
* When ``nu - rank`` exceeds the number of constant dependencies the input
  null space turns with frequency (reported, not named).

A rank-deficient G(s) has an infinite condition number at every frequency, no
well-defined transmission zeros of the full system (the system matrix loses
rank at every s) and sigma_min = 0; the dashboard then reports the condition
number and the zeros on the reduced input (output) space spanned by the
orthogonal complement of the dependencies.
"""

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.linalg import null_space, orth

from rda_core import arguments as Arg
from rda_core.analysis._common import as_statespace, evaluate, sparse_basis

#: Relative singular-value threshold of the normal rank (equilibrated G).
RANK_TOL = 1e-9
#: Number of complex test points.
N_POINTS = 4


@dataclass(frozen=True)
class Dependency:
    """A combination of inputs without effect (or of outputs that is always 0).

    Attributes
    ----------
    names : tuple of str  the inputs (outputs) involved
    coefficients : ndarray  the combination in the model's units, largest entry 1
    text : str  e.g. ``"delta_bp_c and delta_bs_c act only as their sum"``
    """

    names: tuple
    coefficients: np.ndarray
    text: str


@dataclass(frozen=True)
class NormalRank:
    """Normal rank of G(s) with the dependencies that cause a deficiency.

    Attributes
    ----------
    rank : int  normal rank
    n_inputs, n_outputs : int
    full : bool  rank == min(n_inputs, n_outputs)
    input_dependencies, output_dependencies : list of Dependency  (constant ones)
    frequency_dependent : bool  part of the deficiency is not a constant combination
    input_basis : ndarray (nu, k)  orthonormal basis of the inputs that act (model units)
    output_basis : ndarray (ny, l)  orthonormal basis of the independent output space
    tol : float
    explanation : str  one sentence for the dashboard ('' when full)
    """

    rank: int
    n_inputs: int
    n_outputs: int
    full: bool
    input_dependencies: list
    output_dependencies: list
    frequency_dependent: bool
    input_basis: np.ndarray
    output_basis: np.ndarray
    tol: float
    explanation: str


def test_points(sys, n=N_POINTS):
    """Complex points s_k = w_k e^{j 2.2} spread over the model's pole magnitudes [rad/s]."""
    poles = np.abs(np.linalg.eigvals(np.asarray(sys.A))) if sys.nstates else np.array([1.0])
    poles = poles[poles > 1e-9]
    lo, hi = (poles.min(), poles.max()) if poles.size else (1.0, 1.0)
    w = np.geomspace(max(lo, 1e-3) * 0.37, max(hi, 1e-3) * 1.7, n)
    return w * np.exp(1j * np.linspace(1.9, 2.6, n))


def _equilibrate(S, axis):
    norms = np.linalg.norm(S, axis=axis)
    norms[norms == 0] = 1.0
    return norms


def _describe(vec, names, kind):
    vec = np.real_if_close(vec, tol=1e6)
    vec = np.real(vec) if np.iscomplexobj(vec) and np.abs(vec.imag).max() < 1e-9 * np.abs(vec).max() else vec
    k = int(np.argmax(np.abs(vec)))
    c = vec / vec[k]
    idx = [i for i in range(len(c)) if abs(c[i]) > 1e-6]
    used = tuple(names[i] for i in idx)
    if len(idx) == 1:
        text = (f"{used[0]} has no effect on any output" if kind == "input"
                else f"output {used[0]} is always 0")
    elif len(idx) == 2 and abs(abs(c[idx[1]]) - 1) < 1e-6 and not np.iscomplexobj(c):
        same = c[idx[1]] > 0
        if kind == "input":
            text = f"{used[0]} and {used[1]} act only as their {'difference' if same else 'sum'}"
        else:
            text = f"outputs {used[0]} and {used[1]} are always {'opposite' if same else 'equal'}"
    else:
        terms = " ".join(f"{'+' if np.real(c[i]) >= 0 else '-'} {abs(np.real(c[i])):.3g} {names[i]}"
                         for i in idx).lstrip("+ ")
        text = (f"the input combination {terms} has no effect on any output" if kind == "input"
                else f"the output combination {terms} is always 0")
    return Dependency(names=used, coefficients=c, text=text)


def _real_basis(N):
    """A real orthonormal basis of span(N) when the span is real (constant dependencies)."""
    if N.shape[1] == 0:
        return N.real
    R = orth(np.hstack([N.real, N.imag]))
    return R[:, :N.shape[1]] if R.shape[1] >= N.shape[1] else R


def normal_rank(system, tol=RANK_TOL):
    """Normal rank of G(s) and the inputs/outputs that are linearly dependent.

    Parameters
    ----------
    system : StateSpace or Linearization
    tol : float
        Relative singular-value threshold on the equilibrated G, 0 <= tol < 1.

    Returns
    -------
    NormalRank
    """
    sys = as_statespace(system)
    tol = Arg.tolerance("tol", tol)
    ny, nu = sys.noutputs, sys.ninputs
    G = evaluate(sys, test_points(sys))                       # (k, ny, nu)
    stacked_cols = G.reshape(-1, nu)                          # inputs: G(s_i) v = 0 for all i
    cn = _equilibrate(stacked_cols, 0)
    Sc = stacked_cols / cn
    stacked_rows = np.concatenate(list(G), axis=1)            # outputs: w' G(s_i) = 0 for all i
    rn = _equilibrate(stacked_rows, 1)
    Sr = stacked_rows / rn[:, None]
    # rank of G at each point (rows and columns equilibrated over all points)
    ranks = []
    for Gk in G:
        M = Gk / rn[:, None] / cn
        sv = np.linalg.svd(M, compute_uv=False)
        ranks.append(int(np.sum(sv > tol * sv[0])) if sv.size and sv[0] > 0 else 0)
    rank = max(ranks) if ranks else 0
    Nin = null_space(Sc, rcond=tol) if nu else np.zeros((0, 0))
    Nout = null_space(Sr.conj().T, rcond=tol) if ny else np.zeros((0, 0))
    in_null = _real_basis(Nin / cn[:, None]) if Nin.size else np.zeros((nu, 0))
    out_null = _real_basis(Nout * rn[:, None]) if Nout.size else np.zeros((ny, 0))
    in_deps = [_describe(v, list(sys.input_labels), "input") for v in sparse_basis(in_null).T]
    out_deps = [_describe(w, list(sys.output_labels), "output") for w in sparse_basis(out_null).T]
    in_basis = null_space(in_null.T) if in_null.shape[1] else np.eye(nu)
    out_basis = null_space(out_null.T) if out_null.shape[1] else np.eye(ny)
    full = rank == min(ny, nu)
    freq_dep = (nu - rank) > len(in_deps) and (ny - rank) > len(out_deps)
    parts = [d.text for d in in_deps + out_deps]
    if freq_dep:
        parts.append("a further input direction without effect turns with frequency")
    explanation = "" if full else (f"G(s) has normal rank {rank} with {nu} inputs and {ny} outputs: "
                                   + "; ".join(parts))
    return NormalRank(rank=rank, n_inputs=nu, n_outputs=ny, full=full, input_dependencies=in_deps,
                      output_dependencies=out_deps, frequency_dependent=freq_dep, input_basis=in_basis,
                      output_basis=out_basis, tol=tol, explanation=explanation)


def reduced_system(system, nrank):
    """The model on its acting inputs and independent outputs: (A, B Vi, Vo' C, Vo' D Vi)."""
    sys = as_statespace(system)
    Vi, Vo = nrank.input_basis, nrank.output_basis
    return ct.ss(sys.A, np.asarray(sys.B) @ Vi, Vo.T @ np.asarray(sys.C), Vo.T @ np.asarray(sys.D) @ Vi)
