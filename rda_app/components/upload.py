"""A file input that refuses large files in the browser and sends small ones as text.

Why not ``pn.widgets.FileInput``: it sends any file, base64-encoded, in one
websocket message; a file larger than the server's websocket limit closes the
connection (the page dies) and a large one would be decoded on the event
loop.  This input checks the size in the browser first
(:data:`MAX_UPLOAD_BYTES`, the documented limit), says at once what happens
("Checking ...", "too large"), decodes the file as UTF-8 in the browser and
sends the text.  The server side (:mod:`rda_app.components.vehicle_picker`)
parses and validates it in a worker process.

The websocket limit of ``panel serve`` (``--websocket-max-message-size``,
README and Dockerfile) is :data:`WEBSOCKET_MAX_MESSAGE_BYTES` (2 MiB): above
the largest message an accepted file can make (its text JSON-encoded, at most
six bytes per control character, 1.5 MiB for 256 KiB), far below Bokeh's
default of 20 MB.
"""

import param
from panel.custom import JSComponent

#: Largest vehicle file accepted [bytes] (README, "Vehicle files").  Built-in files are 2-6 kB.
MAX_UPLOAD_BYTES = 256 * 1024
#: ``panel serve --websocket-max-message-size`` (README command, Dockerfile CMD): 2 MiB.
WEBSOCKET_MAX_MESSAGE_BYTES = 2 * 1024 * 1024


def human_size(n):
    """``"12.3 KiB"`` for a byte count (binary units, as the README's limit)."""
    if n < 1024:
        return f"{n} bytes"
    if n < 1024 * 1024:
        return f"{n / 1024:.1f} KiB".replace(".0 KiB", " KiB")
    return f"{n / 1024 / 1024:.1f} MiB".replace(".0 MiB", " MiB")


class TextFileInput(JSComponent):
    """``<input type=file>``: a chosen file arrives as :attr:`upload`, or is refused in the browser.

    Attributes
    ----------
    upload : dict or None
        ``{"serial", "filename", "size", "text"}`` of the last accepted file.
    refused : dict or None
        ``{"serial", "filename", "size", "reason"}`` of the last file refused in
        the browser (too large, not UTF-8, unreadable).
    """

    label = param.String(default="Upload a file")
    accept = param.String(default="")
    max_bytes = param.Integer(default=MAX_UPLOAD_BYTES)
    what = param.String(default="vehicle files", doc="What the size limit names in the refusal.")
    upload = param.Dict(default=None, allow_None=True)
    refused = param.Dict(default=None, allow_None=True)
    serial = param.Integer(default=0, doc="Files chosen so far (set by the browser).")

    _esm = r"""
export function render({ model, el }) {
  const box = document.createElement("label");
  box.className = "rda-file";
  const title = document.createElement("span");
  title.className = "rda-file-title";
  const input = document.createElement("input");
  input.type = "file";
  const note = document.createElement("span");
  note.className = "rda-file-note";
  note.setAttribute("aria-live", "polite");
  box.append(title, input);
  el.append(box, note);
  const sync = () => {
    title.textContent = model.label;
    input.accept = model.accept || "";
    input.setAttribute("aria-label", model.label);
  };
  sync();
  model.on("label", sync);
  model.on("accept", sync);
  const kb = (n) => (n < 1024 ? `${n} bytes` : n < 1048576 ? `${(n / 1024).toFixed(1)} KiB`
                    : `${(n / 1048576).toFixed(1)} MiB`).replace(".0 ", " ");
  const refuse = (serial, file, reason) => {
    note.textContent = `${file.name}: ${reason}`;
    note.dataset.state = "refused";
    model.refused = {serial: serial, filename: file.name, size: file.size, reason: reason};
    input.value = "";
  };
  input.addEventListener("change", async () => {
    const file = input.files && input.files[0];
    if (!file) return;
    const serial = model.serial + 1;
    model.serial = serial;
    if (file.size > model.max_bytes) {
      refuse(serial, file, `too large (${kb(file.size)}; ${model.what} are limited to ${kb(model.max_bytes)})`);
      return;
    }
    note.textContent = `Reading ${file.name} (${kb(file.size)})...`;
    note.dataset.state = "reading";
    let text;
    try {
      const bytes = await file.arrayBuffer();
      text = new TextDecoder("utf-8", {fatal: true}).decode(bytes);
    } catch (err) {
      refuse(serial, file, err instanceof TypeError ? "not UTF-8 text" : `could not be read (${err})`);
      return;
    }
    note.textContent = `Checking ${file.name} (${kb(file.size)})...`;
    note.dataset.state = "sent";
    model.upload = {serial: serial, filename: file.name, size: file.size, text: text};
    input.value = "";
  });
  model.on("msg:custom", (msg) => {
    note.textContent = msg.text || "";
    note.dataset.state = msg.state || "";
  });
}
"""

    _stylesheets = ["""
.rda-file { display: flex; flex-direction: column; gap: 4px; font-size: 0.9rem; }
.rda-file-title { font-weight: 500; }
.rda-file input { font-size: 0.9rem; }
.rda-file-note { display: block; font-size: 0.85rem; color: #555; margin-top: 2px; min-height: 1em; }
.rda-file-note[data-state="refused"] { color: #842029; }
"""]

    def note(self, text, state=""):
        """Replace the line under the input (as text) in the browser."""
        self._send_msg({"text": str(text), "state": state})
