"""The About page: what RDA is, the paper it re-creates, and how to cite."""

import panel as pn

import rda_core as rda
from rda_app.components import panes

PAPER = ("Chin, C. S., Lau, M. W. S., Low, E., Seet, G. G. L.: "
         "*Software for modelling and simulation of a remotely-operated vehicle (ROV)*. "
         "International Journal of Simulation Modelling 5(3), 114-125 (2006).")

BIBTEX = """@article{chin2006rda,
  author  = {Chin, C. S. and Lau, M. W. S. and Low, E. and Seet, G. G. L.},
  title   = {Software for modelling and simulation of a remotely-operated vehicle ({ROV})},
  journal = {International Journal of Simulation Modelling},
  volume  = {5},
  number  = {3},
  pages   = {114--125},
  year    = {2006}
}"""

TEXT = f"""
## About RDA

**RDA (ROV Design and Analysis)** is an open-source Python toolbox and web app for modelling,
simulating and designing controllers for underwater remotely operated vehicles (ROVs).
It re-creates, in Python, the MATLAB/Simulink RDA toolbox of the paper below, which modelled the
RRC ROV II of the Robotic Research Centre, Nanyang Technological University, and provided a means
"to simulate the mathematical models of ROV and the control system design before planning for
final hardware implementation".

The numerics live in the headless package `rda_core` (usable from scripts and notebooks); this app
only collects your choices and shows what `rda_core` computes.

### The paper

{PAPER}

### How to cite

If you use RDA in teaching or research, please cite the paper above, and mention the software
("RDA, ROV Design and Analysis, version {rda.__version__}"). BibTeX:
"""


class AboutPage(pn.viewable.Viewer):
    """Static text; no state."""

    def __panel__(self):
        return pn.Column(
            panes.Markdown(TEXT, sizing_mode="stretch_width"),
            panes.Markdown(f"```bibtex\n{BIBTEX}\n```", sizing_mode="stretch_width",
                             css_classes=["rda-bibtex"]),
            panes.Markdown(
                "Conventions: SI units (angles in degrees on screen, radians in the core), NED earth "
                "frame (z down), SNAME notation. Built-in vehicles record their sources in their files; "
                "the Simulate page shows them under *Provenance*.", sizing_mode="stretch_width"),
            sizing_mode="stretch_width", max_width=900)
