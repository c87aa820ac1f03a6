"""Issue 15: the frequency response analyser, the comparison with rda.linearize and the fits."""

import io
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

import rda_core as rda
from rda_core.errors import ConfigurationError

ident = rda.identification

M_U, D_U, K_T, T_C = 113.8, 252.98, 0.97, 0.02      # RRC ROV II surge: m - X_udot, -X_u, thruster gain, lag


@pytest.fixture(scope="module")
def surge_vehicle():
    """RRC ROV II reduced to an exactly linear surge: one thruster on x, no quadratic damping."""
    src = open(rda.vehicles.builtin_path("rrc_rov2"), encoding="utf-8").read()
    src = re.sub(r"(X_uu|Y_vv|Z_ww|K_pp|M_qq|N_rr) = -[0-9.]+", r"\1 = 0.0", src)
    src = re.sub(r"names = \[.*?\]", 'names = ["T1"]', src)
    src = re.sub(r"T = \[\n(.*?\n)*?\]", "T = [[1.0], [0.0], [0.0], [0.0], [0.0], [0.0]]", src)
    src = src.replace('actuated_dofs = ["u", "v", "w", "r"]', 'actuated_dofs = ["u"]')
    return rda.vehicles.loads(src)


def surge_exact(w):
    return K_T / (T_C * 1j * w + 1) / (M_U * 1j * w + D_U)


class SecondOrder:
    """A plain user model (no compiled law): x'' + 2 z wn x' + wn^2 x = wn^2 k f."""

    state_names = ("x", "xd")
    state_units = ("m", "m/s")
    input_names = ("f",)
    input_units = ("N",)
    input_limits = np.array([[-np.inf, np.inf]])
    wn, zeta, k = 2.0, 0.3, 0.5

    def default_state(self):
        return np.zeros(2)

    def derivative(self, t, x, u):
        return np.array([x[1], self.wn ** 2 * (self.k * u[0] - x[0]) - 2 * self.zeta * self.wn * x[1]])

    def exact(self, w):
        s = 1j * np.asarray(w)
        return self.k * self.wn ** 2 / (s ** 2 + 2 * self.zeta * self.wn * s + self.wn ** 2)


W_LIN = np.logspace(-2, 1.5, 10)


# ----------------------------------------------------------------------------- exactness
def test_linear_vehicle_batch_engine_is_exact(surge_vehicle):
    fra = ident.frequency_response(surge_vehicle, input="c_T1", output="u", omega=W_LIN, amplitude=5.0,
                                   settle_cycles=5, cycles=10, settle_time=20.0)
    assert fra.engine == "batch"
    err = np.abs(fra.response / surge_exact(W_LIN) - 1)
    assert err.max() < 1e-6, err
    frd = fra.frd
    assert np.allclose(np.asarray(frd.frdata).reshape(-1), fra.response)
    assert np.allclose(frd.omega, W_LIN)


def test_user_model_solve_ivp_engine_is_exact():
    m = SecondOrder()
    w = np.array([0.1, 0.7, 2.0, 2.5, 9.0])
    fra = ident.frequency_response(m, input="f", output="x", omega=w, amplitude=2.0, settle_cycles=3, cycles=4,
                                   settle_time=30.0)
    assert fra.engine == "solve_ivp"
    assert np.abs(fra.response / m.exact(w) - 1).max() < 1e-6


def test_dc_offset_and_harmonics_rejected_exactly():
    m = SecondOrder()
    w = np.array([0.3, 2.0, 5.0])
    kw = dict(input="f", output="x", omega=w, amplitude=2.0, settle_cycles=3, cycles=3, settle_time=30.0)
    base = ident.frequency_response(m, **kw)
    # input offset u0 and an output offset (a sensor bias): the same response
    biased = ident.frequency_response(m, sensor=lambda y: y + 3.0, **kw)
    assert np.abs(biased.response - base.response).max() < 1e-12 * np.abs(base.response).max()
    shifted = ident.frequency_response(m, u0=[7.0], sensor=lambda y: y + 3.0, **kw)     # a different run
    assert np.abs(shifted.response - base.response).max() < 1e-7 * np.abs(base.response).max()
    # a squared output holds only DC and the 2nd harmonic: no fundamental
    y_dc = 0.0
    squared = ident.frequency_response(m, sensor=lambda y: (y - y_dc) ** 2, **kw)
    scale = np.abs(squared.outputs).max()
    assert np.all(np.abs(squared.response) * kw["amplitude"] < 1e-8 * scale)
    # a cubic output's fundamental is the known 3/4 |Y|^3 term
    cubic = ident.frequency_response(m, sensor=lambda y: y ** 3, **kw)
    Y = base.response * kw["amplitude"]
    assert np.allclose(cubic.response * kw["amplitude"], 0.75 * np.abs(Y) ** 2 * Y, rtol=1e-6)


def test_correlator_trace_ends_at_the_result():
    m = SecondOrder()
    fra = ident.frequency_response(m, input="f", output="x", omega=[0.5, 1.5], amplitude=1.0, settle_cycles=4,
                                   cycles=5, trace_point=1)
    tr = fra.trace()
    assert tr.omega == 1.5
    assert tr.R[-1] == pytest.approx(fra.response[1].real, abs=1e-12)
    assert tr.I[-1] == pytest.approx(fra.response[1].imag, abs=1e-12)
    assert len(tr.t) == 5 * fra.samples_per_period and np.all(np.diff(tr.t) > 0)


# ----------------------------------------------------------------------------- noise
def test_noise_error_falls_like_one_over_sqrt_cycles():
    m = SecondOrder()
    w, A, sigma = np.array([1.0]), 1.0, 0.05
    errs = {}
    for n in (4, 16):
        fra = ident.frequency_response(m, input="f", output="x", omega=w, amplitude=A, settle_cycles=4, cycles=n,
                                       noise=sigma, seed=11, repeats=400)
        clean = ident.frequency_response(m, input="f", output="x", omega=w, amplitude=A, settle_cycles=4, cycles=n)
        e = fra.samples[:, 0] - clean.response[0]
        errs[n] = np.sqrt(np.mean(np.abs(e) ** 2))
        # each of a, b has std sigma sqrt(2 / (M N)) / A
        theory = sigma * np.sqrt(2.0 / (fra.samples_per_period * n)) / A * np.sqrt(2)
        assert errs[n] == pytest.approx(theory, rel=0.1)
        assert fra.gain_ci95[0] > 0 and fra.phase_std[0] > 0
    assert errs[4] / errs[16] == pytest.approx(2.0, rel=0.12)
    # seeds: reproducible, and different seeds differ
    a = ident.frequency_response(m, input="f", output="x", omega=w, amplitude=A, noise=sigma, seed=3)
    b = ident.frequency_response(m, input="f", output="x", omega=w, amplitude=A, noise=sigma, seed=3)
    c = ident.frequency_response(m, input="f", output="x", omega=w, amplitude=A, noise=sigma, seed=4)
    assert a.response[0] == b.response[0] and a.response[0] != c.response[0]


def test_quantisation_of_the_output():
    m = SecondOrder()
    fra = ident.frequency_response(m, input="f", output="x", omega=[1.0], amplitude=1.0, quantization=0.05)
    tr = fra.trace()
    assert np.allclose(tr.y / 0.05, np.round(tr.y / 0.05))
    assert abs(fra.response[0] / m.exact([1.0])[0] - 1) < 0.05


# ----------------------------------------------------------------------------- nonlinearities
def test_saturation_follows_its_describing_function(surge_vehicle):
    w = np.array([0.05, 0.5, 3.0])
    A, L = 10.0, 4.0
    kw = dict(input="c_T1", output="u", omega=w, amplitude=A, settle_cycles=5, cycles=10, settle_time=20.0,
              saturation=L)
    fra = ident.frequency_response(surge_vehicle, **kw)
    N = ident.saturation_df(A, L)
    assert N == pytest.approx(2 / np.pi * (np.arcsin(0.4) + 0.4 * np.sqrt(1 - 0.16)))
    assert fra.describing_function == pytest.approx(N, abs=1e-8)
    assert np.abs(fra.response / (N * surge_exact(w)) - 1).max() < 1e-4
    cmp = ident.compare_with_linear(fra)
    assert np.abs(cmp.gain_error_db).max() < 1e-3 and np.abs(cmp.phase_error_deg).max() < 1e-2
    assert np.abs(20 * np.log10(np.abs(cmp.measured / cmp.model)) - 20 * np.log10(N)).max() < 1e-3
    # the measured input divides the describing function out
    meas = ident.frequency_response(surge_vehicle, measured_input=True, **kw)
    assert np.abs(meas.response / surge_exact(w) - 1).max() < 1e-4


def test_deadband_describing_function(surge_vehicle):
    A, d = 5.0, 1.5
    fra = ident.frequency_response(surge_vehicle, input="c_T1", output="u", omega=[0.5], amplitude=A,
                                   deadband=d, settle_time=20.0)
    N = ident.deadzone_df(A, d)
    assert ident.describing_function_numeric(0.0, A, dead=d).real == pytest.approx(N, abs=1e-8)
    assert abs(fra.response[0] / (N * surge_exact(0.5)) - 1) < 1e-4


# ----------------------------------------------------------------------------- comparison on RRC ROV II
def test_rrc_rov2_surge_against_linearize():
    rov = rda.vehicles.load("rrc_rov2")
    w = np.logspace(-1, 1, 4)
    fra = ident.frequency_response(rov, input="c_T1", output="u", omega=w, amplitude=0.05, settle_cycles=5,
                                   cycles=4)
    cmp = ident.compare_with_linear(fra)
    # tiny amplitude: the quadratic drag is negligible, measured = linear model
    assert np.abs(cmp.relative_error).max() < 1e-3
    assert cmp.describing_function == 1
    rows = cmp.rows()
    assert len(rows) == 4 and set(rows[0]) >= {"gain error [dB]", "phase error [deg]"}
    # a signal output (tau X = thruster force sum): C, D by differences of the output map
    fx = ident.frequency_response(rov, input="c_T1", output="X", omega=w[:2], amplitude=0.05, cycles=4)
    cx = ident.compare_with_linear(fx)
    assert np.abs(cx.relative_error).max() < 1e-3
    assert np.allclose(np.abs(fx.response), K_T / np.abs(T_C * 1j * w[:2] + 1), rtol=1e-3)


# ----------------------------------------------------------------------------- transfer-function fit
def test_fit_recovers_poles_and_is_stable(surge_vehicle):
    fra = ident.frequency_response(surge_vehicle, input="c_T1", output="u", omega=np.logspace(-1, 2, 12),
                                   amplitude=5.0, settle_time=20.0)
    fit = ident.fit_transfer_function(fra, n_poles=2, n_zeros=0)
    assert fit.stable and fit.rms < 1e-5
    assert np.allclose(np.sort(fit.poles.real), [-1 / T_C, -D_U / M_U], rtol=1e-4)
    assert float(np.real(fit(0.0))) == pytest.approx(K_T / D_U, rel=1e-4)
    # an unstable system's data: the constrained fit stays stable
    w = np.logspace(-1, 1, 15)
    bad = ident.fit_transfer_function((w, 1.0 / (1j * w - 1.0)), n_poles=1)
    assert bad.stable and np.all(bad.poles.real < 0)


def test_fit_with_integrator():
    w = np.logspace(-1, 1, 12)
    G = 2.0 / (1j * w * (1j * w + 3.0))
    fit = ident.fit_transfer_function((w, G), n_poles=2, integrators=1)
    assert fit.rms < 1e-8
    assert np.sort(fit.poles.real) == pytest.approx([-3.0, 0.0], abs=1e-6)


# ----------------------------------------------------------------------------- damping fit
def _surge_runs(d1=-252.98, d2=-423.0, m=113.8, dt=0.01):
    """Constant-thrust steps and a free decay of m u' = tau + d1 u + d2 |u| u, sampled every dt."""
    runs = []
    for tau, u0, tf in ((40.0, 0.0, 4.0), (120.0, 0.0, 4.0), (-80.0, 0.0, 4.0), (0.0, 0.6, 3.0)):
        t = np.arange(0.0, tf + dt / 2, dt)
        sol = solve_ivp(lambda _t, u, tau=tau: [(tau + d1 * u[0] + d2 * abs(u[0]) * u[0]) / m], (0, tf), [u0], t_eval=t,
                        rtol=1e-12, atol=1e-14, method="DOP853")
        runs.append(pd.DataFrame({"t [s]": t, "u [m/s]": sol.y[0], "X [N]": np.full_like(t, tau)}))
    return runs


def test_damping_fit_recovers_linear_and_quadratic(tmp_path):
    runs = _surge_runs()
    fit = ident.fit_damping(runs, dof="u")
    assert fit.linear == pytest.approx(-252.98, rel=0.01)
    assert fit.quadratic == pytest.approx(-423.0, rel=0.01)
    assert fit.mass == pytest.approx(113.8, rel=0.01)
    lo, hi = fit.ci95["X_u"]
    assert lo < fit.linear < hi and fit.residuals.size == fit.n_windows
    # CSV logs with a known mass, free decay without a force column
    paths = []
    for k, df in enumerate(runs):
        p = tmp_path / f"run{k}.csv"
        df.to_csv(p, index=False)
        paths.append(str(p))
    known = ident.fit_damping(paths, dof="u", mass=113.8)
    assert known.linear == pytest.approx(-252.98, rel=0.01) and known.quadratic == pytest.approx(-423.0, rel=0.01)
    decay = runs[3].drop(columns=["X [N]"])
    fd = ident.fit_damping(decay, dof="u", force=0.0, mass=113.8, window=5)
    assert fd.linear == pytest.approx(-252.98, rel=0.01) and fd.quadratic == pytest.approx(-423.0, rel=0.01)


def test_damping_fit_from_a_vehicle_simulation():
    rov = rda.vehicles.load("rrc_rov2")
    runs = [rda.simulate(rov, 6.0, inputs=[c, c, 0, 0], method="RK4", dt=0.005, n_points=1201)
            for c in (20.0, 60.0, -40.0)]
    fit = ident.fit_damping(runs, dof="u")
    assert fit.linear == pytest.approx(-252.98, rel=0.01)
    assert fit.quadratic == pytest.approx(-423.0, rel=0.01)
    assert fit.mass == pytest.approx(113.2 + 0.6, rel=0.01)


def test_damping_fit_errors():
    runs = _surge_runs()
    with pytest.raises(ConfigurationError, match="dof"):
        ident.fit_damping(runs, dof="surge")
    with pytest.raises(ConfigurationError, match="no column 'Y'"):
        ident.fit_damping(runs, dof="u", force="Y")
    with pytest.raises(ConfigurationError, match="forced motion"):
        ident.fit_damping(runs[3], dof="u", force=0.0)


def test_damping_runs_of_a_vehicle_recover_its_own_values():
    rov = rda.vehicles.load("rrc_rov2")
    for dof in ("u", "r"):
        true = ident.vehicle_damping(rov, dof)
        log = ident.damping_runs(rov, dof, duration=4.0)
        assert sorted(set(log["run"])) == [1, 2, 3, 4]                  # three steps and a free decay
        fit = ident.fit_damping(log, dof=dof)
        assert fit.runs == 4 and fit.window_run.max() == 3 and fit.window_time.size == fit.n_windows
        for name, value in true.items():
            assert fit.values[name] == pytest.approx(value, rel=0.01), (dof, name)
            lo, hi = fit.ci95[name]
            assert lo < fit.values[name] < hi
    assert true == {"N_r": -71.11, "N_rr": -62.0, "mass": 15.82}
    rows = fit.rows(true)
    assert [r["coefficient"] for r in rows] == ["N_r", "N_rr", "mass"] and abs(rows[0]["error [%]"]) < 1
    # noise widens the intervals; the seed reproduces the log
    noisy = ident.damping_runs(rov, "u", duration=4.0, noise=0.01, seed=1)
    assert noisy.equals(ident.damping_runs(rov, "u", duration=4.0, noise=0.01, seed=1))
    clean = ident.fit_damping(ident.damping_runs(rov, "u", duration=4.0), dof="u", mass=113.8)
    rough = ident.fit_damping(noisy, dof="u", mass=113.8)
    assert rough.std["X_u"] > 10 * clean.std["X_u"]
    with pytest.raises(ConfigurationError, match="vehicle"):
        ident.vehicle_damping(rda.vehicles.load("dsrv"), "u")
    with pytest.raises(ConfigurationError, match="dt"):
        ident.damping_runs(rov, "u", duration=1.0, dt=0.5)


def test_log_columns_variants_and_refusals():
    runs = _surge_runs()
    table = pd.concat([df.assign(run=k) for k, df in enumerate(runs)], ignore_index=True)
    base = ident.fit_damping(runs, dof="u")
    one_file = ident.fit_damping(io.StringIO(table.to_csv(index=False)), dof="u")      # a run column
    assert one_file.values == pytest.approx(base.values, rel=1e-12) and one_file.runs == 4
    # accepted variants: time, units in parentheses, no units, spaces after the commas
    text = table.rename(columns={"t [s]": "time (s)", "u [m/s]": "u (m s^-1)", "X [N]": "X"}).to_csv(index=False)
    variant = ident.fit_damping(io.StringIO(text.replace(",", ", ")), dof="u")
    assert variant.values == pytest.approx(base.values, rel=1e-9)
    bad = {"t [s],u [km/h],X [N]\n0,0,1\n1,0,1\n": r"column 'u \[km/h\]' has the unit 'km/h'",
           "t,time,u,X\n0,0,0,1\n1,1,0,1\n": "columns 't' and 'time' both name 't'",
           "t,U,X\n0,0,1\n1,0,1\n": "no column 'u'",
           "t,u,X\n0,0,1\n1,abc,1\n2,0,1\n": "column 'u', row 2: 'abc' is not a finite number",
           "t,u,X\n0,0,1\n1,,1\n2,0,1\n": "column 'u', row 2",
           "t,u,X\n0,0,1\n0,0,1\n": "must increase",
           "": "cannot read",
           'a,b\n"1,2\n': "cannot read"}
    for text, words in bad.items():
        with pytest.raises(ConfigurationError, match=words):
            ident.fit_damping(io.StringIO(text), dof="u")
    with pytest.raises(ConfigurationError, match="no such file"):
        ident.read_log("/nonexistent/log.csv")


def test_sweep_progress_and_cancel():
    import threading
    m = SecondOrder()
    seen = []
    ident.frequency_response(m, input="f", output="x", omega=[0.5, 1.0, 2.0], amplitude=1.0, cycles=2,
                             progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 3
    stop = threading.Event()
    stop.set()
    with pytest.raises(rda.SimulationCancelled):
        ident.frequency_response(m, input="f", output="x", omega=[0.5, 1.0], amplitude=1.0, cancel=stop)
    with pytest.raises(rda.SimulationCancelled):
        ident.frequency_response(rda.vehicles.load("rrc_rov2"), input="c_T1", output="u", omega=[0.5, 1.0],
                                 amplitude=1.0, cancel=stop)


# ----------------------------------------------------------------------------- arguments
@pytest.mark.parametrize("kw, name", [
    ({"omega": [1.0, 0.0]}, "omega"), ({"omega": [-1.0]}, "omega"), ({"omega": [np.nan]}, "omega"),
    ({"omega": []}, "omega"), ({"omega": ["1"]}, "omega"),
    ({"cycles": 0}, "cycles"), ({"cycles": 2.5}, "cycles"), ({"settle_cycles": -1}, "settle_cycles"),
    ({"amplitude": 0.0}, "amplitude"), ({"amplitude": np.nan}, "amplitude"), ({"noise": -1.0}, "noise"),
    ({"input": "c_T9"}, "input"), ({"output": "speed"}, "output"), ({"seed": "x"}, "seed"),
    ({"saturation": (3.0, 1.0)}, "saturation"), ({"engine": "euler"}, "engine"),
    ({"samples_per_period": 4}, "samples_per_period"),
])
def test_bad_arguments_name_the_argument(kw, name):
    m = SecondOrder()
    args = dict(input="f", output="x", omega=[1.0], amplitude=1.0)
    if "input" in kw:
        args["input"] = kw["input"]
    if "output" in kw:
        args["output"] = kw["output"]
    args.update({k: v for k, v in kw.items() if k not in ("input", "output")})
    with pytest.raises(ConfigurationError, match=name):
        ident.frequency_response(m, **args)


def test_batch_engine_needs_compiled_laws():
    with pytest.raises(ConfigurationError, match="engine"):
        ident.frequency_response(SecondOrder(), input="f", output="x", omega=[1.0], amplitude=1.0, engine="batch")


def test_import_stays_lazy():
    code = "import sys, rda_core; print('rda_core.identification' in sys.modules, 'control' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]
