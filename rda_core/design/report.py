"""The derivation of a design's parameters, step by step, with its numbers filled in.

:func:`derivation` returns :class:`Step` objects: each holds a LaTeX formula
whose symbols are replaced by this design's values, the result and its unit.
The app renders them; a notebook can too (``IPython.display.Math``).
"""

from dataclasses import dataclass

import numpy as np

from rda_core.design.calculator import bounding_box


@dataclass(frozen=True)
class Step:
    """One derived quantity.

    Attributes
    ----------
    key : str  short identifier (``"mass"``, ``"BG"``, ...)
    title : str
    latex : str  the formula, then the same with numbers, then the result
    value : float
    unit : str
    note : str  why / assumptions
    """

    key: str
    title: str
    latex: str
    value: float
    unit: str
    note: str = ""


def _n(v, digits=5):
    v = 0.0 if abs(v) < 1e-12 else float(v)
    text = f"{v:.{digits}g}"
    if "e" in text:
        mant, exp = text.split("e")
        text = f"{mant} \\times 10^{{{int(exp)}}}"
    return text


def _terms(values, limit=5):
    vals = [_n(v) for v in values]
    shown = " + ".join(vals[:limit])
    return shown + (f" + \\dots\\,(\\text{{{len(vals)} terms}})" if len(vals) > limit else "")


def _mass_steps(design, res):
    comps = design.components
    mp = res.mass
    masses = [c.total_mass for c in comps]
    steps = [Step("mass", "Total mass", f"m = \\sum_k m_k = {_terms(masses)} = {_n(mp.mass)}", mp.mass, "kg")]
    z_num = sum(c.total_mass * c.position[2] for c in comps)
    steps.append(Step("cg", "Centre of gravity (z shown)",
                      f"z_G = \\frac{{\\sum_k m_k z_k}}{{m}} = \\frac{{{_n(z_num)}}}{{{_n(mp.mass)}}} = {_n(mp.cg[2])}",
                      float(mp.cg[2]), "m", f"r_G = ({_n(mp.cg[0])}, {_n(mp.cg[1])}, {_n(mp.cg[2])}) m"))
    Ixx, Iyy, Izz = mp.moments
    Ixy, Ixz, Iyz = mp.products
    steps.append(Step("inertia", "Inertia about CG (parallel-axis theorem)",
                      "I_G = \\sum_k \\left[I_k + m_k\\left(|d_k|^2 E - d_k d_k^{T}\\right)\\right],\\;"
                      f"I_{{xx}} = {_n(Ixx)},\\ I_{{yy}} = {_n(Iyy)},\\ I_{{zz}} = {_n(Izz)},\\ "
                      f"I_{{xy}} = {_n(Ixy)},\\ I_{{xz}} = {_n(Ixz)},\\ I_{{yz}} = {_n(Iyz)}",
                      Ixx, "kg m^2", "d_k = r_k - r_G; products are the integrals int(x y dm); "
                                     "triangle inequalities checked"))
    return steps


def _hydro_steps(design, res):
    hy, mp = res.hydro, res.mass
    vols = [c.displaced_volume for c in design.components if c.displaced_volume > 0]
    return [
        Step("volume", "Displaced volume (flooded parts excluded)",
             f"V = \\sum_k V_k = {_terms(vols)} = {_n(hy.volume)}", hy.volume, "m^3"),
        Step("W", "Weight", f"W = m g = {_n(mp.mass)} \\times {_n(hy.g)} = {_n(hy.W)}", hy.W, "N"),
        Step("B", "Buoyancy", f"B = \\rho g V = {_n(hy.rho)} \\times {_n(hy.g)} \\times {_n(hy.volume)} = {_n(hy.B)}",
             hy.B, "N", f"B - W = {_n(hy.net_buoyancy)} N"),
        Step("BG", "Metacentric height BG (B above G when > 0)",
             f"\\overline{{BG}} = z_G - z_B = {_n(mp.cg[2])} - ({_n(hy.cb[2])}) = {_n(hy.BG[2])}",
             float(hy.BG[2]), "m"),
        Step("C44", "Roll / pitch restoring stiffness",
             f"C_{{44}} = C_{{55}} = z_G W - z_B B = {_n(mp.cg[2])} \\times {_n(hy.W)} - ({_n(hy.cb[2])}) "
             f"\\times {_n(hy.B)} = {_n(hy.C44)}", hy.C44, "N m/rad"),
    ]


def _added_mass_steps(design, res):
    cyl = [c for c in design.components if c.is_hydrodynamic and c.shape == "cylinder"]
    rho = design.rho
    if not cyl:
        return [Step("Y_vdot", "Sway added mass", f"-Y_{{\\dot v}} = {_n(res.M_A[1, 1])}", res.M_A[1, 1], "kg")]
    sec = [rho * np.pi * (c.size[1] / 2) ** 2 for c in cyl]
    strip = [a * c.size[0] for a, c in zip(sec, cyl)]
    pitch = [a * c.size[0] ** 3 / 12 for a, c in zip(sec, cyl)]
    return [
        Step("Y_vdot_strip", "Sway/heave added mass, strip integral (corrected)",
             f"-Y_{{\\dot v}} = \\sum_k \\rho\\pi\\left(\\tfrac{{D_k}}{{2}}\\right)^2 L_k = {_terms(strip)} "
             f"= {_n(sum(strip))}",
             sum(strip), "kg", "cylinders only; the full strip model also adds boxes and spheres"),
        Step("Y_vdot_toolbox", "Sway/heave added mass, the original toolbox's rule",
             f"-Y_{{\\dot v}} = \\sum_k \\rho\\pi\\left(\\tfrac{{D_k}}{{2}}\\right)^2 = {_terms(sec)} = {_n(sum(sec))}",
             sum(sec), "kg", f"the toolbox dropped the length factor L_k: it differs by {_n(sum(sec) - sum(strip))} kg "
                             "(per-metre values summed as if they were masses)"),
        Step("M_qdot", "Pitch/yaw added inertia (second moment of the strips)",
             f"-M_{{\\dot q}} = \\sum_k \\rho\\pi\\left(\\tfrac{{D_k}}{{2}}\\right)^2 \\frac{{L_k^3}}{{12}} "
             f"= {_terms(pitch)} "
             f"= {_n(sum(pitch))}", sum(pitch), "kg m^2", "cylinders centred at x = 0; offsets add -S(p) a S(p)"),
    ]


def _damping_steps(design, res):
    ref = design.reference
    lengths = bounding_box(design.components) if design.scale_lengths is None else design.scale_lengths
    l_o = ref["lengths"]
    c_o = ref["coefficients"]
    steps = []
    for i, (sym, k) in enumerate((("X_{u|u|}", 0), ("Y_{v|v|}", 1), ("Z_{w|w|}", 2))):
        val = -res.D_quad_scaled[i]
        steps.append(Step(f"quad_scaled_{i}", f"Quadratic damping {sym}, scaled from the reference ROV",
                          f"{sym} = \\frac{{m}}{{m_o}}\\left(\\frac{{l_{{o}}}}{{l_{{r}}}}\\right)^2 C_o = "
                          f"\\frac{{{_n(res.mass.mass)}}}{{{_n(ref['mass'])}}}\\left(\\frac{{{_n(l_o[k])}}}"
                          f"{{{_n(lengths[k])}}}\\right)^2 ({_n(c_o[i])}) = {_n(val)}", val, "N s^2/m^2"))
    u = design.linear_speeds[0]
    steps.append(Step("lin", "Linear damping estimate (surge shown)",
                      f"X_u = \\frac{{8}}{{3\\pi}} X_{{u|u|}} U = \\frac{{8}}{{3\\pi}} ({_n(-res.D_quad[0])}) "
                      f"\\times {_n(u)} = {_n(-res.D_lin[0])}", -float(res.D_lin[0]), "N s/m",
                      "assumption: equal energy per cycle for harmonic motion of amplitude U"))
    return steps


def derivation(design, result):
    """All derivation steps of a calculated design.

    Parameters
    ----------
    design : Design
    result : DesignResult

    Returns
    -------
    tuple of Step
    """
    return tuple(_mass_steps(design, result) + _hydro_steps(design, result)
                 + _added_mass_steps(design, result) + _damping_steps(design, result))
