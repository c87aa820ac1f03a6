"""Choosing a vehicle: the built-in library or an uploaded TOML file.

An uploaded file is refused in the browser when it is larger than
:data:`~rda_app.components.upload.MAX_UPLOAD_BYTES` or not UTF-8; otherwise
its text is parsed and validated by ``rda.vehicles.loads`` in a worker
process (:func:`rda_app.jobs.check_vehicle_file`), so the server keeps
serving every session meanwhile.  The page says "Checking ..." and then what
happened: the vehicle is used, or the loader's message (key and reason) is
shown and the current vehicle is kept.  Everything from the file is shown as
text (:mod:`rda_app.components.text`).
"""

import asyncio

import panel as pn
import param

import rda_core as rda
from rda_app import jobs
from rda_app.components import panes
from rda_app.components.errors import InputError, describe
from rda_app.components.text import Message, esc
from rda_app.components.upload import MAX_UPLOAD_BYTES, TextFileInput, human_size
from rda_app.document import batched, locked, run_locked
from rda_app.runner import VehicleSource

UPLOAD_KEY = "__upload__"
UPLOAD_SUFFIX = " (uploaded)"
#: seconds a vehicle file may take to check before the worker is stopped
CHECK_TIMEOUT = 20.0


def describe_vehicle(vehicle):
    """HTML with the vehicle's name, description and provenance (all escaped)."""
    name = getattr(vehicle, "name", "") or type(vehicle).__name__
    parts = [f'<p class="rda-vehicle-name"><b>{esc(name)}</b></p>']
    description = getattr(vehicle, "description", "") or ""
    if description:
        parts.append(f'<p class="rda-vehicle-description">{esc(description)}</p>')
    params = getattr(vehicle, "params", None)
    data = getattr(params, "data", None)
    prov = data.get("provenance") if isinstance(data, dict) else getattr(vehicle, "provenance", None)
    if isinstance(prov, dict) and prov:
        items = "".join(f"<li><i>{esc(str(k).replace('_', ' '))}</i>: {esc(v)}</li>" for k, v in prov.items())
        parts.append(f"<details><summary>Provenance</summary><ul>{items}</ul></details>")
    elif isinstance(prov, str) and prov:
        parts.append(f"<p><i>Source</i>: {esc(prov)}</p>")
    return "".join(parts)


def library_label(name, titles=None):
    """The label the picker offers library vehicle ``name`` under: ``"<title> (<name>)"``."""
    return f"{(titles or rda.vehicles.titles())[name]} ({name})"


class VehiclePicker(pn.viewable.Viewer):
    """Select a library vehicle or upload one; errors are shown beside the upload.

    Attributes
    ----------
    vehicle : object
        The current vehicle (a model of the rda_core protocol).  It only
        changes to a vehicle that loaded without error.
    source : VehicleSource
        Where :attr:`vehicle` came from (a worker process reloads it).
    checking : bool
        An uploaded file is being checked.
    """

    vehicle = param.Parameter(doc="The chosen, successfully loaded vehicle.")
    key = param.String(default="rrc_rov2", doc="Library name, or UPLOAD_KEY.")
    checking = param.Boolean(default=False)

    def __init__(self, **params):
        super().__init__(**params)
        self._uploaded = None
        self._checks = 0
        self.source = VehicleSource(self.key)
        names = rda.vehicles.available()
        if self.key not in names and names:
            self.key = names[0]
        titles = rda.vehicles.titles()
        self.select = pn.widgets.Select(label="Vehicle", options={library_label(n, titles): n for n in names},
                                        value=self.key, sizing_mode="stretch_width")
        self.upload = TextFileInput(label=f"Upload a vehicle file (TOML, at most {human_size(MAX_UPLOAD_BYTES)})",
                                    accept=".toml", max_bytes=MAX_UPLOAD_BYTES, sizing_mode="stretch_width",
                                    css_classes=["rda-upload"])
        self.status = Message(kind="info", css_classes=["rda-upload-status"])
        self.alert = Message(kind="danger", css_classes=["rda-upload-error"])
        self.info = panes.HTML("", sizing_mode="stretch_width", css_classes=["rda-vehicle-info"])
        self.select.param.watch(self._on_select, "value")
        self.upload.param.watch(self._on_upload, "upload")
        self.upload.param.watch(self._on_refused, "refused")
        self._load_library(self.key)

    # ------------------------------------------------------------------ actions
    def choose(self, name):
        """Select a library vehicle by name (as the user would)."""
        self.select.value = name
        if self.key != name:
            self._load_library(name)

    def load_text(self, text, filename="upload.toml"):
        """Validate and use a vehicle file's text at once (in this process; small files only).

        Used for files the app made itself (the designer's hand-off).

        Returns
        -------
        bool
            True when the file was accepted.
        """
        try:
            self._check_size(text, filename)
            vehicle = rda.vehicles.loads(text, source=filename)
        except Exception as exc:  # noqa: BLE001 - every failure becomes a message
            self._error(describe(f"Vehicle file {filename}", exc))
            return False
        self._use_upload(vehicle, text, filename)
        return True

    async def check_upload(self, text, filename="upload.toml"):
        """Validate an uploaded file in a worker process and use it (the latest upload wins).

        Returns
        -------
        bool
            True when the file was accepted.
        """
        self._checks += 1
        mine = self._checks
        try:
            size = self._check_size(text, filename)
            await run_locked(self._begin_check, filename, size)
            parts = await jobs.Job("vehicle_file").run(jobs.check_vehicle_file, (text, filename), timeout=CHECK_TIMEOUT)
            vehicle = parts[0] if parts and parts[0] is not None else \
                await asyncio.to_thread(rda.vehicles.loads, text, source=filename)
        except Exception as exc:  # noqa: BLE001 - every failure becomes a message
            message = describe(f"Vehicle file {filename}", exc)
            if mine == self._checks:
                await run_locked(self._end_check, message)
            return False
        if mine != self._checks:  # a newer upload is being checked: it decides
            return False
        await run_locked(self._use_upload, vehicle, text, filename)
        return True

    # ------------------------------------------------------------------ callbacks
    @locked
    def _on_select(self, event):
        if str(event.new).endswith(UPLOAD_SUFFIX):
            if self._uploaded is not None and self.vehicle is not self._uploaded[0]:
                self._switch(UPLOAD_KEY, self._uploaded[1], self._uploaded[0])
            return
        self._load_library(event.new)

    async def _on_upload(self, event):
        data = event.new
        if not data:
            return
        await self.check_upload(str(data.get("text", "")), str(data.get("filename") or "upload.toml"))

    @locked
    def _on_refused(self, event):
        data = event.new
        if not data:
            return
        self._checks += 1  # a refused file also supersedes a check in progress
        filename = data.get("filename") or "upload"
        self.status.clear()
        self.checking = False
        self._error(f"Vehicle file {filename}: {data.get('reason', 'refused')}. The current vehicle is kept.")

    def internal_error(self, exc):
        """A callback failed unexpectedly: say so, keep the page usable."""
        self.checking = False
        self.status.clear()
        self._error(describe("Vehicle", exc))

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _check_size(text, filename):
        size = len(text.encode("utf-8", "surrogatepass"))
        if size > MAX_UPLOAD_BYTES:
            raise InputError(f"too large ({human_size(size)}; vehicle files are limited to "
                             f"{human_size(MAX_UPLOAD_BYTES)})")
        return size

    def _begin_check(self, filename, size):
        self.checking = True
        self.alert.clear()
        self.status.show(f"Checking {filename} ({human_size(size)})...", "info")

    def _end_check(self, message):
        self.checking = False
        self.status.clear()
        self.upload.note("")
        self._error(message + ("" if "internal error" in message else " The current vehicle is kept."))

    def _use_upload(self, vehicle, text, filename):
        self.checking = False
        self._uploaded = (vehicle, VehicleSource(toml=text, filename=filename))
        label = f"{filename}{UPLOAD_SUFFIX}"
        options = {k: v for k, v in self.select.options.items() if not str(v).endswith(UPLOAD_SUFFIX)}
        self._clear()
        self._switch(UPLOAD_KEY, self._uploaded[1], vehicle)
        # options and value together (the vehicle is already in use: _on_select has nothing to
        # do): options without the current value would make the rendered Select fall back to
        # its first library vehicle, loaded and drawn by every page for nothing
        self.select.param.update(options={**options, label: label}, value=label)
        self.status.show(f"Loaded {filename}: {getattr(vehicle, 'name', '') or 'vehicle'}.", "success")
        self.upload.note("")

    def _load_library(self, name):
        try:
            vehicle = rda.vehicles.load(name)
        except Exception as exc:  # noqa: BLE001
            self._error(describe(f"Vehicle {name}", exc))
            return
        self._clear()
        self.status.clear()
        self._switch(name, VehicleSource(name), vehicle)

    def _switch(self, key, source, vehicle):
        """Use ``vehicle`` (the pages watching :attr:`vehicle` redraw for it, in the same message)."""
        with batched():
            self.key = key
            self.source = source
            self.vehicle = vehicle
            self.info.object = describe_vehicle(vehicle)

    def _error(self, message):
        self.alert.show(message, "danger")

    def _clear(self):
        self.alert.clear()

    def __panel__(self):
        return pn.Column(self.select, self.upload, self.status, self.alert, self.info, sizing_mode="stretch_width")
