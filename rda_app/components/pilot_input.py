"""The pilot's input on the Pilot page: keyboard and gamepad -> demands sent to the server.

A Panel ``JSComponent`` whose script is ``static/js/pilot_input.js`` (read
from the repository and sent with the page; nothing is loaded from the
internet).  Keys (W/S surge, A/D sway, R/F or PageUp/PageDown heave, Q/E yaw)
give full demands while held; the first gamepad's sticks (standard mapping:
left stick surge and sway, right stick yaw and heave) give proportional ones,
with a dead zone of 0.1.  Every change is sent as one message
``{"command": [seq, surge, sway, heave, yaw]}`` (``model.send_msg``: Bokeh
hands it to the session at once, under its lock, where a change of a
synced property would wait for a later turn of the server's event loop),
which sets :attr:`PilotInput.command`, and from it :attr:`PilotInput.demand`
and :attr:`PilotInput.seq` together; the browser keeps the time each ``seq``
was sent (``window.__rdaPilotSent``), for the latency benchmark.  Flow
control: at each animation frame in which the plan view's vehicle source
(``rda-pilot-vehicle``) holds a new ``frame`` number, the browser sends
``{"acked": frame}``, which sets :attr:`PilotInput.acked` and calls the
:meth:`PilotInput.on_ack` callbacks, so the server never sends faster than
the browser draws.  ``acked`` is a plain attribute, not a parameter: 20
acknowledgements a second through Panel's parameter sync would cost the
server more than the simulation.
"""

import logging
import math
from pathlib import Path

import panel as pn
import param

SCRIPT = Path(__file__).resolve().parents[2] / "static" / "js" / "pilot_input.js"
LOG = logging.getLogger("rda_app.pilot")


def _is_int(v):
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _is_command(v):
    return (isinstance(v, list) and len(v) == 5 and _is_int(v[0])
            and all(isinstance(d, (int, float)) and not isinstance(d, bool) and math.isfinite(d) for d in v[1:]))

#: (keys, what they do) for the key map shown on the page
KEY_MAP = (("W / S", "surge forward / back"), ("A / D", "sway to port / starboard"),
           ("R / F, PageUp / PageDown", "heave up / down"), ("Q / E", "yaw to port / starboard"))


class PilotInput(pn.custom.JSComponent):
    """Demands (surge, sway, heave, yaw), each in [-1, 1], from the browser's keyboard and gamepad."""

    demand = param.List(default=[0.0, 0.0, 0.0, 0.0], item_type=(int, float),
                        doc="Surge, sway, heave, yaw demands in [-1, 1].")
    seq = param.Integer(default=0, doc="Number of demand changes the browser sent.")
    readout = param.Dict(default={}, doc="Readouts: ``rows`` [(label, text)] and t, ticks, rt, held, running "
                                         "(written as text, and as data-* attributes of the table for tests).")

    command = param.List(default=[0, 0.0, 0.0, 0.0, 0.0],
                         doc="What the browser sends: [seq, surge, sway, heave, yaw], one change (atomic).")

    #: processed at once, not after Panel's 50 ms debounce of browser-side changes (a pilot's key is urgent)
    _priority_changes = ["command"]

    def __init__(self, **params):
        super().__init__(**params)
        self.acked = 0              # the last plot update (``frame``) the browser has drawn
        self._ack_callbacks = []

    def on_ack(self, callback):
        """Call ``callback()`` after each acknowledgement (:attr:`acked` is then the frame drawn)."""
        self._ack_callbacks.append(callback)

    @param.depends("command", watch=True)
    def _on_command(self):
        seq, *demand = self.command
        self.param.update(demand=[float(d) for d in demand], seq=int(seq))

    def _handle_msg(self, data):
        """A message of the browser: ``{"command": [seq, 4 demands]}`` or ``{"acked": frame}``.

        Anything else (not ours: a hostile or broken page) is logged and ignored.
        """
        if isinstance(data, dict) and _is_int(data.get("acked")):
            self.acked = int(data["acked"])
            for callback in self._ack_callbacks:
                callback()
        elif isinstance(data, dict) and _is_command(data.get("command")):
            self.command = [int(data["command"][0]), *(float(v) for v in data["command"][1:])]
        else:
            LOG.warning("pilot input: ignored a message that is neither a command nor an acknowledgement: %.200r",
                        data)

    _esm = SCRIPT

    _stylesheets = [".rda-pilot-gamepad { font-size: 0.8rem; color: #555; display: block; margin: 2px 0 4px; }",
                    ".rda-pilot-readout { font-variant-numeric: tabular-nums; font-size: 0.95rem; margin: 0; "
                    "border-collapse: collapse; } .rda-pilot-readout td { padding: 1px 8px 1px 0; }"]
