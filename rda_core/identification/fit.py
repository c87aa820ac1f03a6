"""A stable transfer function of chosen order fitted to measured frequency-response points.

Method
------
``G(s) ~ N(s) / (s^k D(s))`` with ``deg N = n_zeros``, ``deg D = n_poles - k``
(``k = integrators``, fixed poles at the origin), fitted by least squares on
the complex response with relative weights (``|G_fit - G| / |G|``, so every
decade counts; ``weight="absolute"`` drops the ``1/|G|``):

1. start: Sanathanan-Koerner iterations (linear least squares of
   ``N - G D`` re-weighted by ``1/|D_previous|``) in the scaled variable
   ``s / omega_s`` (``omega_s`` the geometric mean of the frequencies); unstable
   poles of the start are reflected into the left half plane;
2. stability constraint: ``D`` is written as a product of sections
   ``s^2 + a1 s + a0`` (and one ``s + p`` for an odd order) with every
   coefficient ``exp(theta) > 0``, which is exactly the set of stable real
   polynomials; ``theta`` is optimised with :func:`scipy.optimize.least_squares`
   while the numerator, linear in the residual, is solved exactly for each
   ``theta`` (variable projection).
"""

import numpy as np

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError


class TransferFunctionFit:
    """What :func:`fit_transfer_function` returns.

    Attributes
    ----------
    tf : control.TransferFunction
    num, den : ndarray  coefficients in descending powers of s
    poles, zeros : ndarray
    omega : ndarray
    measured, fitted : ndarray complex
    residuals : ndarray complex  (fitted - measured) / |measured| (or absolute, per ``weight``)
    rms : float  root-mean-square of |residuals|
    stable : bool  every pole (other than the fixed integrators) in the open left half plane
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __call__(self, s):
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def __repr__(self):
        return f"<TransferFunctionFit {len(self.den) - 1} poles, {len(self.num) - 1} zeros, rms {self.rms:.3g}>"


def _data(fra):
    from rda_core.identification.analyser import FrequencyAnalysis
    if isinstance(fra, FrequencyAnalysis):
        return fra.omega, fra.response, fra.input, fra.output
    if hasattr(fra, "omega") and hasattr(fra, "frdata"):         # python-control FrequencyResponseData
        return np.asarray(fra.omega, dtype=float), np.asarray(fra.frdata, dtype=complex).reshape(-1), "u", "y"
    if isinstance(fra, tuple) and len(fra) == 2:
        w = Arg.array("omega", fra[0]).reshape(-1)
        G = np.asarray(fra[1], dtype=complex).reshape(-1)
        if G.shape != w.shape:
            raise ConfigurationError(f"fra: omega and response need the same length, got {w.size} and {G.size}")
        return w, G, "u", "y"
    raise ConfigurationError("fra must be a FrequencyAnalysis, a FrequencyResponseData or a tuple (omega, G)")


def _sections_poly(theta, n):
    """Monic stable polynomial of degree n from log-coefficients (ascending-power arrays via np.polymul)."""
    p = np.array([1.0])
    i = 0
    for _ in range(n // 2):
        p = np.polymul(p, [1.0, np.exp(theta[i]), np.exp(theta[i + 1])])
        i += 2
    if n % 2:
        p = np.polymul(p, [1.0, np.exp(theta[i])])
    return p


def _theta_from_poles(poles, n):
    """Log-coefficients of sections holding these (stable) poles."""
    poles = list(np.asarray(poles, dtype=complex))
    cplx = sorted([p for p in poles if p.imag > 1e-12 * max(1.0, abs(p))], key=lambda p: abs(p))
    real = sorted([p.real for p in poles if abs(p.imag) <= 1e-12 * max(1.0, abs(p))])
    theta = []
    for p in cplx:
        theta += [np.log(max(-2 * p.real, 1e-8)), np.log(max(abs(p) ** 2, 1e-12))]
    real = [max(-r, 1e-6) for r in real]
    while len(real) >= 2:
        a, b = real.pop(), real.pop()
        theta += [np.log(a + b), np.log(a * b)]
    if real:
        theta.append(np.log(real[0]))
    theta = np.array(theta[:n] if len(theta) >= n else theta + [0.0] * (n - len(theta)))
    return theta


def fit_transfer_function(fra, n_poles, n_zeros=0, *, integrators=0, weight="relative", iterations=10):
    """Fit a stable transfer function to measured frequency-response points (see the module notes).

    Parameters
    ----------
    fra : FrequencyAnalysis, control.FrequencyResponseData or (omega, G)
    n_poles, n_zeros : int  orders (``n_zeros <= n_poles``)
    integrators : int  poles fixed at s = 0 (part of ``n_poles``)
    weight : "relative" or "absolute"
    iterations : int  Sanathanan-Koerner iterations of the start

    Returns
    -------
    TransferFunctionFit
    """
    import control as ct
    from scipy.optimize import least_squares

    w, G, in_name, out_name = _data(fra)
    n_poles = Arg.count("n_poles", n_poles, 0, 40)
    n_zeros = Arg.count("n_zeros", n_zeros, 0, n_poles)
    k_int = Arg.count("integrators", integrators, 0, n_poles)
    iterations = Arg.count("iterations", iterations, 0, 1000)
    if weight not in ("relative", "absolute"):
        raise ConfigurationError(f"weight must be 'relative' or 'absolute', got {weight!r:.40}")
    if w.size < 1 or np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ConfigurationError("omega must be finite and > 0")
    if not np.all(np.isfinite(G)) or np.any(G == 0):
        raise ConfigurationError("the measured response must be finite and non-zero")
    n_free = n_poles - k_int
    if w.size * 2 < n_free + n_zeros + 1:
        raise ConfigurationError(f"n_poles: {n_poles} poles and {n_zeros} zeros need at least "
                                 f"{(n_free + n_zeros + 2) // 2} frequencies, got {w.size}")
    ws = float(np.exp(np.mean(np.log(w))))
    s = 1j * w / ws                                                     # scaled
    wt = 1.0 / np.abs(G) if weight == "relative" else np.ones_like(w) / np.max(np.abs(G))
    Gk = G * s ** k_int                                                 # fit N / D to G s^k
    V = np.vander(s, n_zeros + 1)                                       # numerator basis (descending)

    def numerator(den_poly):
        Dv = np.polyval(den_poly, s) * s ** k_int
        Amat = (wt / Dv)[:, None] * V
        Ar = np.vstack([Amat.real, Amat.imag])
        br = np.concatenate([(wt * G).real, (wt * G).imag])
        num, *_ = np.linalg.lstsq(Ar, br, rcond=None)
        return num, np.polyval(num, s) / Dv

    # 1. Sanathanan-Koerner start (monic D of degree n_free)
    den = np.array([1.0])
    if n_free:
        sw = np.ones_like(w)
        den = np.poly(-np.ones(n_free))
        for _ in range(max(1, iterations)):
            Vd = np.vander(s, n_free + 1)[:, 1:]                        # D = s^n + sum d_i s^i
            rows = np.hstack([V, -Gk[:, None] * Vd]) * (wt * sw)[:, None]
            rhs = Gk * s ** n_free * wt * sw
            sol, *_ = np.linalg.lstsq(np.vstack([rows.real, rows.imag]), np.concatenate([rhs.real, rhs.imag]),
                                      rcond=None)
            den = np.concatenate([[1.0], sol[n_zeros + 1:]])
            sw = 1.0 / np.maximum(np.abs(np.polyval(den, s)), 1e-300)
        poles = np.roots(den)
        poles = np.where(poles.real > 0, -poles.real + 1j * poles.imag, poles)   # reflect unstable poles
        poles = np.where(np.abs(poles.real) < 1e-6, -1e-6 + 1j * poles.imag, poles)
        theta0 = _theta_from_poles(poles, n_free)

        # 2. stable sections, numerator by variable projection
        def resid(theta):
            _, fit = numerator(_sections_poly(theta, n_free))
            e = wt * (fit - G)
            return np.concatenate([e.real, e.imag])
        theta0 = np.clip(theta0, -50, 50)
        sol = least_squares(resid, theta0, method="lm" if 2 * w.size >= n_free else "trf", xtol=1e-14,
                            ftol=1e-14, gtol=1e-14, max_nfev=2000 * (n_free + 1))
        den = _sections_poly(sol.x, n_free)
    num, fit = numerator(den)
    # back to s: a polynomial c(s/ws) has coefficients c_i ws^-(deg - i) in descending powers
    num_s = num * ws ** -np.arange(n_zeros, -1, -1)
    den_s = np.polymul(den * ws ** -np.arange(n_free, -1, -1.0), np.concatenate([[1.0], np.zeros(k_int)])) \
        * ws ** -k_int
    scale = den_s[0]
    num_s, den_s = num_s / scale, den_s / scale
    tf = ct.tf(num_s, den_s, inputs=[in_name], outputs=[out_name])
    resid = (fit - G) * (1.0 / np.abs(G) if weight == "relative" else 1.0)
    poles = np.roots(den_s)
    free = poles[np.abs(poles) > 1e-9 * max(1.0, np.abs(poles).max(initial=0))] if k_int else poles
    return TransferFunctionFit(tf=tf, num=num_s, den=den_s, poles=poles, zeros=np.roots(num_s), omega=w,
                               measured=G, fitted=fit, residuals=resid,
                               rms=float(np.sqrt(np.mean(np.abs(resid) ** 2))),
                               stable=bool(np.all(free.real < 0)))


__all__ = ["fit_transfer_function", "TransferFunctionFit"]
