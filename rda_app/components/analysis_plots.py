"""Bokeh figures and tables of an analysis dashboard (rda_core.analysis.Dashboard).

Only display work happens here: complex numbers split into real and imaginary
parts, magnitudes for colours; every quantity comes from rda_core.
"""

from html import escape

import numpy as np
import pandas as pd
from bokeh.models import ColorBar, ColumnDataSource, HoverTool, LinearColorMapper
from bokeh.palettes import Category10_10, Viridis256
from bokeh.plotting import figure

TOOLS = "pan,wheel_zoom,box_zoom,reset,save"

#: one line per figure: what it shows and how to read it
EXPLAIN = {
    "pzmap": "Poles (x) and transmission zeros (o) in the complex plane [1/s]. Poles right of the "
             "imaginary axis are unstable, poles on it marginal (integrators); zeros in the right half "
             "plane limit the achievable bandwidth.",
    "sv": "Singular values of G(j omega) in dB (20 log10 sigma). The spread between the largest and "
          "smallest is the directionality of the plant; the MIMO bandwidth is read from sigma_min.",
    "cond": "Condition number sigma_max / sigma_min of G(j omega). Above ~10 the plant is hard to "
            "control in some input directions (sensitive to input uncertainty).",
    "gershgorin": "Gershgorin bands: the Nyquist locus of each diagonal element g_ii(j omega) with discs of "
                  "the off-diagonal row sums. Discs that exclude the origin mean the loop is diagonally "
                  "dominant (a decentralised design is sensible); -1 is marked for loop transfers.",
    "coupling": "Nonlinear coupling of -M^-1 (C(nu) + D(nu)) along nu = s (1,1,1,1,1,1): each DOF's "
                "diagonal entry (centre) and the sum of its off-diagonal entries (radius), growing with speed.",
    "rga": "Relative gain array |Lambda_ij| at the lowest analysed frequency. Pair outputs and inputs "
           "where Lambda_ij is close to 1; large or negative values warn of strong interaction.",
}


def pole_zero_figure(d):
    poles = [m for m in d.modes]
    src = ColumnDataSource({
        "re": [m.pole.real for m in poles] + [m.pole.real for m in poles if m.pole.imag > 0],
        "im": [m.pole.imag for m in poles] + [-m.pole.imag for m in poles if m.pole.imag > 0],
        "wn": [m.wn for m in poles] + [m.wn for m in poles if m.pole.imag > 0],
        "zeta": [m.zeta for m in poles] + [m.zeta for m in poles if m.pole.imag > 0],
        "states": [", ".join(m.states) for m in poles] + [", ".join(m.states) for m in poles if m.pole.imag > 0],
    })
    z = d.zeros.transmission
    zsrc = ColumnDataSource({"re": z.real.tolist(), "im": z.imag.tolist()})
    fig = figure(title="Pole-zero map", height=320, sizing_mode="stretch_width", tools=TOOLS,
                 x_axis_label="Re [1/s]", y_axis_label="Im [rad/s]")
    r = fig.scatter("re", "im", source=src, marker="x", size=11, line_width=2, color="#c0392b", legend_label="poles")
    fig.scatter("re", "im", source=zsrc, marker="circle", size=10, fill_color=None, line_width=2,
                color="#1b7fa6", legend_label="zeros")
    fig.add_tools(HoverTool(renderers=[r], tooltips=[("pole", "@re{0.0000} + @im{0.0000}j 1/s"),
                                                     ("wn", "@wn{0.0000} rad/s"), ("zeta", "@zeta{0.000}"),
                                                     ("moves", "@states")]))
    return fig


def singular_value_figure(d):
    db = d.singular_values.db
    data = {"w": d.omega}
    for i in range(db.shape[1]):
        data[f"s{i + 1}"] = db[:, i]
    src = ColumnDataSource(data)
    fig = figure(title="Singular values", height=300, sizing_mode="stretch_width", x_axis_type="log",
                 tools=TOOLS, x_axis_label="omega [rad/s]", y_axis_label="sigma [dB]")
    for i in range(db.shape[1]):
        r = fig.line("w", f"s{i + 1}", source=src, line_width=2, color=Category10_10[i % 10],
                     legend_label=f"sigma {i + 1}")
        fig.add_tools(HoverTool(renderers=[r], mode="vline", tooltips=[
            ("omega", "@w{0.0000} rad/s"), (f"sigma {i + 1}", f"@s{i + 1}{{0.00}} dB")]))
    bw = d.bandwidth.omega_b
    if bw is not None:
        fig.vspan(x=[bw], line_dash="dashed", line_color="#555555")
    return fig


def condition_figure(d):
    cn = d.condition
    gamma = cn.reduced if cn.rank_deficient and cn.reduced is not None else cn.gamma
    title = ("Condition number on the reduced input space (sigma_1 / sigma_r; full G: infinite)"
             if cn.rank_deficient else "Condition number")
    src = ColumnDataSource({"w": d.omega, "gamma": gamma})
    fig = figure(title=title, height=260, sizing_mode="stretch_width", x_axis_type="log",
                 y_axis_type="log", tools=TOOLS, x_axis_label="omega [rad/s]", y_axis_label="gamma [-]")
    r = fig.line("w", "gamma", source=src, line_width=2, color="#1b7fa6")
    fig.add_tools(HoverTool(renderers=[r], mode="vline", tooltips=[("omega", "@w{0.0000} rad/s"),
                                                                   ("gamma", "@gamma{0.00}")]))
    return fig


def condition_html(d):
    """The condition number in words: finite, or infinite with the dependency that makes it so."""
    cn = d.condition
    if cn.rank_deficient:
        red = "" if cn.reduced is None else (f" On the reduced input space (the input combinations that act) it "
                                             f"is {cn.reduced[0]:.4g} at the lowest frequency.")
        return (f"<p><b>Condition number: infinite</b> at every frequency. {escape(cn.explanation)}.{red}</p>")
    dc = "infinite DC gain (integrators)" if cn.dc is None else f"{cn.dc:.4g} at DC"
    return f"<p><b>Condition number</b>: {cn.low_frequency:.4g} at the lowest frequency; {dc}.</p>"


def notes_html(d):
    """Warnings about rank: dependent inputs/outputs, uncontrollable/unobservable modes."""
    items = []
    nr = d.normal_rank
    if nr is not None and not nr.full:
        items.append(escape(nr.explanation) + ".")
    for res in (d.controllability, d.observability):
        if res.failing:
            items.append(escape(res.summary) + ".")
        if not res.rank_is_robust:
            items.append(f"The {res.kind} rank is ill-determined: {res.ranks_nearby[0]} and {res.ranks_nearby[1]} "
                         f"at tolerances {res.tol / 10:.0e} and {res.tol * 10:.0e}.")
    if d.zeros.rank_deficient:
        items.append(escape(d.zeros.note))
    if not items:
        return ""
    return "<ul class='rda-notes'>" + "".join(f"<li>{t}</li>" for t in items) + "</ul>"


def gershgorin_figures(d, max_discs=40):
    figs = []
    for i, band in enumerate(d.gershgorin or []):
        c = band.centres
        radius = np.minimum(band.row_radius, band.column_radius)
        step = max(1, len(c) // max_discs)
        fig = figure(title=band.loop, height=250, width=270, tools=TOOLS,
                     x_axis_label="Re", y_axis_label="Im")
        fig.circle(x=c.real[::step], y=c.imag[::step], radius=radius[::step], fill_alpha=0.08,
                   line_alpha=0.35, color=Category10_10[i % 10])
        src = ColumnDataSource({"re": c.real, "im": c.imag, "w": d.omega, "r": radius})
        r = fig.line("re", "im", source=src, line_width=2, color=Category10_10[i % 10])
        fig.add_tools(HoverTool(renderers=[r], tooltips=[("omega", "@w{0.0000} rad/s"),
                                                         ("g_ii", "@re{0.000} + @im{0.000}j"),
                                                         ("radius", "@r{0.000}")]))
        fig.scatter([-1.0], [0.0], marker="cross", size=14, line_width=2, color="black")
        figs.append(fig)
    return figs or None


def coupling_figure(d):
    cd = d.coupling
    if cd is None:
        return None
    fig = figure(title="Nonlinear coupling discs of -M^-1 (C + D)", height=300, sizing_mode="stretch_width",
                 tools=TOOLS, x_axis_label="diagonal entry [1/s]", y_axis_label="[1/s]", match_aspect=True)
    for i, name in enumerate("uvwpqr"):
        fig.circle(x=cd.centres[:, i], y=np.zeros(len(cd.speeds)), radius=cd.radii[:, i], fill_alpha=0.03,
                   line_alpha=0.5, color=Category10_10[i], legend_label=name)
    fig.legend.click_policy = "hide"
    return fig


def rga_figure(d):
    if d.rga is None:
        return None
    L = np.abs(d.rga[0])
    ny, nu = L.shape
    outs, ins = list(d.sys.output_labels), list(d.sys.input_labels)
    src = ColumnDataSource({"o": [outs[i] for i in range(ny) for _ in range(nu)],
                            "i": [ins[j] for _ in range(ny) for j in range(nu)],
                            "v": L.ravel().tolist()})
    mapper = LinearColorMapper(palette=Viridis256, low=0.0, high=max(1.0, float(L.max())))
    fig = figure(title=f"RGA |Lambda| at omega = {d.omega[0]:.3g} rad/s", height=300, width=360,
                 x_range=ins, y_range=list(reversed(outs)), tools="hover,save",
                 tooltips=[("output", "@o"), ("input", "@i"), ("|Lambda|", "@v{0.000}")])
    fig.rect("i", "o", 1, 1, source=src, fill_color={"field": "v", "transform": mapper}, line_color=None)
    fig.add_layout(ColorBar(color_mapper=mapper), "right")
    return fig


def modes_table(d):
    return pd.DataFrame({
        "pole [1/s]": [f"{m.pole.real:.5g}{m.pole.imag:+.5g}j" if m.pole.imag else f"{m.pole.real:.5g}"
                       for m in d.modes],
        "wn [rad/s]": [m.wn for m in d.modes], "zeta": [m.zeta for m in d.modes],
        "moves": [", ".join(m.states) for m in d.modes],
        "stability": ["marginal" if m.marginal else "stable" if m.stable else "UNSTABLE" for m in d.modes]})


def _z(z):
    return f"{z.real:.5g}{z.imag:+.5g}j" if z.imag else f"{z.real:.5g}"


def zeros_table(d):
    kind = "transmission (reduced model)" if d.zeros.rank_deficient else "transmission"
    rows = [(kind, z) for z in d.zeros.transmission] + [("decoupling", z) for z in d.zeros.decoupling]
    return pd.DataFrame({"kind": [k for k, _ in rows], "zero [1/s]": [_z(z) for _, z in rows]})


def _lost(res):
    return "; ".join(f"{_z(m.eigenvalue)}{f' (x{m.algebraic})' if m.algebraic > 1 else ''}: "
                     f"{', '.join(m.combinations)} [PBH {m.pbh_ratio:.1e}]" for m in res.failing) or "none"


def ranks_table(d):
    c, o = d.controllability, d.observability
    bw = d.bandwidth
    nr = d.normal_rank
    cond = d.condition
    rank_text = "" if nr is None else f"{nr.rank} of {min(nr.n_inputs, nr.n_outputs)}"
    if nr is not None and not nr.full:
        rank_text += " (" + "; ".join(x.text for x in nr.input_dependencies + nr.output_dependencies) + ")"
    return pd.DataFrame({
        "quantity": ["states", "controllable (staircase)", "observable (staircase)", "minimal order",
                     "rank tolerance (relative, balanced model)", "uncontrollable modes", "unobservable modes",
                     "normal rank of G(s)", "bandwidth [rad/s]", "condition number (lowest omega)"],
        "value": [str(d.sys.nstates), f"{c.rank} of {c.n}", f"{o.rank} of {o.n}", str(d.zeros.minimal_order),
                  f"{c.tol:.0e}", _lost(c), _lost(o), rank_text,
                  "not reached" if bw.omega_b is None else f"{bw.omega_b:.6g}",
                  "infinite (rank deficient)" if cond.rank_deficient else f"{cond.low_frequency:.4g}"]})


def gershgorin_table(d):
    if not d.gershgorin:
        return None
    return pd.DataFrame({
        "loop": [b.loop for b in d.gershgorin],
        "worst row ratio": [f"{b.worst_row_ratio:.6g}" for b in d.gershgorin],
        "worst column ratio": [f"{b.worst_column_ratio:.6g}" for b in d.gershgorin],
        "verdict": [b.verdict for b in d.gershgorin],
        "tolerance": [f"{b.tol:.0e}" for b in d.gershgorin]})
