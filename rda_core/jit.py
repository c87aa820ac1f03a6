"""The two evaluators of every law: composed, compiled and cached plant kernels.

A law (:mod:`rda_core.laws`) is written once, for one sample.  This module
derives from it everything the rest of rda_core evaluates:

* the **single-state kernel** of a plant, ``rhs(t, x, r, pv, pa, pd, pc, dx, sig)``:
  the controller's, the thruster drive's, the actuators' and the vehicle's
  laws called in turn on one state (used by :func:`rda_core.simulate`, :func:`rda_core.linearize`
  and the app);
* the **batched kernel** ``rhs_batch`` (a parallel loop of the same ``rhs``
  over rows of states and parameter sets), the compiled fixed-step batched
  integrator ``integrate_batch`` (Monte Carlo, worst case, robust tuning),
  and ``signals`` (the non-state signals recomputed at the output times).

The wiring between blocks is the only generated code: a small Python
module, written from a template into the kernel cache directory
(:func:`cache_dir`), whose functions are compiled by numba with
``cache=True``, so a plant structure is compiled once per machine and loaded
(about 0.1-0.3 s) by every later process.  Its file name holds a hash of the
plant structure and of the source of every law, so a change to any law
compiles afresh (numba's own cache does not see changes in called functions).
Parameters (gains, masses, currents) are arguments, never compiled in: a new
gain or a perturbed vehicle reuses the compiled kernel.

Signal buffer ``sig`` of a plant: ``[commands (n_cmd), drive outputs (n_drv),
vehicle inputs (n_in, plus the 6 external forces of a vehicle with a
disturbance port), vehicle outputs (n_y)]``.  State vector: ``[vehicle,
actuators, drive, controller]``.  A *drive* (a thruster controller: shaft
speed, torque or power control) sits between the controller's thrust demands
and the actuators, and measures the actuators' states (its ``xv``).
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
import importlib.util
import math
import os
import sys
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

#: bump when the template below changes
_TEMPLATE_VERSION = "4"
_LAWS_DIR = Path(__file__).with_name("laws")
#: inside :func:`cached_only`: kernels not generated in the cache yet raise instead of compiling
_CACHED_ONLY = contextvars.ContextVar("rda_jit_cached_only", default=False)


def cache_dir() -> Path:
    """Directory of the generated kernel modules and numba's cache of them.

    ``$RDA_CACHE_DIR`` if set, else ``~/.cache/rda/kernels`` when writable,
    else ``<tmp>/rda-kernels-<uid>`` (a read-only container should set
    ``RDA_CACHE_DIR`` to a writable volume to keep the cache across restarts).
    """
    env = os.environ.get("RDA_CACHE_DIR")
    candidates = [Path(env)] if env else []
    candidates += [Path.home() / ".cache" / "rda" / "kernels",
                   Path(tempfile.gettempdir()) / f"rda-kernels-{os.getuid() if hasattr(os, 'getuid') else 0}"]
    for path in candidates:
        try:
            path.mkdir(parents=True, exist_ok=True)
            probe = path / ".write-test"
            probe.write_text("")
            probe.unlink()
            return path
        except OSError:
            continue
    from rda_core.errors import ConfigurationError
    raise ConfigurationError("no writable directory for compiled kernels: set RDA_CACHE_DIR")


@lru_cache(maxsize=1)
def _laws_digest():
    h = hashlib.sha256()
    for f in sorted(_LAWS_DIR.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class Wiring:
    """The structure of a plant (what the compiled kernel depends on; parameters are not part of it).

    Attributes
    ----------
    vehicle : str
        Law of the vehicle, ``"module:function"``.
    nv, n_in, ny : int
        Vehicle states, inputs (forces or commands) and outputs.
    port : bool
        The vehicle takes 6 external body forces after its inputs.
    actuators : str or None
    na : int
        Actuator states.
    drive : str or None
        Law of the thruster drive (thruster controller).
    nd, n_drv : int
        Drive states and outputs (the actuators' inputs).
    controller : str or None
    nc, n_sp : int
        Controller states and set-point length.
    n_cmd : int
        Commands (controller outputs, actuator inputs).
    external : bool
        The plant input ends with 6 external body forces [N, N m] (a
        disturbance evaluated by the caller).
    """

    vehicle: str
    nv: int
    n_in: int
    ny: int
    port: bool
    actuators: str | None
    na: int
    drive: str | None
    nd: int
    n_drv: int
    controller: str | None
    nc: int
    n_sp: int
    n_cmd: int
    external: bool

    @property
    def n_states(self):
        return self.nv + self.na + self.nd + self.nc

    @property
    def n_r(self):
        """Length of the plant input ``r``."""
        base = self.n_sp if self.controller else self.n_cmd
        return base + (6 if self.external else 0)

    @property
    def n_sig(self):
        return self.n_cmd + self.n_drv + self.n_in + (6 if self.port else 0) + self.ny

    def slices(self):
        """Signal slices: commands, drive outputs, vehicle inputs, vehicle outputs."""
        i0 = self.n_cmd + self.n_drv
        i1 = i0 + self.n_in + (6 if self.port else 0)
        return (slice(0, self.n_cmd), slice(self.n_cmd, i0), slice(i0, i0 + self.n_in),
                slice(i1, i1 + self.ny))


def _import_line(ref, alias):
    module, func = ref.split(":")
    return f"from {module} import {func} as {alias}"


def _source(w):
    """The wiring module of a plant structure."""
    nv, na, nd, nc = w.nv, w.na, w.nd, w.nc
    a0, a1 = nv, nv + na
    d0, d1 = a1, a1 + nd
    c0, c1 = d1, d1 + nc
    k0, k1 = w.n_cmd, w.n_cmd + w.n_drv          # drive outputs
    i0 = k1
    i1 = i0 + w.n_in + (6 if w.port else 0)
    y0, y1 = i1, i1 + w.ny
    r_ext = (w.n_sp if w.controller else w.n_cmd)
    L = ["# generated by rda_core.jit: the wiring of one plant structure (do not edit)",
         "import numpy as np", "from numba import njit, prange", _import_line(w.vehicle, "vehicle_law")]
    for ref, alias in ((w.actuators, "actuator_law"), (w.drive, "drive_law"), (w.controller, "controller_law")):
        if ref:
            L.append(_import_line(ref, alias))
    # the vehicle's states are x[0:nv]: laws read only the first nv entries of xv, so x itself is passed
    # (no view is made), and the vehicle writes dx[0:nv] of the whole dx
    L += ["", "", "@njit(cache=True)", "def rhs(t, x, r, pv, pa, pd, pc, dx, sig):", "    xv = x"]
    if w.controller:
        L.append(f"    controller_law(t, x[{c0}:{c1}], r, xv, pc, dx[{c0}:{c1}], sig[0:{w.n_cmd}])")
    else:
        L.append(f"    sig[0:{w.n_cmd}] = r[0:{w.n_cmd}]")
    act_in = f"sig[0:{w.n_cmd}]"
    if w.drive:
        L.append(f"    drive_law(t, x[{d0}:{d1}], sig[0:{w.n_cmd}], x[{a0}:{a1}], pd, dx[{d0}:{d1}], sig[{k0}:{k1}])")
        act_in = f"sig[{k0}:{k1}]"
    if w.actuators:
        L.append(f"    actuator_law(t, x[{a0}:{a1}], {act_in}, xv, pa, dx[{a0}:{a1}], sig[{i0}:{i0 + w.n_in}])")
    else:
        L.append(f"    sig[{i0}:{i0 + w.n_in}] = {act_in}")
    if w.port:
        src = f"r[{r_ext}:{r_ext + 6}]" if w.external else "0.0"
        L.append(f"    sig[{i0 + w.n_in}:{i1}] = {src}")
    L.append(f"    vehicle_law(t, x, sig[{i0}:{i1}], x, pv, dx, sig[{y0}:{y1}])")
    L += ["", "", "@njit(cache=True)", "def _row(a, k):", "    return a[k] if a.shape[0] > 1 else a[0]", "",
          "", "@njit(cache=True, parallel=True)",
          "def rhs_batch(t, X, R, PV, PA, PD, PC, DX, SIG):",
          "    for k in prange(X.shape[0]):",
          "        rhs(t, X[k], _row(R, k), _row(PV, k), _row(PA, k), _row(PD, k), _row(PC, k), DX[k], SIG[k])",
          "", "", "@njit(cache=True)",
          "def signals(t, X, R, pv, pa, pd, pc, SIG):",
          f"    dx = np.empty({w.n_states})",
          "    for k in range(X.shape[0]):",
          "        rhs(t[k], X[k], _row(R, k), pv, pa, pd, pc, dx, SIG[k])",
          "", "", "@njit(cache=True, parallel=True)",
          "def integrate_batch(t_out, m, X0, R, PV, PA, PD, PC, coef, lo, hi, limit, OUT, SAT, BAD):",
          "    # fixed-step ETDRK4 (Cox & Matthews 2002) per sample; states with a zero linear rate get RK4",
          "    # x' = lam x + N(x): the blocks' diagonal linear part lam is integrated exactly",
          "    E, E2, Q, f1, f2, f3, lam = coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6]",
          "    h = (t_out[1] - t_out[0]) / m",
          f"    n = {w.n_states}",
          "    for k in prange(X0.shape[0]):",
          "        r, pv, pa, pd, pc = _row(R, k), _row(PV, k), _row(PA, k), _row(PD, k), _row(PC, k)",
          "        x = X0[k].copy()",
          f"        sig = np.empty({w.n_sig})",
          "        Nu = np.empty(n); Na = np.empty(n); Nb = np.empty(n); Nc = np.empty(n)",
          "        a = np.empty(n); b = np.empty(n); c = np.empty(n)",
          "        OUT[k, 0] = x",
          "        t = t_out[0]",
          "        for j in range(1, t_out.shape[0]):",
          "            if BAD[k] >= 0:",
          "                OUT[k, j] = np.nan",
          "                continue",
          "            for s in range(m):",
          "                rhs(t, x, r, pv, pa, pd, pc, Nu, sig)",
          "                Nu -= lam * x",
          f"                for i in range({w.n_cmd}):",
          "                    if sig[i] < lo[i] - 1e-9 or sig[i] > hi[i] + 1e-9:",
          "                        SAT[k] += h",
          "                        break",
          "                a[:] = E2 * x + Q * Nu",
          "                rhs(t + h / 2, a, r, pv, pa, pd, pc, Na, sig)",
          "                Na -= lam * a",
          "                b[:] = E2 * x + Q * Na",
          "                rhs(t + h / 2, b, r, pv, pa, pd, pc, Nb, sig)",
          "                Nb -= lam * b",
          "                c[:] = E2 * a + Q * (2 * Nb - Nu)",
          "                rhs(t + h, c, r, pv, pa, pd, pc, Nc, sig)",
          "                Nc -= lam * c",
          "                x[:] = E * x + f1 * Nu + 2 * f2 * (Na + Nb) + f3 * Nc",
          "                t += h",
          "            t = t_out[j]",
          "            OUT[k, j] = x",
          "            for i in range(n):",
          "                if not (abs(x[i]) <= limit):",
          "                    BAD[k] = j",
          "                    break",
          ""]
    return "\n".join(L)


@lru_cache(maxsize=64)
def plant_kernels(wiring: Wiring):
    """The compiled kernel module of a plant structure (generated and compiled on first use).

    Parameters
    ----------
    wiring : Wiring

    Returns
    -------
    module
        With ``rhs``, ``rhs_batch``, ``signals`` and ``integrate_batch``.
    """
    return compiled_module(_source(wiring), "plant")


@lru_cache(maxsize=64)
def plant_jacobian(wiring: Wiring):
    """The compiled forward-difference Jacobian of a plant's ``rhs``: ``jacobian(t, x, r, pv, pa, pd, pc, J)``.

    Column j is ``(rhs(x + h_j e_j) - rhs(x)) / h_j`` with ``h_j = sqrt(eps) max(|x_j|, 1)``
    (the plant input ``r`` held fixed), all n + 1 evaluations in one compiled call: the
    implicit solvers' Newton matrix without n calls back into Python (see
    :func:`rda_core.simulate`).  A separate module importing the plant module's ``rhs``.
    """
    plant = plant_kernels(wiring)
    n = wiring.n_states
    src = "\n".join([
        "# generated by rda_core.jit: the forward-difference Jacobian of one plant structure (do not edit)",
        "import numpy as np", "from numba import njit", f"from {plant.__name__} import rhs", "", "",
        "@njit(cache=True)", "def jacobian(t, x, r, pv, pa, pd, pc, J):",
        f"    sig = np.empty({wiring.n_sig})", f"    f0 = np.empty({n})", f"    f1 = np.empty({n})",
        "    xp = x.copy()", "    rhs(t, x, r, pv, pa, pd, pc, f0, sig)", f"    for j in range({n}):",
        "        xp[j] = x[j] + 1.4901161193847656e-08 * max(abs(x[j]), 1.0)",
        "        h = xp[j] - x[j]", "        rhs(t, xp, r, pv, pa, pd, pc, f1, sig)",
        f"        for i in range({n}):", "            J[i, j] = (f1[i] - f0[i]) / h", "        xp[j] = x[j]", ""])
    return compiled_module(src, "jacobian").jacobian


@lru_cache(maxsize=64)
def block_batch(law: str):
    """A parallel loop of one law over rows: ``batch(t, X, U, XV, P, DX, Y)`` (the batched evaluator of a block)."""
    src = "\n".join([
        "# generated by rda_core.jit: the batched evaluator of one law (do not edit)",
        "from numba import njit, prange", _import_line(law, "law"), "", "",
        "@njit(cache=True)", "def _row(a, k):", "    return a[k] if a.shape[0] > 1 else a[0]", "", "",
        "@njit(cache=True, parallel=True)", "def batch(t, X, U, XV, P, DX, Y):",
        "    for k in prange(DX.shape[0]):",
        "        law(t, _row(X, k), _row(U, k), _row(XV, k), _row(P, k), DX[k], Y[k])", ""])
    return compiled_module(src, "block").batch


@lru_cache(maxsize=64)
def chained_law(first: str, n_x1: int, n_y1: int, second: str) -> str:
    """A law that feeds one block's output to another's input, as ``"module:function"``.

    ``first`` (e.g. guidance: vehicle states -> set point) runs on ``x[:n_x1]`` and
    writes its ``n_y1`` outputs; ``second`` (e.g. a controller) runs on the rest of x
    with those outputs as its input.  Both see the same vehicle states ``xv``.  The
    pair is a block of the protocol like any other; its parameter vector is
    :func:`chained_parameters` ``(p1, p2) = [len(p1), p1, p2]``, so the split is read
    at run time and one compiled law serves parameter vectors of any length.
    """
    src = "\n".join([
        "# generated by rda_core.jit: two laws in series (do not edit)",
        "import numpy as np", "from numba import njit", _import_line(first, "first"),
        _import_line(second, "second"), "", "",
        "@njit(cache=True)", "def law(t, x, u, xv, p, dx, y):",
        f"    mid = np.empty({n_y1})",
        "    k = int(p[0])",
        f"    first(t, x[:{n_x1}], u, xv, p[1:1 + k], dx[:{n_x1}], mid)",
        f"    second(t, x[{n_x1}:], mid, xv, p[1 + k:], dx[{n_x1}:], y)", ""])
    module = compiled_module(src, "chain")
    return f"{module.__name__}:law"


def chained_parameters(p1: ArrayLike, p2: ArrayLike) -> np.ndarray:
    """The parameter vector of a :func:`chained_law`: ``[len(p1), p1, p2]``."""
    p1, p2 = np.asarray(p1, dtype=float).ravel(), np.asarray(p2, dtype=float).ravel()
    return np.concatenate([[float(len(p1))], p1, p2])


def law_function(law: str):
    """The single-sample law ``"module:function"`` with the block signature, compiled and disk-cached.

    Laws themselves are compiled without numba's cache (it cannot see a change
    in a called function); this thin generated wrapper is cached under the
    laws' digest, so a process loads it instead of compiling the law.
    """
    return cached_function(law, "t, x, u, xv, p, dx, y")


@lru_cache(maxsize=256)
def cached_function(ref: str, arguments: str):
    """A disk-cached compiled wrapper of any function of :mod:`rda_core.laws`.

    Parameters
    ----------
    ref : str
        ``"module:function"``.
    arguments : str
        Its argument list, e.g. ``"p, eta, nu, tau, out"``.
    """
    src = "\n".join([
        "# generated by rda_core.jit: a cached entry point of one law (do not edit)",
        "from numba import njit", _import_line(ref, "target"), "", "",
        "@njit(cache=True)", f"def entry({arguments}):", f"    return target({arguments})", ""])
    return compiled_module(src, "entry").entry


@contextlib.contextmanager
def cached_only():
    """Within this block, only kernels already generated in the cache directory are loaded.

    A kernel whose module is not in :func:`cache_dir` yet raises
    :class:`~rda_core.errors.KernelNotCachedError` instead of being generated and
    compiled (seconds per plant structure).  The app's job runner warms its worker
    processes this way: it loads what earlier processes compiled and leaves a
    new plant to the first job that needs it.  The setting is per thread (and per
    asyncio task); the block restores the previous one.

    Examples
    --------
    >>> import rda_core as rda
    >>> from rda_core import jit
    >>> from rda_core.errors import KernelNotCachedError
    >>> with jit.cached_only():
    ...     try:
    ...         result = rda.simulate(rda.vehicles.load("rrc_rov2"), 0.1, inputs=[0.0] * 4)
    ...     except KernelNotCachedError:
    ...         result = None  # not compiled yet: a later run outside the block compiles it
    """
    token = _CACHED_ONLY.set(True)
    try:
        yield
    finally:
        _CACHED_ONLY.reset(token)


def compiled_module(source: str, kind: str):
    """Import generated kernel ``source`` (a module of ``@njit(cache=True)`` functions) from the cache directory.

    Raises
    ------
    KernelNotCachedError
        Inside :func:`cached_only`, when the module has not been generated in the cache yet.
    """
    digest = hashlib.sha256((_TEMPLATE_VERSION + _laws_digest() + source).encode()).hexdigest()[:20]
    name = f"rda_{kind}_{digest}"
    if name in sys.modules:
        return sys.modules[name]
    path = cache_dir() / f"{name}.py"
    if not path.exists():
        if _CACHED_ONLY.get():
            from rda_core.errors import KernelNotCachedError
            raise KernelNotCachedError(name)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def phi_functions(z: ArrayLike) -> list[np.ndarray]:
    """phi_1, phi_2, phi_3 of z (arrays) for exponential integrators.

    ``phi_1 = (e^z - 1)/z``, ``phi_2 = (e^z - 1 - z)/z^2``, ``phi_3 = (e^z - 1 - z - z^2/2)/z^3``:
    the closed forms for ``|z| >= 0.5``, their Taylor series below (the closed forms lose
    every digit to cancellation as z -> 0).
    """
    z = np.asarray(z, dtype=float)
    small = np.abs(z) < 0.5
    zs = np.where(small, z, 0.0)
    zb = np.where(small, 1.0, z)
    ez = np.exp(zb)
    direct = ((ez - 1) / zb, (ez - 1 - zb) / zb ** 2, (ez - 1 - zb - zb ** 2 / 2) / zb ** 3)
    out = []
    for k, d in zip((1, 2, 3), direct):
        series = sum(zs ** j / math.factorial(j + k) for j in range(24))
        out.append(np.where(small, series, d))
    return out


def etdrk4_coefficients(lam: ArrayLike, h: float) -> np.ndarray:
    """Cox-Matthews ETDRK4 coefficients per state for the diagonal linear part ``lam`` [1/s].

    Returns the rows ``E, E2, Q, f1, f2, f3, lam`` (7, n) with ``f1 = h (phi1 - 3 phi2 + 4 phi3)``,
    ``f2 = h (phi2 - 2 phi3)``, ``f3 = h (4 phi3 - phi2)``, ``Q = h/2 phi1(z/2)``, ``z = lam h``
    (:func:`phi_functions`, accurate for every z).  States with ``lam = 0`` get the classical RK4
    weights (Q = h/2, f1 = f2 = f3 = h/6).
    """
    lam = np.asarray(lam, dtype=float)
    z = lam * h
    p1, p2, p3 = phi_functions(z)
    q1, _, _ = phi_functions(z / 2)
    return np.array([np.exp(z), np.exp(z / 2), h / 2 * q1, h * (p1 - 3 * p2 + 4 * p3), h * (p2 - 2 * p3),
                     h * (4 * p3 - p2), lam])


__all__ = ["Wiring", "plant_kernels", "plant_jacobian", "block_batch", "law_function", "cached_function",
           "compiled_module",
           "chained_law", "chained_parameters", "cache_dir", "phi_functions",
           "etdrk4_coefficients"]

