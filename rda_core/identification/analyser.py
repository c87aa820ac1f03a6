"""The frequency response analyser: sine correlation on any model of the protocol.

Method (the classical sine-correlation frequency response analyser)
-------------------------------------------------------------------
The chosen input is ``u(t) = u0 + A sin(omega t)`` (the other inputs held at
their operating values ``u0``); after ``N_s`` settling cycles the output
``y`` is correlated over ``N`` whole cycles, ``T_I = N 2 pi / omega``::

    a = 2 / (A T_I) int_{t0}^{t0+T_I} y(t) sin(omega t) dt
    b = 2 / (A T_I) int_{t0}^{t0+T_I} y(t) cos(omega t) dt,     G = a + j b

(``t0 = N_s 2 pi / omega``).  For ``y = |G| A sin(omega t + phi)`` this gives
``a = |G| cos phi``, ``b = |G| sin phi``.  With ``measured_input=True`` the
input actually applied (after the dead zone and the saturation) is
correlated the same way and ``G = (a_y + j b_y) / (a_u + j b_u)``.

Quadrature (our choice, of the two the issue allows)
----------------------------------------------------
The integrals are computed from a dense fixed-step output: ``M`` samples per
period (``samples_per_period``, default 256) at ``t_i = t0 + i T / M``,
``i = 0 .. N M - 1``, summed with equal weights ``T_I / (N M)``.  Over whole
periods this rule (the trapezoid rule of a periodic integrand) is *exact* for
every trigonometric polynomial whose harmonics are below ``M - 1`` times the
fundamental: a DC offset and the harmonics of a nonlinear output (2, 3, ...,
``M - 2``) are rejected exactly, and a linear system's steady sinusoid is
correlated without quadrature error.  What remains is the integration error
of the run itself, the transient left after the settling cycles, and for a
nonlinear output the aliasing of its harmonics ``M - 1``, ``M + 1``, ...
into the fundamental (a clipped sine's harmonics fall like ``1/k^2``: with
the default ``M = 256`` this is below about 1e-5 of the fundamental).

Integration (engines)
---------------------
* ``"batch"`` (default for every plant with compiled laws): all frequencies
  of the sweep in one compiled, parallel, fixed-step run
  (:mod:`rda_core.identification._kernel`): ETDRK4, exact on the blocks'
  diagonal linear part (thruster lags, diagonal damping), classical RK4 on
  the rest, with each frequency's own step ``h_k = T_k / (M m_k)``: at least
  ``MIN_STEPS_PER_PERIOD`` (1024) steps per period and ``h_k <= h_max``,
  ``h_max = min(max_step, 0.1 / rho)`` with ``rho`` the spectral radius of the
  non-diagonal part of the Jacobian at the operating point.  For a linear
  system the error of the response is then below 1e-7 (tested against the
  exact response to 1e-6).
* ``"solve_ivp"`` (plain user models without compiled laws, or on request):
  one :func:`scipy.integrate.solve_ivp` run per frequency (DOP853,
  ``rtol=1e-10`` by default), output at the same sample times.

Measurement options
-------------------
``noise``: white Gaussian noise of that standard deviation (output units) on
every output sample, from a seeded :class:`numpy.random.Generator`
(``seed``); its effect on ``a`` and ``b`` has the standard deviation
``noise * sqrt(2 / (M N)) / A`` (falls like ``1 / sqrt(N)``).
``quantization``: the measured output rounded to multiples of this step.
``input_noise``: noise on the measured input (``measured_input=True``).
``deadband`` (half-width) and ``saturation`` (``L`` for ``[-L, L]`` or
``(lo, hi)``): an actuator nonlinearity between the analyser and the model's
input (dead zone ``u - d sign(u)`` beyond ``d``, then clipping); the gain then
follows the describing function (:mod:`rda_core.identification.describing`).
``repeats``: independent noise realisations of the same run (measurement
noise does not change the dynamics, so repeats cost only the correlation);
the response is their mean, with per-point spread and 95 % intervals.
"""

import math
import time

import numpy as np

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError, SimulationCancelled, SimulationError
from rda_core.identification.describing import describing_function_numeric, nonlinearity
from rda_core.names import TAU_NAMES

#: fewest integration steps per period of the input (batch engine)
MIN_STEPS_PER_PERIOD = 1024
#: largest step of the batch engine [s] unless max_step says otherwise
DEFAULT_MAX_STEP = 0.1
#: largest accuracy ratio h * rho of the non-diagonal part (RK4 error ~ (h rho)^4 / 120)
STEP_RHO = 0.1
#: most frequencies, cycles, samples of a sweep and steps of one run
MAX_FREQUENCIES = 10_000
MAX_CYCLES = 100_000
MAX_SAMPLES = 50_000_000
MAX_TOTAL_STEPS = 5e9
#: |state| above this is divergence (as rda_core.simulation)
DIVERGENCE_LIMIT = 1e8
#: progress/cancel granularity of the batch engine
N_CHUNKS = 20
ENGINES = ("auto", "batch", "solve_ivp")


# ---------------------------------------------------------------------------- arguments
def _omega(omega):
    if Arg.is_real(omega):
        omega = [omega]
    raw = np.asarray(omega)
    if raw.dtype.kind not in "iuf":
        shown = np.asarray(omega, dtype=object).ravel()[:4]
        raise ConfigurationError(f"omega must hold numbers [rad/s], got {shown!r:.60}")
    w = raw.astype(float).reshape(-1)
    if w.size == 0:
        raise ConfigurationError("omega: give at least one frequency [rad/s]")
    if w.size > MAX_FREQUENCIES:
        raise ConfigurationError(f"omega: at most {MAX_FREQUENCIES} frequencies, got {w.size}")
    if not np.all(np.isfinite(w)):
        raise ConfigurationError(f"omega must be finite, got {w.tolist()!r:.80}")
    if np.any(w <= 0):
        raise ConfigurationError(f"omega must be > 0 rad/s, got {float(w[w <= 0][0]):g}")
    return w


def _saturation(saturation):
    if saturation is None:
        return -math.inf, math.inf
    if Arg.is_real(saturation):
        L = Arg.real("saturation", saturation, low=0.0, low_open=True)
        return -L, L
    arr = Arg.array("saturation", saturation).reshape(-1)
    if arr.shape != (2,) or not arr[0] < arr[1]:
        raise ConfigurationError(f"saturation must be a limit L > 0 or a pair (lo, hi) with lo < hi, "
                                 f"got {arr.tolist()}")
    return float(arr[0]), float(arr[1])


def _signal_map(plant):
    """Output names that are not states -> (key of Plant.outputs, column)."""
    states = set(plant.state_names)
    out = {}
    for i, n in enumerate(plant.command_source.input_names):
        out.setdefault(n, ("commands", i))
    if plant.actuators is not None:
        for i, n in enumerate(plant.actuators.output_names):
            out.setdefault(f"in_{n}" if n in states else n, ("inputs", i))
    if getattr(plant, "drive", None) is not None:
        for i, n in enumerate(plant.drive.output_names):
            out.setdefault(n, ("drive", i))
    if plant.wiring is not None and tuple(plant.vehicle.output_names) == TAU_NAMES:
        for i, n in enumerate(TAU_NAMES):
            out.setdefault(n, ("tau", i))
    return {k: v for k, v in out.items() if k not in states}


def measurable_outputs(plant):
    """The outputs :func:`frequency_response` can measure on a plant: its states, then its signals.

    Parameters
    ----------
    plant : rda_core.model.Plant  (e.g. ``rda.build_plant(vehicle)``)

    Returns
    -------
    list of str
    """
    return list(plant.state_names) + list(_signal_map(plant))


def _operating_point(plant, x0, u0):
    from rda_core.linear import _operating_point as op
    names = plant.input_names
    u_dict = None
    if isinstance(u0, dict):
        u_dict, u0 = u0, None
    xx, uu = op(plant, None if x0 is None else Arg.array("x0", x0, bound=1e9), None)
    if x0 is not None:
        xx = np.asarray(xx, dtype=float)
    if u0 is not None:
        uu = Arg.array("u0", u0, bound=1e9).reshape(-1)
        if uu.shape != (len(names),):
            raise ConfigurationError(f"u0 needs {len(names)} values ({', '.join(names)}), got {uu.shape[0]}")
    uu = np.array(uu, dtype=float)
    if u_dict is not None:
        for k, v in u_dict.items():
            if k not in names:
                raise ConfigurationError(f"u0: unknown input {k!r}; the model's inputs are {', '.join(names)}")
            uu[names.index(k)] = Arg.real(f"u0[{k!r}]", v)
    xx = np.array(xx, dtype=float)
    if not np.all(np.isfinite(xx)):
        raise ConfigurationError("x0 must be finite")
    return xx, uu


def _seed(seed):
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None or (isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)) and seed >= 0):
        return np.random.default_rng(seed)
    raise ConfigurationError(f"seed must be None, an integer >= 0 or a numpy Generator, got {seed!r:.40}")


# ---------------------------------------------------------------------------- result
class CorrelatorTrace:
    """The running correlator outputs of one point over its measured cycles.

    Attributes
    ----------
    t : ndarray  sample times [s] (from the start of the run)
    R, I : ndarray  ``2 / (A t') sum y sin``, ``2 / (A t') sum y cos`` up to each sample
        (``t'`` the time since the measurement started; at the end they are ``a`` and ``b``)
    y, u : ndarray  the measured output and input samples
    omega : float  [rad/s]
    """

    def __init__(self, t, R, I, y, u, omega):
        self.t, self.R, self.I, self.y, self.u, self.omega = t, R, I, y, u, omega


class FrequencyAnalysis:
    """What :func:`frequency_response` returns.

    Attributes
    ----------
    omega : ndarray (n,)  [rad/s]
    response : ndarray (n,) complex  the measured G(j omega) (mean over the repeats)
    samples : ndarray (repeats, n) complex  every repeat's G
    a, b : ndarray (repeats, n)  the output correlator integrals (divided by A)
    input_a, input_b : ndarray (repeats, n)  the same for the measured input
    describing_function : complex  N(A) of the analyser's dead zone/saturation at (u0, A) (1 without)
    gain_std, phase_std : ndarray (n,)  spread of one measurement over the repeats (phase in deg)
    gain_ci95, phase_ci95 : ndarray (n,)  half-widths of the 95 % interval of the mean (t distribution)
    x0, u0 : ndarray  operating point (plant state, plant inputs)
    plant : Plant  the model analysed
    input, output : str
    amplitude : float
    settle_cycles : ndarray (n,) int  settling cycles used per point
    cycles, samples_per_period : int
    step : ndarray (n,)  integration step per point [s] (batch engine; NaN for solve_ivp)
    engine : str
    wall_time : float  [s]
    outputs : ndarray (n, N M)  the noise-free output samples over the measured cycles
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __repr__(self):
        return (f"<FrequencyAnalysis {self.input} -> {self.output}: {len(self.omega)} frequencies "
                f"{self.omega.min():.3g}..{self.omega.max():.3g} rad/s, {self.engine}, {self.wall_time:.2f} s>")

    def __len__(self):
        return len(self.omega)

    @property
    def gain(self):
        return np.abs(self.response)

    @property
    def gain_db(self):
        return 20 * np.log10(np.abs(self.response))

    @property
    def phase(self):
        """Unwrapped phase [deg]."""
        return np.degrees(np.unwrap(np.angle(self.response)))

    @property
    def frd(self):
        """The measured response as a python-control ``FrequencyResponseData``."""
        import control as ct
        return ct.frd(self.response, self.omega, inputs=[self.input], outputs=[self.output],
                      name=f"measured_{self.input}_to_{self.output}".replace(" ", "_").replace(".", "_"))

    def trace(self, point=None):
        """The correlator traces R(t), I(t) of one point (default the one given as ``trace_point``)."""
        point = self.trace_point if point is None else point
        if point != self.trace_point:
            raise ConfigurationError(f"trace: the analysis kept the traces of point {self.trace_point} only "
                                     "(pass trace_point= to frequency_response)")
        return self._trace

    def to_dataframe(self):
        """omega, gain, gain [dB], phase [deg], a, b and the confidence columns."""
        import pandas as pd
        return pd.DataFrame({"omega [rad/s]": self.omega, "gain": self.gain, "gain [dB]": self.gain_db,
                             "phase [deg]": self.phase, "a": self.response.real, "b": self.response.imag,
                             "gain std": self.gain_std, "phase std [deg]": self.phase_std,
                             "gain ci95": self.gain_ci95, "phase ci95 [deg]": self.phase_ci95,
                             "settle cycles": self.settle_cycles})


# ---------------------------------------------------------------------------- analyser
def frequency_response(model, input, output, omega, amplitude, *, settle_cycles=5, cycles=10, u0=None, x0=None,
                       controller=None, actuators="default", current=None, measured_input=False, noise=0.0,
                       input_noise=0.0, quantization=0.0, saturation=None, deadband=0.0, sensor=None, seed=None,
                       repeats=1, settle_time=0.0, samples_per_period=256, engine="auto", max_step=None,
                       rtol=1e-10, trace_point=0, progress=None, cancel=None):
    """Measure a frequency response by sine correlation (see the module notes for the method).

    Parameters
    ----------
    model : model or Plant
        A vehicle (composed with its default thrusters, as :func:`rda_core.simulate`), a
        :class:`~rda_core.model.Plant` (with thrusters, a closed loop) or a plain user model.
    input : str
        One of the plant's ``input_names`` (``"c_T1"``; a closed loop's set point ``"x_d"``).
    output : str
        A state (``"u"``) or a signal of the run (``"X"``, a command, a thruster force).
    omega : array_like
        Frequencies [rad/s], > 0.
    amplitude : float
        A > 0, in the input's unit.
    settle_cycles, cycles : int
        N_s >= 0 settling cycles, N >= 1 measured cycles.
    u0, x0 : optional
        Operating point: plant inputs (array or ``{name: value}``) and initial state; default the
        vehicle's default scenario (as :func:`rda_core.linearize`).
    controller, actuators, current
        As :func:`rda_core.build_plant` when ``model`` is a vehicle.
    measured_input : bool
        Divide by the correlated measured input instead of A.
    noise, input_noise, quantization : float >= 0
    saturation : None, float or (lo, hi)
    deadband : float >= 0
    sensor : callable, optional
        ``sensor(y) -> y`` applied to the output samples (array) before noise, e.g. a sensor's map.
    seed : int, None or numpy Generator
    repeats : int >= 1
    settle_time : float >= 0
        Least settling time [s]: the settling cycles are raised to cover it (slow transients at
        high frequencies).
    samples_per_period : int
        M >= 8 (harmonics up to M - 2 are rejected exactly).
    engine : "auto", "batch" or "solve_ivp"
    max_step : float, optional
        Largest step of the batch engine [s] (default 0.1 s or 0.1 / rho).
    rtol : float
        Relative tolerance of the solve_ivp engine.
    trace_point : int
        Index of the frequency whose correlator traces are kept (:meth:`FrequencyAnalysis.trace`).
    progress : callable, optional  ``progress(fraction)``
    cancel : threading.Event, optional  raises :class:`~rda_core.errors.SimulationCancelled`

    Returns
    -------
    FrequencyAnalysis

    Raises
    ------
    ConfigurationError
        A bad argument (the message names it).
    SimulationError, SimulationCancelled
    """
    from rda_core.simulation import build_plant

    start = time.perf_counter()
    w = _omega(omega)
    amp = Arg.real("amplitude", amplitude, low=0.0, low_open=True)
    n_settle = Arg.count("settle_cycles", settle_cycles, 0, MAX_CYCLES)
    n_cyc = Arg.count("cycles", cycles, 1, MAX_CYCLES)
    M = Arg.count("samples_per_period", samples_per_period, 8, 100_000)
    noise = Arg.real("noise", noise, low=0.0)
    input_noise = Arg.real("input_noise", input_noise, low=0.0)
    quant = Arg.real("quantization", quantization, low=0.0)
    dead = Arg.real("deadband", deadband, low=0.0)
    lo, hi = _saturation(saturation)
    settle_time = Arg.real("settle_time", settle_time, low=0.0, unit="s")
    n_rep = Arg.count("repeats", repeats, 1, 100_000)
    trace_point = Arg.count("trace_point", trace_point, 0, len(w) - 1) if len(w) > 1 else \
        Arg.count("trace_point", trace_point, 0, 0)
    rtol = Arg.real("rtol", rtol, low=1e-14, high=0.1)
    if max_step is not None:
        max_step = Arg.real("max_step", max_step, low=0.0, low_open=True, unit="s")
    if not isinstance(engine, str) or engine not in ENGINES:
        raise ConfigurationError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r:.40}")
    if not isinstance(measured_input, (bool, np.bool_)):
        raise ConfigurationError(f"measured_input must be True or False, got {measured_input!r:.40}")
    if sensor is not None and not callable(sensor):
        raise ConfigurationError("sensor must be None or a callable y -> y")
    progress = Arg.callback("progress", progress)
    cancel = Arg.callback("cancel", cancel, "is_set")
    rng = _seed(seed)
    if M * n_cyc * len(w) > MAX_SAMPLES:
        raise ConfigurationError(f"cycles: {n_cyc} cycles x {M} samples x {len(w)} frequencies exceed "
                                 f"{MAX_SAMPLES:,} samples")

    plant = build_plant(model, controller, actuators, current)
    if not isinstance(input, str) or input not in plant.input_names:
        raise ConfigurationError(f"input: unknown input {input!r:.60}; the model's inputs are "
                                 f"{', '.join(plant.input_names)}")
    jin = plant.input_names.index(input)
    signals = _signal_map(plant)
    if not isinstance(output, str) or (output not in plant.state_names and output not in signals):
        raise ConfigurationError(f"output: unknown output {output!r:.60}; choose a state "
                                 f"({', '.join(plant.state_names)}) or a signal ({', '.join(signals)})")
    x0v, u0v = _operating_point(plant, x0, u0)
    if x0v.shape != (len(plant.state_names),):
        raise ConfigurationError(f"x0 needs {len(plant.state_names)} plant states, got {x0v.size}")
    if engine == "auto":
        engine = "batch" if plant.wiring is not None else "solve_ivp"
    if engine == "batch" and plant.wiring is None:
        raise ConfigurationError("engine: 'batch' needs a model with compiled laws (rda_core.laws); "
                                 "use engine='solve_ivp'")

    T = 2 * np.pi / w
    settle = np.maximum(n_settle, np.ceil(settle_time / T - 1e-9)).astype(np.int64)
    nm = n_cyc * M
    u0j = float(u0v[jin])
    if engine == "batch":
        REC, step = _run_batch(plant, w, T, settle, n_cyc, M, x0v, u0v, jin, amp, lo, hi, dead, max_step,
                               progress, cancel)
    else:
        REC = _run_solve_ivp(plant, w, T, settle, n_cyc, M, x0v, u0v, jin, amp, lo, hi, dead, rtol,
                             progress, cancel)
        step = np.full(len(w), np.nan)

    # sample times, the applied input and the output over the measured cycles
    idx = np.arange(nm)
    t_s = (settle[:, None] * M + idx[None, :]) * (T[:, None] / M)       # (K, NM)
    phase = (idx % M) * (2 * np.pi / M)                                   # omega t_i mod 2 pi, exactly
    s, c = np.sin(phase), np.cos(phase)
    u_applied = nonlinearity(u0j + amp * s, lo, hi, dead)                  # the same for every point
    Y = np.empty((len(w), nm))
    if output in plant.state_names:
        Y[:] = REC[:, :, plant.state_names.index(output)]
    else:
        key, col = signals[output]
        for k in range(len(w)):
            U = np.tile(u0v, (nm, 1))
            U[:, jin] = u_applied
            Y[k] = plant.outputs(t_s[k], REC[k], U)[key][:, col]
    if sensor is not None:
        Y = np.asarray(sensor(Y), dtype=float).reshape(len(w), nm)
    if not np.all(np.isfinite(Y)):
        raise SimulationError(f"output {output!r} is not finite over the measured cycles")

    A_s = np.empty((n_rep, len(w)))
    B_s = np.empty_like(A_s)
    Au = np.empty_like(A_s)
    Bu = np.empty_like(A_s)
    keep = None
    for r in range(n_rep):
        ym = Y + noise * rng.standard_normal(Y.shape) if noise > 0 else Y.copy()
        if quant > 0:
            ym = quant * np.round(ym / quant)
        um = np.broadcast_to(u_applied, Y.shape)
        if measured_input and input_noise > 0:
            um = um + input_noise * rng.standard_normal(Y.shape)
        A_s[r] = 2.0 / (amp * nm) * (ym @ s)
        B_s[r] = 2.0 / (amp * nm) * (ym @ c)
        Au[r] = 2.0 / (amp * nm) * (um @ s)
        Bu[r] = 2.0 / (amp * nm) * (um @ c)
        if r == 0:
            keep = (ym[trace_point].copy(), np.array(um[trace_point]))
    G = A_s + 1j * B_s
    if measured_input:
        den = Au + 1j * Bu
        if np.any(np.abs(den) < 1e-12):
            raise ConfigurationError("measured_input: the applied input has no fundamental (a dead band wider "
                                     "than the amplitude?)")
        G = G / den
    mean = G.mean(axis=0)
    gains = np.abs(G)
    phases = np.degrees(np.angle(G * np.conj(mean)[None, :]))            # about the mean, no wrap issue
    if n_rep > 1:
        from scipy.stats import t as student
        q = float(student.ppf(0.975, n_rep - 1))
        g_std, p_std = gains.std(axis=0, ddof=1), phases.std(axis=0, ddof=1)
        g_ci, p_ci = q * g_std / math.sqrt(n_rep), q * p_std / math.sqrt(n_rep)
    else:
        g_std = p_std = g_ci = p_ci = np.full(len(w), np.nan)

    # correlator traces of one point
    ym, um = keep
    k = trace_point
    n_run = np.arange(1, nm + 1)
    trace = CorrelatorTrace(t_s[k], 2.0 / (amp * n_run) * np.cumsum(ym * s),
                            2.0 / (amp * n_run) * np.cumsum(ym * c), ym, um, float(w[k]))
    if progress is not None:
        progress(1.0)
    return FrequencyAnalysis(
        omega=w, response=mean, samples=G, a=A_s, b=B_s, input_a=Au, input_b=Bu,
        describing_function=describing_function_numeric(u0j, amp, lo, hi, dead),
        gain_std=g_std, phase_std=p_std, gain_ci95=g_ci, phase_ci95=p_ci, x0=x0v, u0=u0v, plant=plant,
        input=input, output=output, amplitude=amp, settle_cycles=settle, cycles=n_cyc, samples_per_period=M,
        step=step, engine=engine, wall_time=time.perf_counter() - start, outputs=Y, trace_point=trace_point,
        _trace=trace, noise=noise, quantization=quant, saturation=(lo, hi), deadband=dead,
        measured_input=bool(measured_input), sensor=sensor)


# ---------------------------------------------------------------------------- engines
def _non_diagonal_rate(plant, x0, u0, lam):
    """Spectral radius of the Jacobian minus the diagonal part integrated exactly [1/s]."""
    from rda_core.linear import jacobians
    try:
        J, _ = jacobians(plant, x0, u0)
        ev = np.linalg.eigvals(np.asarray(J, dtype=float) - np.diag(lam))
        rho = float(np.max(np.abs(ev))) if ev.size else 0.0
    except (np.linalg.LinAlgError, ValueError, ArithmeticError):
        rho = 0.0
    return rho if math.isfinite(rho) else 0.0


def _bins(work, n_workers):
    """Greedy longest-first partition of the samples into workers of about equal work."""
    order = np.argsort(-work, kind="stable")
    loads = np.zeros(n_workers)
    lists = [[] for _ in range(n_workers)]
    for k in order:
        i = int(np.argmin(loads))
        lists[i].append(int(k))
        loads[i] += work[k]
    width = max(1, max(len(x) for x in lists))
    out = np.full((n_workers, width), -1, dtype=np.int64)
    for i, lst in enumerate(lists):
        out[i, :len(lst)] = lst
    return out


def _run_batch(plant, w, T, settle, n_cyc, M, x0, u0, jin, amp, lo, hi, dead, max_step, progress, cancel):
    import numba

    from rda_core.identification._kernel import etdrk4_coefficients, sweep_kernel

    lam = np.asarray(plant.stiff_rates, dtype=float)
    rho = _non_diagonal_rate(plant, x0, u0, lam)
    h_max = DEFAULT_MAX_STEP if max_step is None else max_step
    if rho > 0:
        h_max = min(h_max, STEP_RHO / rho)
    m = np.maximum(math.ceil(MIN_STEPS_PER_PERIOD / M), np.ceil(T / (M * h_max) - 1e-9)).astype(np.int64)
    h = T / (M * m)
    records = (settle + n_cyc) * M
    total = float(np.sum(records * m))
    if total > MAX_TOTAL_STEPS:
        raise ConfigurationError(f"omega: the sweep needs {total:.3g} integration steps (lowest frequency "
                                 f"{w.min():g} rad/s with a step of {h_max:.3g} s); RDA takes at most "
                                 f"{MAX_TOTAL_STEPS:g}: raise the lowest frequency or reduce the cycles")
    coef = np.ascontiguousarray(np.stack([etdrk4_coefficients(lam, hk) for hk in h]))
    kern = sweep_kernel(plant.wiring)
    pv, pa, pd, pc = (np.ascontiguousarray(p, dtype=float) for p in plant.parameters())
    K, n = len(w), len(x0)
    X = np.tile(x0, (K, 1))
    REC = np.empty((K, n_cyc * M, n))
    BAD = np.full(K, -1, dtype=np.int64)
    bins = _bins((records * m).astype(float), max(1, min(numba.get_num_threads(), K)))
    r0 = np.ascontiguousarray(u0, dtype=float)
    for chunk in range(N_CHUNKS):
        if cancel is not None and cancel.is_set():
            raise SimulationCancelled(f"frequency sweep cancelled at {100 * chunk / N_CHUNKS:.0f} %")
        j0 = (records * chunk) // N_CHUNKS
        j1 = (records * (chunk + 1)) // N_CHUNKS
        kern(bins, w, h, m, (settle * M).astype(np.int64), j0.astype(np.int64), j1.astype(np.int64), X, r0, jin,
             amp, lo, hi, dead, pv, pa, pd, pc, coef, DIVERGENCE_LIMIT, REC, BAD)
        if np.any(BAD >= 0):
            k = int(np.argmax(BAD >= 0))
            t_bad = float(BAD[k] * M * m[k] * h[k]) / M
            raise SimulationError(f"the run at omega = {w[k]:g} rad/s diverged before t = {t_bad:.4g} s "
                                  "(reduce amplitude or max_step)", t=t_bad)
        if progress is not None:
            progress(0.99 * (chunk + 1) / N_CHUNKS)
    return REC, h


def _run_solve_ivp(plant, w, T, settle, n_cyc, M, x0, u0, jin, amp, lo, hi, dead, rtol, progress, cancel):
    from scipy.integrate import solve_ivp

    from rda_core.identification.describing import nonlinearity_scalar

    kernel = plant.kernel()
    atol = np.asarray(plant.default_atol, dtype=float) * 1e-4
    REC = np.empty((len(w), n_cyc * M, len(x0)))
    base = np.ascontiguousarray(u0, dtype=float)
    u0j = float(base[jin])
    for k, wk in enumerate(w):
        if cancel is not None and cancel.is_set():
            raise SimulationCancelled(f"frequency sweep cancelled at omega = {wk:g} rad/s")
        r = base.copy()

        def fun(t, x, wk=wk, r=r):
            r[jin] = nonlinearity_scalar(u0j + amp * math.sin(wk * t), lo, hi, dead)
            return kernel(t, x, r)

        t_eval = (settle[k] * M + np.arange(n_cyc * M)) * (T[k] / M)
        t_end = float((settle[k] + n_cyc) * T[k])
        sol = solve_ivp(fun, (0.0, t_end), x0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol,
                        max_step=T[k] / 16)
        if sol.status < 0 or sol.y.shape[1] != len(t_eval):
            raise SimulationError(f"the run at omega = {wk:g} rad/s failed: {sol.message}")
        REC[k] = sol.y.T
        if not np.all(np.isfinite(REC[k])) or np.abs(REC[k]).max() > DIVERGENCE_LIMIT:
            raise SimulationError(f"the run at omega = {wk:g} rad/s diverged")
        if progress is not None:
            progress(0.99 * (k + 1) / len(w))
    return REC


__all__ = ["frequency_response", "FrequencyAnalysis", "CorrelatorTrace", "measurable_outputs", "MIN_STEPS_PER_PERIOD"]
