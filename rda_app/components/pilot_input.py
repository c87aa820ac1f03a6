"""The pilot's input on the Pilot page: keyboard and gamepad -> demands sent to the server.

A Panel ``JSComponent`` whose script is ``static/js/pilot_input.js`` (read
from the repository and sent with the page; nothing is loaded from the
internet).  Keys (W/S surge, A/D sway, R/F or PageUp/PageDown heave, Q/E yaw)
give full demands while held; the first gamepad's sticks (standard mapping:
left stick surge and sway, right stick yaw and heave) give proportional ones,
with a dead zone of 0.1.  Every change is sent as one :attr:`PilotInput.command`
``[seq, surge, sway, heave, yaw]``, which sets :attr:`PilotInput.demand` and
:attr:`PilotInput.seq` together; the browser keeps the time each ``seq``
was sent (``window.__rdaPilotSent``), for the latency benchmark.  Flow
control: at each animation frame in which the plan view's vehicle source
(``rda-pilot-vehicle``) holds a new ``frame`` number, the browser sets
:attr:`PilotInput.acked` to it, so the server never sends faster than the
browser draws.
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
    acked = param.Integer(default=0, doc="The last plot update (``frame``) the browser has drawn.")
    readout = param.Dict(default={}, doc="Readouts: ``rows`` [(label, text)] and t, ticks, rt, held, running "
                                         "(written as text, and as data-* attributes of the table for tests).")

    command = param.List(default=[0, 0.0, 0.0, 0.0, 0.0],
                         doc="What the browser sends: [seq, surge, sway, heave, yaw], one change (atomic).")

    #: processed at once, not after Panel's 50 ms debounce of browser-side changes (a pilot's key is urgent)
    _priority_changes = ["command", "acked"]

    @param.depends("command", watch=True)
    def _on_command(self):
        seq, *demand = self.command
        self.param.update(demand=[float(d) for d in demand], seq=int(seq))

    _esm = SCRIPT

    _stylesheets = [".rda-pilot-gamepad { font-size: 0.8rem; color: #555; display: block; margin: 2px 0 4px; }",
                    ".rda-pilot-readout { font-variant-numeric: tabular-nums; font-size: 0.95rem; margin: 0; "
                    "border-collapse: collapse; } .rda-pilot-readout td { padding: 1px 8px 1px 0; }"]
