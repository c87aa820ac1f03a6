"""The Vehicle designer page: components -> mass, buoyancy, added mass, damping, tether -> TOML.

Every number comes from :mod:`rda_core.design`: the page turns the table and
options into a :class:`rda_core.design.Design`, calls
:func:`rda_core.design.calculate` on every edit and shows the results, a
three-view sketch, the derivation with this design's numbers, the tether
sweep, and the vehicle file for download.
"""

import io

import panel as pn
import param

import rda_core.design as rd
from rda_app.components import panes
from rda_app.components.designer_formulas import Formulas
from rda_app.components.designer_sketch import ThreeView
from rda_app.components.designer_table import ComponentTable
from rda_app.components.designer_tether import TetherSection
from rda_app.components.errors import describe
from rda_app.components.text import Message
from rda_app.document import locked, with_document_lock

pn.extension("tabulator", "katex")

WATER = {"sea (1025 kg/m³)": "sea", "fresh (1000 kg/m³)": "fresh", "RRC toolbox (1024 kg/m³)": 1024.0}
RULES = {"strip theory (corrected)": "strip", "toolbox rule (paper compatibility)": "toolbox"}
DAMPING = {"scaled from the Oxford ROV (toolbox)": "scaled", "drag from the components' strips": "strips"}
_DOFS = ("u", "v", "w", "p", "q", "r")
_AM = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")
_DQ = ("X_u|u|", "Y_v|v|", "Z_w|w|", "K_p|p|", "M_q|q|", "N_r|r|")
_DL = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")


def _fmt(v, digits=5):
    return "0" if abs(v) < 1e-12 else f"{v:.{digits}g}"


def _vec(v):
    return "(" + ", ".join(_fmt(x, 4) for x in v) + ")"


def results_html(design, res):
    """HTML table of the main results (each cell tagged with a css class for tests)."""
    mp, hy = res.mass, res.hydro
    Ixx, Iyy, Izz = mp.moments
    Ixy, Ixz, Iyz = mp.products
    rows = [
        ("mass", "mass m", f"{_fmt(mp.mass)} kg"),
        ("cg", "CG r<sub>G</sub>", f"{_vec(mp.cg)} m"),
        ("inertia", "I<sub>xx</sub>, I<sub>yy</sub>, I<sub>zz</sub> (about CG)",
         f"{_fmt(Ixx)}, {_fmt(Iyy)}, {_fmt(Izz)} kg m²"),
        ("products", "I<sub>xy</sub>, I<sub>xz</sub>, I<sub>yz</sub>", f"{_fmt(Ixy)}, {_fmt(Ixz)}, {_fmt(Iyz)} kg m²"),
        ("volume", "displaced volume V", f"{_fmt(hy.volume)} m³"),
        ("weight", "W, B", f"{_fmt(hy.W)} N, {_fmt(hy.B)} N (B − W = {_fmt(hy.net_buoyancy)} N)"),
        ("cb", "CB r<sub>B</sub>", f"{_vec(hy.cb)} m"),
        ("bg", "BG (z<sub>G</sub> − z<sub>B</sub>)", f"{_fmt(hy.BG[2])} m"),
        ("restoring", "C<sub>44</sub> = C<sub>55</sub>", f"{_fmt(hy.C44)} N m/rad"),
        ("added-mass", "added mass (SNAME) " + ", ".join(_AM),
         ", ".join(_fmt(-res.M_A[i, i]) for i in range(6))),
        ("quadratic", "quadratic damping " + ", ".join(_DQ), ", ".join(_fmt(-v) for v in res.D_quad)),
        ("linear", "linear damping " + ", ".join(_DL), ", ".join(_fmt(-v) for v in res.D_lin)),
    ]
    if res.M_A_toolbox is not None and design.added_mass_rule == "strip":
        rows.append(("toolbox", "toolbox rule for comparison: −Y<sub>v̇</sub>, −M<sub>q̇</sub>",
                     f"{_fmt(res.M_A_toolbox[1, 1])} kg, {_fmt(res.M_A_toolbox[4, 4])} kg m² "
                     f"(strip: {_fmt(res.M_A_strip[1, 1])} kg, {_fmt(res.M_A_strip[4, 4])} kg m²)"))
    body = "".join(f'<tr><th>{label}</th><td class="rda-design-{key}">{value}</td></tr>' for key, label, value in rows)
    return f'<table class="rda-design-results">{body}</table>'


class DesignerPage(pn.viewable.Viewer):
    """UI state of the Vehicle designer page for one session.

    Attributes
    ----------
    design : rda_core.design.Design or None
        The last valid design.
    result : rda_core.design.DesignResult or None
        Its calculation (kept while the inputs are invalid).
    recalculations : int
    """

    design = param.Parameter(default=None)
    result = param.Parameter(default=None)
    recalculations = param.Integer(default=0)
    handoff = param.Parameter(default=None, doc=(
        "(filename, TOML text) the user asked to open on the Simulate page; the app shell watches it."))

    def __init__(self, **params):
        super().__init__(**params)
        self.example = rd.rrc_rov2_design()
        self.name_input = pn.widgets.TextInput(label="Vehicle name", value=self.example.name, width=260,
                                               css_classes=["rda-vehicle-name"])
        self.water = pn.widgets.Select(label="Water", options=WATER, value=1024.0, width=220)
        self.rule = pn.widgets.Select(label="Added mass", options=RULES, value="strip", width=260)
        self.full = pn.widgets.Checkbox(label="full 6x6 (couplings)", value=True)
        self.damping = pn.widgets.Select(label="Quadratic damping", options=DAMPING, value="scaled", width=280)
        self.reset = pn.widgets.Button(label="RRC ROV II example", color="success",
                                       css_classes=["rda-designer-example"])
        self.table = ComponentTable(self.example.components)
        self.trim_bg = pn.widgets.FloatInput(label="target BG [m]", value=0.048, step=0.005, width=120)
        self.trim_float_z = pn.widgets.FloatInput(label="float z [m]", value=-0.2, step=0.01, width=120)
        self.trim_ballast_z = pn.widgets.FloatInput(label="ballast z [m]", value=0.2, step=0.01, width=120)
        self.trim_button = pn.widgets.Button(label="Add float and ballast for neutral buoyancy",
                                             css_classes=["rda-designer-trim"])
        self.trim_info = panes.HTML("", css_classes=["rda-designer-trim-info"])
        self.alert = Message(kind="danger", css_classes=["rda-designer-error"])
        self.results = panes.HTML("", sizing_mode="stretch_width", css_classes=["rda-designer-results"])
        self.sketch = ThreeView()
        self.formulas = Formulas()
        self.tether = TetherSection(rho=1024.0)
        self.download = pn.widgets.FileDownload(callback=self._toml, filename="designed_vehicle.toml",
                                                label="Download vehicle TOML", css_classes=["rda-designer-download"])
        self.open_button = pn.widgets.Button(label="Open in Simulate", color="primary",
                                             css_classes=["rda-designer-open"])
        self.open_button.on_click(self._on_open)
        self.table.param.watch(self._on_change, ["components", "error"])
        for w in (self.name_input, self.water, self.rule, self.full, self.damping):
            w.param.watch(self._on_change, "value")
        self.reset.on_click(self._on_reset)
        self.trim_button.on_click(self._on_trim)
        self.recalculate()

    # ------------------------------------------------------------------ callbacks (under the document lock)
    @locked
    def _on_change(self, event=None):
        self.recalculate()

    @locked
    def _on_open(self, event=None):
        self.open_in_simulate()

    @locked
    def _on_reset(self, event=None):
        self.load_example()

    @locked
    def _on_trim(self, event=None):
        self.trim()

    def internal_error(self, exc):
        """A callback failed unexpectedly: say so (reference id); the page stays usable."""
        self.alert.show(describe("Vehicle designer", exc))

    def load_example(self):
        """Back to the RRC ROV II example design."""
        self.table.set_components(self.example.components)

    def trim(self):
        """Append the float and ballast that make the design neutral with the target BG (core: trim_design)."""
        try:
            trimmed, sol = rd.trim_design(self.design, self.trim_bg.value, (0.0, 0.0, self.trim_float_z.value),
                                          (0.0, 0.0, self.trim_ballast_z.value))
        except Exception as exc:  # noqa: BLE001
            self.alert.show(describe("Trim", exc))
            return
        self.trim_info.object = (f"Added float {_fmt(sol.float_volume, 4)} m³ ({_fmt(sol.float_mass, 4)} kg) and "
                                 f"ballast {_fmt(sol.ballast_volume, 4)} m³ ({_fmt(sol.ballast_mass, 4)} kg).")
        self.table.set_components(trimmed.components)

    def current_design(self):
        """The :class:`Design` the inputs describe (raises naming the field)."""
        if self.table.error:
            raise rd.DesignError("table", self.table.error)
        return self.example.replace(name=self.name_input.value or "designed vehicle", components=self.table.components,
                                    water=self.water.value, added_mass_rule=self.rule.value,
                                    added_mass_full=self.full.value, damping_method=self.damping.value,
                                    scale_lengths=self.example.scale_lengths if self.damping.value == "scaled"
                                    else None)

    def recalculate(self):
        """Rebuild the design from the inputs and show its calculation (errors keep the last results)."""
        try:
            design = self.current_design()
            result = rd.calculate(design)
        except Exception as exc:  # noqa: BLE001 - shown with the component and field
            self.alert.show(describe("Design", exc))
            return
        self.alert.clear()
        self.design, self.result = design, result
        self.tether.rho = design.rho
        self.results.object = results_html(design, result)
        with_document_lock(self.sketch.show, design.components, result.mass.cg, result.hydro.cb,
                           on_error=self.internal_error)
        self.formulas.show(design, result)
        self.recalculations += 1

    def vehicle_toml(self):
        """TOML text of the current design's vehicle file."""
        return rd.vehicle_toml(self.design, self.result)

    def open_in_simulate(self):
        """Hand the current design's vehicle file to the Simulate page (via the shell)."""
        if self.result is None:
            return
        name = (self.name_input.value or "designed_vehicle").strip().replace(" ", "_")
        self.handoff = (f"{name}.toml", self.vehicle_toml())

    def _toml(self):
        try:
            return io.StringIO(self.vehicle_toml())
        except Exception as exc:  # noqa: BLE001
            self.alert.show(describe("Vehicle file", exc))
            return None

    def __panel__(self):
        def title(text):
            return panes.HTML(f'<h3 class="rda-section-title">{text}</h3>', sizing_mode="stretch_width")
        return pn.Column(
            title("Components"),
            panes.HTML("<small>Body frame: x forward, y starboard, z down; sizes in metres. Give mass "
                         "<i>or</i> density. Box: length × width × height; cylinder: length × D (width column) "
                         "along its axis; sphere: D (width column). Flooded parts give no buoyancy; "
                         "untick <i>hydrodynamic</i> to keep a part out of added mass and drag. A <i>cad</i> row takes "
                         "whole-vehicle or sub-assembly values: mass, CG (x, y, z), inertia about its CG and "
                         "displaced volume (CB at its CG).</small>"),
            self.table,
            pn.FlexBox(self.name_input, self.water, self.rule, self.damping, self.full, sizing_mode="stretch_width"),
            pn.FlexBox(self.reset, self.download, self.open_button, sizing_mode="stretch_width"),
            pn.FlexBox(self.trim_bg, self.trim_float_z, self.trim_ballast_z, self.trim_button, self.trim_info,
                       sizing_mode="stretch_width"),
            self.alert,
            pn.FlexBox(pn.Column(title("Results"), self.results, width=520),
                       pn.Column(title("Sketch (CG red, CB blue)"), self.sketch, min_width=320,
                                 sizing_mode="stretch_width"),
                       sizing_mode="stretch_width"),
            title("Derivation with this design's numbers"), self.formulas,
            title("Tether"), self.tether,
            sizing_mode="stretch_width")
