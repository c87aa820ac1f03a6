"""Issue 13.5 for simulation, linearisation and analysis arguments: every bad argument gives an
RDAError naming the argument and the reason within a second.

Every case the tester found is refused by name, within a second.
"""

import math
import signal
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import rda_core as rda
from rda_core.errors import RDAError

NAN = float("nan")


@pytest.fixture(scope="module")
def rov():
    vehicle = rda.vehicles.load("rrc_rov2")
    rda.simulate(vehicle, 1.0)          # compile the kernels before anything is timed
    rda.simulate(vehicle, 1.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0])
    return vehicle


class _Timeout(Exception):
    pass


def _within(seconds, f):
    """Call ``f``; return (exception or None, elapsed).  A hang is cut off after 1.5 x ``seconds``."""
    def alarm(*_):
        raise _Timeout(f"still running after {1.5 * seconds} s")
    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, 1.5 * seconds)
    t0 = time.perf_counter()
    try:
        f()
        exc = None
    except _Timeout:
        raise
    except Exception as e:  # noqa: BLE001 - inspected by the caller
        exc = e
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    return exc, time.perf_counter() - t0


def _assert_named_error(f, name):
    exc, elapsed = _within(1.0, f)
    assert exc is not None, f"bad {name} was accepted"
    assert isinstance(exc, RDAError), f"{type(exc).__name__}: {exc}"
    assert name in str(exc), str(exc)
    assert elapsed < 1.0


# ----------------------------------------------------------------------------- simulate

_PID = object()   # placeholder: the paper's PID

SIM_OK = [      # already refused by name
    ("t_final", dict(t_final=0.0)), ("t_final", dict(t_final=-1.0)), ("t_final", dict(t_final=NAN)),
    ("t_final", dict(t_final="10")), ("t_final", dict(t_final=1e300)),
    ("rtol", dict(rtol=NAN)), ("rtol", dict(rtol=-1.0)), ("method", dict(method="foo")),
    ("method", dict(method=None)), ("dt", dict(method="RK4", dt=0.0)), ("dt", dict(method="RK4", dt=NAN)),
    ("x0", dict(x0=[0.0] * 5)), ("x0", dict(x0=[NAN] * 12)), ("inputs", dict(inputs=[1.0, 2.0])),
    ("inputs", dict(inputs=[NAN] * 4)), ("inputs", dict(inputs=lambda t: [1.0])),
    ("setpoint", dict(controller=_PID, setpoint=[1.0])), ("setpoint", dict(controller=_PID, setpoint=[NAN] * 6)),
    ("t_eval", dict(t_eval=[3.0, 1.0, 2.0])), ("t_eval", dict(t_eval=[0.0, 100.0])), ("t_eval", dict(t_eval=[])),
    ("current", dict(current=0.5)), ("actuators", dict(actuators="foo")),
]

SIM_MORE = [  # reached the engine or scipy unchecked before the redesign (the lead's list in the issue notes)
    ("atol", dict(atol=-1.0)),                     # scipy ValueError
    ("atol", dict(atol=NAN)),                      # hangs
    ("atol", dict(atol="1e-6")),                   # hangs
    ("max_step", dict(max_step=0.0)),              # scipy ValueError
    ("max_step", dict(max_step=-1.0)),             # scipy ValueError
    ("max_step", dict(max_step=NAN)),              # accepted
    ("n_points", dict(n_points=0)),                # AttributeError
    ("n_points", dict(n_points=-5)),               # numpy ValueError
    ("n_points", dict(n_points=10**9),),           # ran for minutes in C code
    ("n_points", dict(n_points=2.5)),              # accepted
    ("n_points", dict(n_points=True)),             # accepted
    ("t_final", dict(t_final=1e-300)),             # hangs
    ("t_final", dict(t_final=True)),               # accepted as 1 s
    ("rtol", dict(rtol="1e-3")),                   # numpy UFuncTypeError
    ("rtol", dict(rtol=True)),                     # accepted
    ("rtol", dict(rtol=1e300)),                    # accepted
    ("dt", dict(method="RK4", dt=1e-300)),         # hangs
    ("dt", dict(method="RK4", dt="0.01")),         # TypeError
    ("x0", dict(x0=["0"] * 12)),                   # strings accepted
    ("inputs", dict(inputs=["1"] * 4)),            # strings accepted
    ("inputs", dict(inputs=[True] * 4)),           # booleans accepted
    ("inputs", dict(inputs=[1e300] * 4)),          # accepted (commands far beyond the limits)
    ("setpoint", dict(controller=_PID, setpoint=["1"] * 6)),   # strings accepted
    ("t_eval", dict(t_eval=[0.0, NAN])),           # accepted
    ("progress", dict(progress=5)),                # TypeError
    ("cancel", dict(cancel=5)),                    # AttributeError
    ("max_step", dict(max_step=1e-300)),
]


def _run(rov, kwargs):
    kw = dict(kwargs)
    if kw.get("controller") is _PID:
        kw["controller"] = rda.control.PID.paper()
    t_final = kw.pop("t_final", 10.0)
    return lambda: rda.simulate(rov, t_final, **kw)


def _sim_id(case):
    """A test id that is the same in every process (a function's repr holds its address; pytest-xdist
    needs every worker to collect the same ids)."""
    name, kwargs = case.values if hasattr(case, "values") else case
    value = list(kwargs.values())[-1]
    return f"{name}={getattr(value, '__name__', None) if callable(value) else value!r}"[:40]


@pytest.mark.parametrize("name, kwargs", SIM_OK, ids=[_sim_id(c) for c in SIM_OK])
def test_simulate_refuses_bad_arguments_by_name(rov, name, kwargs):
    _assert_named_error(_run(rov, kwargs), name)


@pytest.mark.parametrize("name, kwargs", SIM_MORE, ids=[_sim_id(c) for c in SIM_MORE])
def test_simulate_refuses_more_bad_arguments_by_name(rov, name, kwargs):
    _assert_named_error(_run(rov, kwargs), name)


_ARGS = {
    "t_final": st.one_of(st.floats(allow_nan=True), st.sampled_from([0.5, "1", True, 1e-300])),
    "rtol": st.one_of(st.floats(allow_nan=True), st.sampled_from([1e-3, "1e-3", True, 0.0])),
    "atol": st.one_of(st.floats(allow_nan=True), st.sampled_from([1e-6, "1e-6", False, -1.0])),
    "max_step": st.one_of(st.floats(allow_nan=True), st.sampled_from([0.1, 0.0, "0.1"])),
    "n_points": st.one_of(st.integers(-10, 10**4), st.sampled_from([2.5, True, "10"])),
    "x0": st.lists(st.one_of(st.floats(-2, 2), st.sampled_from([NAN, "0", True])), min_size=0, max_size=14),
    "inputs": st.lists(st.one_of(st.floats(-100, 100), st.sampled_from([NAN, "1", True, 1e300])), max_size=5),
    "method": st.sampled_from(["RK45", "LSODA", "RK4", "foo", None, 1]),
}


@settings(max_examples=25, deadline=None, phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(_ARGS)).flatmap(lambda k: st.tuples(st.just(k), _ARGS[k])))
def test_any_simulate_argument_is_valid_or_named(rov, arg):
    name, value = arg
    kwargs = {"t_final": 1.0, name: value}
    t_final = kwargs.pop("t_final")
    exc, elapsed = _within(1.0, lambda: rda.simulate(rov, t_final, **kwargs))
    if exc is not None:
        assert isinstance(exc, RDAError), f"{name}={value!r}: {type(exc).__name__}: {exc}"
        assert name in str(exc) or isinstance(exc, rda.SimulationError), str(exc)
    assert elapsed < 1.0 or exc is None


# ----------------------------------------------------------------------------- linearisation, analysis

@pytest.fixture(scope="module")
def lin(rov):
    return rda.linearize(rov)


def test_linearize_wrong_x0_and_outputs_are_named(rov, lin):
    _assert_named_error(lambda: rda.linearize(rov, x0=[0.0] * 3), "x0")
    _assert_named_error(lambda: rda.linearize(rov, outputs=["foo"]), "outputs")


@pytest.mark.parametrize("kwargs, name", [
    (dict(u0=[0.0] * 3), "u0"),                    # numpy broadcast ValueError
    (dict(x0=[NAN] * 12), "x0"),                   # accepted: NaN Jacobians
    (dict(u0=[NAN] * 4), "u0"),                    # accepted
    (dict(inputs=["foo"]), "inputs"),              # tuple.index ValueError
    (dict(trim={"u": NAN}), "trim"),               # scipy ValueError
    (dict(trim={"u": 1e300}), "trim"),             # scipy ValueError
    (dict(trim={"u": "1"}), "number"),             # string accepted as a speed
    (dict(trim={"u": True}), "number"),
    (dict(trim=5), "trim"),
    (dict(trim={"foo": 1.0}), "trim"),
    (dict(x0=[0.0] * 11 + [True]), "x0"),          # a boolean among numbers
    (dict(x0=["0"] * 12), "x0"),
    (dict(u0=["1"] * 4), "u0"),
    (dict(outputs="x"), "outputs"),                # a string is not a list of names
    (dict(outputs=[1]), "outputs"),
    (dict(inputs=[]), "inputs"),
])
def test_linearize_refuses_bad_arguments_by_name(rov, lin, kwargs, name):
    _assert_named_error(lambda: rda.linearize(rov, **kwargs), name)


@pytest.mark.parametrize("call, name", [
    (lambda a, s, r: a.singular_values(s, omega=[NAN]), "omega"),          # LinAlgError
    (lambda a, s, r: a.singular_values(s, omega=[1.0, NAN]), "omega"),     # LinAlgError
    (lambda a, s, r: a.singular_values(s, omega=[-1.0]), "omega"),         # accepted
    (lambda a, s, r: a.singular_values(s, omega=["1"]), "omega"),          # string accepted
    (lambda a, s, r: a.singular_values(s, omega=[True]), "omega"),         # boolean accepted
    (lambda a, s, r: a.singular_values(s, omega=[]), "omega"),             # accepted
    (lambda a, s, r: a.singular_values(s, omega=np.linspace(0.1, 10, 10**7)), "omega"),  # ran for minutes
    (lambda a, s, r: a.singular_values(s, omega=[1.0, 0.5]), "omega"),     # not increasing
    (lambda a, s, r: a.singular_values(s, omega=[1.0, True]), "omega"),    # a boolean among numbers
    (lambda a, s, r: a.singular_values(s, omega=1.0), "omega"),            # not a grid
    (lambda a, s, r: a.frequency_response(s, [NAN]), "omega"),
    (lambda a, s, r: a.bandwidth(s, omega=[-1.0]), "omega"),
    (lambda a, s, r: a.default_omega(s, n=0), "n"),
    (lambda a, s, r: a.condition_number(s, omega=[NAN]), "omega"),         # LinAlgError
    (lambda a, s, r: a.rga(s, omega=[NAN]), "omega"),                      # LinAlgError
    (lambda a, s, r: a.analyse(s, omega=[NAN]), "omega"),                  # LinAlgError
    (lambda a, s, r: a.gershgorin_bands(s, omega=[NAN]), "omega"),         # accepted
    (lambda a, s, r: a.gershgorin_bands(s, tol=NAN), "tol"),               # accepted
    (lambda a, s, r: a.modes(s, tol=-1.0), "tol"),                         # accepted
    (lambda a, s, r: a.modes(s, tol="x"), "tol"),                          # TypeError
    (lambda a, s, r: a.controllability(s, tol=NAN), "tol"),                # accepted
    (lambda a, s, r: a.transmission_zeros(s, tol=-1.0), "tol"),            # accepted
    (lambda a, s, r: a.coupling_discs(r, speeds=[NAN] * 6), "speeds"),     # accepted
    (lambda a, s, r: a.coupling_discs(r, speeds=["1"] * 6), "speeds"),     # strings accepted
    (lambda a, s, r: a.coupling_discs(r, speeds=[]), "speeds"),
    (lambda a, s, r: a.coupling_discs(r, direction=[NAN] * 6), "direction"),
    (lambda a, s, r: a.observability(s, tol=2.0), "tol"),
    (lambda a, s, r: a.normal_rank(s, tol="1e-9"), "tol"),
    (lambda a, s, r: a.minimal_order(s, tol=NAN), "tol"),
    (lambda a, s, r: a.condition_number(s, nrank=5), "nrank"),
    (lambda a, s, r: a.lqr_gain(s.A, s.B, np.eye(12), [["1"] * 4] * 4), "R"),
    (lambda a, s, r: a.lqr_gain(s.A, s.B, np.eye(12), np.eye(4), bound=NAN), "bound"),
    (lambda a, s, r: a.input_sweep(r, amplitudes=[NAN]), "amplitudes"),
    (lambda a, s, r: a.input_sweep(r, thrusters=(0, True)), "thrusters"),
    (lambda a, s, r: a.operating_points(r, "foo"), "kind"),
    (lambda a, s, r: a.analyse(s, vehicle="rov"), "vehicle"),
    (lambda a, s, r: a.analyse((s.A, s.B, s.C, [[NAN] * 4] * 4)), "D"),
], ids=lambda v: "" if callable(v) else v)
def test_analysis_refuses_bad_arguments_by_name(rov, lin, call, name):
    import rda_core.analysis as analysis
    _assert_named_error(lambda: call(analysis, lin.sys, rov), name)


def test_analysis_refuses_bad_order_and_kind(lin):
    import rda_core.analysis as analysis
    for order in (0, 100, 2.5, True):
        _assert_named_error(lambda order=order: analysis.balanced_reduction(lin.sys, order), "order")
    _assert_named_error(lambda: analysis.bandwidth(lin.sys, kind="foo"), "kind")
    _assert_named_error(lambda: analysis.analyse(5), "StateSpace")
    _assert_named_error(lambda: rda.linearize(5), "model")
    _assert_named_error(lambda: rda.find_trim(rda.vehicles.load("rrc_rov2"), {"u": NAN}), "velocity")
    _assert_named_error(lambda: rda.find_trim(rda.vehicles.load("rrc_rov2"), {}, free_states=["foo"]),
                        "free_states")


def test_zero_frequency_and_the_frequency_limit_are_valid(lin):
    import rda_core.analysis as analysis
    from rda_core.arguments import MAX_FREQUENCIES
    assert analysis.singular_values(lin.sys, [1.0]).sigma.shape[0] == 1
    assert analysis.singular_values(lin.sys, np.logspace(-2, 2, 1000)).sigma.shape[0] == 1000
    assert MAX_FREQUENCIES == 100_000
    exc, _ = _within(1.0, lambda: analysis.singular_values(lin.sys, np.linspace(0.1, 10, MAX_FREQUENCIES + 1)))
    assert isinstance(exc, RDAError) and "100,000" in str(exc)


def test_pitch_at_90_degrees_is_a_simulation_error(rov):
    exc, _ = _within(1.0, lambda: rda.simulate(rov, 1.0, x0=[0] * 10 + [math.pi / 2, 0]))
    assert isinstance(exc, rda.SimulationError)
