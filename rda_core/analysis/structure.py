"""Controllability and observability: staircase ranks, named uncontrollable/unobservable modes.

Method
------
1. **Balancing.** The triple (A, B, C) is balanced by a diagonal similarity
   ``A_b = D^-1 A D``, ``B_b = D^-1 B``, ``C_b = C D`` (SLICOT TB01ID via
   ``slycot.tb01id``), so that a model in m, rad, N and rpm has rows and
   columns of comparable norm and the rank decisions below do not depend on the
   units.
2. **Ranks from the staircase form.** The controllable dimension is the order
   of the controllable part of the orthogonal staircase (controllability
   Hessenberg) form of (A_b, B_b), SLICOT AB01ND (``slycot.ab01nd``); the
   observable dimension is the same for the dual pair (A_b', C_b').  Each rank
   decision of AB01ND is a rank-revealing QR relative to the Frobenius norm of
   [B_b, A_b] (SLICOT AB01ND documentation, argument TOL), with the tolerance
   :data:`STAIRCASE_TOL`.  This handles repeated eigenvalues correctly: a
   repeated eigenvalue may be controllable in some of its copies only (a pair
   of identical double integrators driven by one input is controllable in 2 of
   its 4 states), which a test that counts eigenvalues cannot see.
   The minimal order uses the same tolerance through python-control's
   ``minreal`` (SLICOT TB01PD), so ranks and minimal order agree.
3. **Which modes fail.** The eigenvalues of the uncontrollable block of the
   staircase form are the uncontrollable modes (with their algebraic
   multiplicity).  Each distinct one is explained by the PBH test: the
   smallest singular value of ``[lambda I - A_b, B_b]`` relative to
   ``||[A_b, B_b]||_2`` (``pbh_ratio``, ~1e-16 for an exact loss of rank), and
   the number of those singular values below the tolerance is the geometric
   multiplicity of the loss (the number of independent input-free
   directions).  The mode is named by the states of the direction that no
   input can move (controllability: the left invariant subspace,
   ``q' x`` evolves as ``q' x' = lambda q' x`` whatever the input) or that
   no output sees (observability: the right invariant subspace, the motion the
   mode makes unseen), e.g. ``"F_T1 - xhat_0"``.

The Gramians of the asymptotically stable part are reported as before (they do
not exist for the marginal part, integrators).

Reference: P. Misra, P. Van Dooren, A. Varga, "Computation of structural
invariants of generalized state-space systems", Automatica 30(12), 1994; SLICOT
routines AB01ND, TB01ID, TB01PD (slicot.org).
"""

from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy.linalg import schur, solve_continuous_lyapunov, solve_sylvester, svdvals

from rda_core import arguments as Arg
from rda_core.analysis._common import as_statespace, dominant_states, sparse_basis
from rda_core.analysis.modes import MARGINAL_TOL

#: Relative rank tolerance of the staircase (AB01ND's TOL) on the balanced model.  Every
#: library plant has its rank decisions well inside [1e-8, 1e-6]; see ``rank_is_robust``.
STAIRCASE_TOL = 1e-7
#: Factor by which the tolerance is moved up and down to check that the rank is well determined.
ROBUSTNESS_FACTOR = 10.0
#: A rank is also well determined when every lost mode's PBH ratio is this factor below the
#: smallest PBH ratio of the modes kept (a clear gap between lost and kept).
SEPARATION = 1e3
#: Eigenvalues closer than this (relative to max(1, |lambda|)) are one repeated eigenvalue.
CLUSTER_TOL = 1e-6
#: Kept for compatibility: the PBH ratio below which a direction counts as lost.
PBH_TOL = STAIRCASE_TOL


@dataclass(frozen=True)
class LostMode:
    """One distinct uncontrollable (unobservable) eigenvalue.

    Attributes
    ----------
    eigenvalue : complex  [1/s] (of a complex pair, the member with Im >= 0)
    algebraic : int  states lost at this eigenvalue: its uncontrollable (unobservable) copies,
        with those of the conjugate for a complex pair (a simple complex pair counts 2)
    geometric : int  independent PBH directions lost (<= algebraic)
    states : tuple of str  states of the input-free (unseen) direction
    combinations : tuple of str  the directions as combinations of states, e.g. ``"v1 - v2"``
    pbh_ratio : float  smallest singular value of the PBH matrix, relative
    directions : ndarray (n, k)  basis of the direction(s) in the model's coordinates
    """

    eigenvalue: complex
    algebraic: int
    geometric: int
    states: tuple
    combinations: tuple
    pbh_ratio: float
    directions: np.ndarray = field(repr=False)

    # tuple-like access (eigenvalue, states, ratio), as the earlier PBH list was
    def __iter__(self):
        return iter((self.eigenvalue, self.states, self.pbh_ratio))

    def __getitem__(self, k):
        return (self.eigenvalue, self.states, self.pbh_ratio)[k]

    def __len__(self):
        return 3


@dataclass(frozen=True)
class PBHResult:
    """Controllability or observability of a linear model.

    Attributes
    ----------
    kind : str  "controllability" or "observability"
    n : int  number of states
    rank : int  dimension of the controllable (observable) subspace (staircase)
    full_rank : bool  rank == n
    failing : list of LostMode  the uncontrollable (unobservable) modes
    tol : float  relative rank tolerance used
    rank_is_robust : bool  the same rank at tol / ROBUSTNESS_FACTOR and tol * ROBUSTNESS_FACTOR, or
        the lost modes' PBH ratios at least SEPARATION below the kept modes' smallest (a clear gap)
    ranks_nearby : tuple of int  the ranks at tol / ROBUSTNESS_FACTOR and tol * ROBUSTNESS_FACTOR
    pbh_margin : float  smallest PBH ratio among the modes found controllable (observable):
        how close the nearest one is to losing rank (inf when there is none)
    weakest : complex or None  the eigenvalue where ``pbh_margin`` is reached
    gramian_singular_values : ndarray  of the asymptotically stable part's Gramian
    """

    kind: str
    n: int
    rank: int
    full_rank: bool
    failing: list
    tol: float
    rank_is_robust: bool
    ranks_nearby: tuple
    pbh_margin: float
    weakest: object
    gramian_singular_values: np.ndarray

    @property
    def summary(self):
        """One line: ``"controllable 4 of 5; uncontrollable: 0 (x)"``."""
        word = "controllable" if self.kind == "controllability" else "observable"
        text = f"{word} {self.rank} of {self.n}"
        if self.failing:
            neg = "uncontrollable" if self.kind == "controllability" else "unobservable"
            text += f"; {neg}: " + "; ".join(
                f"{_fmt(m.eigenvalue)}{f' x{m.algebraic}' if m.algebraic > 1 else ''} "
                f"({', '.join(m.combinations)})" for m in self.failing)
        return text


def _fmt(z):
    z = complex(z)
    return f"{z.real:.4g}{z.imag:+.4g}j" if abs(z.imag) > 0 else f"{z.real:.4g}"


def balance(A, B, C):
    """Balanced (A_b, B_b, C_b) and scaling d with A_b = D^-1 A D (SLICOT TB01ID)."""
    from slycot import tb01id
    n = A.shape[0]
    m, p = B.shape[1], C.shape[0]
    Bp = B if m else np.zeros((n, 1))
    Cp = C if p else np.zeros((1, n))
    _, Ab, Bb, Cb, d = tb01id(n, Bp.shape[1], Cp.shape[0], 0.0, A.copy(), Bp.copy(), Cp.copy(), job="A")
    return Ab, Bb[:, :m], Cb[:p], np.asarray(d, dtype=float)


def staircase(A, B, tol=STAIRCASE_TOL):
    """Orthogonal controllability staircase form (SLICOT AB01ND).

    Returns
    -------
    ncont : int  controllable dimension
    Z : ndarray (n, n)  orthogonal, Z' A Z = [[A_c, *], [0, A_u]], Z' B = [B_c; 0]
    Ac : ndarray (n, n)  Z' A Z
    """
    from slycot import ab01nd
    n, m = B.shape
    if n == 0:
        return 0, np.eye(0), np.zeros((0, 0))
    if m == 0 or not np.any(B):
        return 0, np.eye(n), A.copy()
    Ac, _, ncont, _, _, Z, _ = ab01nd(n, m, A.copy(), B.copy(), jobz="I", tol=tol)
    return int(ncont), np.asarray(Z), np.asarray(Ac)


def _clusters(values, tol=CLUSTER_TOL):
    """Groups of (nearly) equal eigenvalues: list of (mean, indices)."""
    groups = []
    for k, v in enumerate(values):
        for g in groups:
            c = np.mean(values[g])
            if abs(v - c) <= tol * max(1.0, abs(c)):
                g.append(k)
                break
        else:
            groups.append([k])
    return [(complex(np.mean(values[g])), g) for g in groups]


def _combination(vec, names, share=0.1, max_terms=8):
    """``"F_T1 - xhat_0"``: a real direction as a combination of its dominant states."""
    vec = np.real(vec)
    k = int(np.argmax(np.abs(vec)))
    v = vec / vec[k]
    order = [i for i in np.argsort(-np.abs(v)) if abs(v[i]) >= share]
    shown = sorted(order[:max_terms])
    if shown and v[shown[0]] < 0:
        v = -v  # a direction has no sign: lead with a positive term
    terms = []
    for i in shown:
        name, c = names[i], float(v[i])
        sign = "-" if c < 0 else "+"
        mag = "" if abs(abs(c) - 1) < 1e-9 else f"{abs(c):.3g} "
        terms.append((f"{sign} " if terms else ("-" if c < 0 else "")) + f"{mag}{name}")
    if len(order) > max_terms:
        terms.append(f"+ {len(order) - max_terms} more")
    return " ".join(terms)


def _selector(lam, tol):
    """Real-Schur ``sort`` callable selecting lam and its conjugate (scipy passes the real and
    imaginary parts as two arguments to a real Schur form's callable)."""
    def select(re, im):
        x = complex(re, im)
        return bool(abs(x - lam) <= tol or abs(x - lam.conjugate()) <= tol)
    return select


def _lost_modes(Ab, Mb, nc, Z, Ac, names, to_model, kind, tol):
    """Distinct eigenvalues of the lost block, with their PBH explanation and directions."""
    n = Ab.shape[0]
    if nc == n:
        return []
    Au = Ac[nc:, nc:]
    vals = np.linalg.eigvals(Au)
    stack = (lambda L: np.hstack([L, Mb])) if kind == "controllability" else (lambda L: np.vstack([L, Mb]))
    scale = max(np.linalg.norm(stack(Ab), 2), np.finfo(float).tiny)
    out = []
    for lam, _members in _clusters(vals):
        if lam.imag < -1e-12 * max(1.0, abs(lam)):
            continue
        if abs(lam.imag) <= CLUSTER_TOL * max(1.0, abs(lam)):
            lam = complex(lam.real, 0.0)
        ct_tol = CLUSTER_TOL * max(1.0, abs(lam))

        pick = _selector(lam, ct_tol)
        # invariant subspace of A_u' for this eigenvalue (and its conjugate): the lost directions
        T, U, k = schur(Au.T, sort=pick)
        W = U[:, :k]
        basis = to_model(Z[:, nc:] @ W)
        s = svdvals(stack(lam * np.eye(n) - Ab)) / scale
        s = np.sort(s)
        algebraic = int(k)  # states lost: copies of lambda, and of its conjugate for a complex pair
        geometric = int(min(algebraic, max(1, np.sum(s < tol))))
        # a complex pair is named by the real basis of its (2-dimensional per copy) subspace
        sb = sparse_basis(basis)
        vecs = [sb[:, j] for j in range(sb.shape[1])]
        norms = np.linalg.norm(basis, axis=1)
        out.append(LostMode(eigenvalue=lam, algebraic=algebraic, geometric=geometric,
                            states=dominant_states(norms, names),
                            combinations=tuple(_combination(v, names) for v in vecs),
                            pbh_ratio=float(s[0]), directions=basis))
    return out


def stable_part(A, B, C, tol=MARGINAL_TOL):
    """The asymptotically stable subsystem (A_s, B_s, C_s) by an ordered Schur form.

    A = U T U', T = [[T11, T12], [0, T22]] with the stable eigenvalues in T11; the
    Sylvester equation T11 X - X T22 + T12 = 0 block-diagonalises T.
    """
    T, U, k = schur(A, sort=lambda x: x.real < -tol)
    if k == 0:
        return None
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    X = solve_sylvester(T11, -T22, -T12) if k < A.shape[0] else np.zeros((k, 0))
    Bt = U.T @ B
    Ct = C @ U
    B_s = Bt[:k] - X @ Bt[k:]
    C_s = Ct[:, :k]
    return T11, B_s, C_s


def _gramian_sv(A, B, C, kind):
    part = stable_part(A, B, C)
    if part is None:
        return np.array([])
    As, Bs, Cs = part
    if kind == "controllability":
        W = solve_continuous_lyapunov(As, -Bs @ Bs.T)
    else:
        W = solve_continuous_lyapunov(As.T, -Cs.T @ Cs)
    return np.linalg.svd(W, compute_uv=False)


def _pbh_margin(Ab, Mb, lost, kind):
    """Smallest relative PBH singular value over the eigenvalues not lost."""
    n = Ab.shape[0]
    stack = (lambda L: np.hstack([L, Mb])) if kind == "controllability" else (lambda L: np.vstack([L, Mb]))
    scale = max(np.linalg.norm(stack(Ab), 2), np.finfo(float).tiny)
    lost_count = {}
    for m in lost:
        lost_count[m.eigenvalue] = m.geometric
    best, where = np.inf, None
    for lam, _members in _clusters(np.linalg.eigvals(Ab)):
        if lam.imag < 0:
            continue
        s = np.sort(svdvals(stack(lam * np.eye(n) - Ab)) / scale)
        skip = max((g for mu, g in lost_count.items() if abs(mu - lam) <= CLUSTER_TOL * max(1, abs(lam)) * 10),
                   default=0)
        if skip >= len(s):
            continue
        if s[skip] < best:
            best, where = float(s[skip]), lam
    return best, where


def _test(system, kind, tol):
    sys = as_statespace(system)
    tol = Arg.tolerance("tol", tol)
    A, B, C = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C))
    n = A.shape[0]
    names = tuple(sys.state_labels)
    if n == 0:
        return PBHResult(kind, 0, 0, True, [], tol, True, (0, 0), np.inf, None, np.array([]))
    Ab, Bb, Cb, d = balance(A, B, C)
    if kind == "controllability":
        Mb, pair = Bb, (Ab, Bb)
        to_model = lambda V: V / d[:, None] if V.ndim == 2 else V / d  # noqa: E731  left vectors: D^-1 q
    else:
        Mb, pair = Cb, (Ab.T, Cb.T)
        to_model = lambda V: V * d[:, None] if V.ndim == 2 else V * d  # noqa: E731  right vectors: D v
    nc, Z, Ac = staircase(*pair, tol=tol)
    nearby = (staircase(*pair, tol=tol / ROBUSTNESS_FACTOR)[0], staircase(*pair, tol=tol * ROBUSTNESS_FACTOR)[0])
    lost = _lost_modes(Ab, Mb, nc, Z, Ac, names, to_model, kind, tol)
    margin, weakest = _pbh_margin(Ab, Mb, lost, kind)
    worst_lost = max((m.pbh_ratio for m in lost), default=0.0)
    separated = bool(lost) and worst_lost * SEPARATION < margin
    return PBHResult(kind=kind, n=n, rank=nc, full_rank=nc == n, failing=lost, tol=tol,
                     rank_is_robust=(nearby[0] == nc == nearby[1]) or separated, ranks_nearby=nearby,
                     pbh_margin=margin, weakest=weakest, gramian_singular_values=_gramian_sv(A, B, C, kind))


def controllability(system, tol=STAIRCASE_TOL):
    """Controllable dimension (staircase, SLICOT AB01ND) and the uncontrollable modes.

    Parameters
    ----------
    system : StateSpace or Linearization
    tol : float
        Relative rank tolerance on the balanced model (see the module docstring),
        0 <= tol < 1.

    Returns
    -------
    PBHResult
    """
    return _test(system, "controllability", tol)


def observability(system, tol=STAIRCASE_TOL):
    """Observable dimension (staircase of the dual pair) and the unobservable modes.

    Parameters
    ----------
    system : StateSpace or Linearization
    tol : float
        Relative rank tolerance on the balanced model, 0 <= tol < 1.

    Returns
    -------
    PBHResult
    """
    return _test(system, "observability", tol)


def minimal_order(system, tol=STAIRCASE_TOL):
    """Order of the minimal realisation (python-control ``minreal``, SLICOT TB01PD, same tolerance)."""
    sys = as_statespace(system)
    tol = Arg.tolerance("tol", tol)
    if sys.nstates == 0:
        return 0
    return int(ct.minreal(sys, tol=tol, verbose=False).nstates)
