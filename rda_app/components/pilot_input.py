"""The pilot's input on the Pilot page: keyboard and gamepad -> demands sent to the server.

A Panel ``JSComponent`` whose script is ``static/js/pilot_input.js`` (read
from the repository and sent with the page; nothing is loaded from the
internet).  Keys (W/S surge, A/D sway, R/F or PageUp/PageDown heave, Q/E yaw)
give full demands while held; the first gamepad's sticks (standard mapping:
left stick surge and sway, right stick yaw and heave) give proportional ones,
with a dead zone of 0.1.  Every change sets :attr:`PilotInput.demand` and
increments :attr:`PilotInput.seq`; the browser keeps the time each ``seq``
was sent (``window.__rdaPilotSent``), for the latency benchmark.
"""

from pathlib import Path

import panel as pn
import param

SCRIPT = Path(__file__).resolve().parents[2] / "static" / "js" / "pilot_input.js"

#: (keys, what they do) for the key map shown on the page
KEY_MAP = (("W / S", "surge forward / back"), ("A / D", "sway to port / starboard"),
           ("R / F, PageUp / PageDown", "heave up / down"), ("Q / E", "yaw to port / starboard"))


class PilotInput(pn.custom.JSComponent):
    """Demands (surge, sway, heave, yaw), each in [-1, 1], from the browser's keyboard and gamepad."""

    demand = param.List(default=[0.0, 0.0, 0.0, 0.0], item_type=(int, float),
                        doc="Surge, sway, heave, yaw demands in [-1, 1].")
    seq = param.Integer(default=0, doc="Number of demand changes the browser sent.")

    _esm = SCRIPT

    _stylesheets = [".rda-pilot-gamepad { font-size: 0.8rem; color: #555; }"]
