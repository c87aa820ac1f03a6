"""The 3-D view of a run: trajectory, the vehicle's attitude along it, and the pipe; rotatable, with a time slider.

A :class:`View3D` is a Panel ``JSComponent`` whose module (``static/js/view3d.js``)
draws with three.js r187 (``static/vendor/three/``, from the npm package, MIT;
served by ``panel serve --static-dirs rda-static=static``: nothing comes from the
internet) through its SVG renderer, so no WebGL is needed.  Mouse: drag to
rotate, wheel to zoom, right-drag to pan; the slider (or Play) moves the vehicle
along the run.

Fossen's NED frame is drawn with depth downwards.  The vehicle is a box with the
volume the vehicle displaces when neutrally buoyant (mass / rho, proportions
1 : 0.6 : 0.5, length along the bow), a red cone on the bow and a fin on top,
posed by the run's phi, theta, psi (zyx convention) at each shown sample.  A long
run is decimated for display: at most :data:`MAX_POINTS` of its samples are
shown (every k-th, the last always), at their exact values, and the view says
how many of how many.

Reusable: ``View3D.from_result(res, pipe=None)`` for any ``rda.simulate``
result (the Simulate page can show one); :func:`view_data` builds the data from
plain arrays (the Pipeline page's worker output).
"""

import pathlib

import param
from panel.custom import JSComponent

from rda_app.components.view3d_data import MAX_POINTS, body_size, shown_indices, view_data
from rda_app.theme import STATIC_URL

_JS = pathlib.Path(__file__).resolve().parents[2] / "static" / "js" / "view3d.js"
_VENDOR = f"./{STATIC_URL}/vendor/three"


class View3D(JSComponent):
    """The 3-D view (module docstring).  Set :attr:`data` (from :func:`view_data`) to show a run.

    Attributes
    ----------
    data : dict or None
        What is drawn (None: nothing yet, :attr:`empty_text` is shown).
    height_px : int
        Height of the drawing [px].
    """

    data = param.Dict(default=None, allow_None=True)
    height_px = param.Integer(default=420, bounds=(200, 2000))
    empty_text = param.String(default="No run yet.")
    serial = param.Integer(default=0, doc="Runs shown so far (data-serial of the view).")

    _esm = _JS
    _importmap = {"imports": {"three": f"{_VENDOR}/three.core.js", "three/addons/": f"{_VENDOR}/addons/"}}
    _stylesheets = ["""
.rda-view3d { display: flex; flex-direction: column; gap: 6px; width: 100%; }
.rda-view3d-stage { width: 100%; border: 1px solid #dee2e6; border-radius: 4px; overflow: hidden; cursor: grab; }
.rda-view3d-stage svg { display: block; }
.rda-view3d-bar { display: flex; align-items: center; gap: 8px; flex-wrap: wrap; font-size: 0.9rem; }
.rda-view3d-time { flex: 1 1 200px; min-width: 120px; }
.rda-view3d-clock { font-variant-numeric: tabular-nums; min-width: 12em; }
.rda-view3d-note { font-size: 0.8rem; color: #555; line-height: 1.25; }
"""]

    def show(self, data):
        """Show a run (``view_data(...)``), or nothing (None)."""
        self.serial += 1
        self.data = None if data is None else {**data, "serial": self.serial}      # a new run is always redrawn

    @classmethod
    def from_result(cls, res, pipe=None, **params):
        """A view of an ``rda.simulate`` result (``res.t``, ``res.eta``), with a :class:`rda.guidance.Pipeline`."""
        P = None
        if pipe is not None:
            _, P = pipe.sample(max(200, min(2000, int(pipe.length * 4))))
        mass = getattr(getattr(res.plant, "vehicle", None), "mass", 100.0)
        view = cls(**params)
        view.show(view_data(res.t, res.eta, P, mass=mass))
        return view


__all__ = ["View3D", "view_data", "shown_indices", "body_size", "MAX_POINTS"]
