"""The page side of a long job: its button, Cancel, progress, status line and message.

A page makes one :class:`JobPanel` per kind of long work, connects the
button to its own ``async`` callback, and runs the work with
:meth:`JobPanel.run`; everything else is done here, the same on every page:

* the button is disabled and Cancel enabled while the job is queued or runs;
* the status line says ``Waiting for a worker (n ahead)...`` while the job is
  queued (the server's pool is bounded, :mod:`rda_app.jobs`), then
  ``Running...`` with the progress bar, then what happened;
* errors become the message (the field and the reason, or an internal-error
  reference), a cancel or a time limit a warning; the previous results stay;
* when the browser session has closed, nothing is shown any more (the job
  was cancelled by the server; there is no page to update).

CSS classes (for tests and styling), with ``prefix`` e.g. ``"rda-analysis"``:
``{prefix}-run`` (button), ``{prefix}-cancel``, ``{prefix}-progress``,
``{prefix}-status`` (the status line's span, with ``data-state`` =
``idle|queued|running|done|failed|cancelled`` and ``data-position``) and
``{prefix}-error`` (the message).
"""

import time

import panel as pn
import param

import rda_core as rda
from rda_app import jobs
from rda_app.components import panes
from rda_app.components.errors import describe
from rda_app.components.text import Message, esc
from rda_app.document import batched, run_locked, with_document_lock


def progress_updater(progress, on_error=None):
    """``on_progress(fraction)`` for one job: ``progress`` shows the whole percent, set under the document
    lock only when it changes (one message per percent, not one per report of the worker)."""
    last = -1

    def on_progress(fraction):
        nonlocal last
        percent = int(round(100 * fraction))
        if percent != last:
            last = percent
            with_document_lock(setattr, progress, "value", percent, on_error=on_error)
    return on_progress


def set_job_controls(running, button, cancel_button, progress):
    """A job's controls running or idle: the button disabled and Cancel enabled while it runs, the
    progress bar from 0 when it starts (the pages that lay these parts out themselves use it too)."""
    button.disabled = running
    cancel_button.disabled = not running
    if running:
        progress.value = 0


class JobPanel(pn.viewable.Viewer):
    """Button, Cancel, progress bar, status line and message of one kind of job.

    Parameters
    ----------
    label : str
        The button's label ("Analyse", "Run tether sweep", ...).
    kind : str
        The job kind (a key of :data:`rda_app.jobs.LIMITS`: its time limit).
    prefix : str
        CSS class prefix of the parts.
    idle : str
        Status text before the first run.
    what : str
        How messages name the work ("Analysis: ...").
    """

    running = param.Boolean(default=False, doc="A job is queued or running.")
    state = param.String(default="idle")

    def __init__(self, label, kind, prefix="rda-job", idle="", what=None, button_css=(), **params):
        super().__init__(**params)
        self.kind = kind
        self.prefix = prefix
        self.what = what or label
        self.job = None
        self.button = pn.widgets.Button(label=label, color="primary",
                                        css_classes=[f"{prefix}-run", *button_css])
        self.cancel_button = pn.widgets.Button(label="Cancel", color="warning", disabled=True,
                                               css_classes=[f"{prefix}-cancel"])
        self.cancel_button.on_click(lambda event: self.cancel())
        self.progress = pn.indicators.Progress(value=0, max=100, height=14, sizing_mode="stretch_width",
                                               bar_color="primary", visible=False,
                                               css_classes=[f"{prefix}-progress"])
        self.status = panes.HTML(self._status_html("idle", idle), sizing_mode="stretch_width")
        self.message = Message(kind="danger", css_classes=[f"{prefix}-error"])

    # ------------------------------------------------------------------ display
    def _status_html(self, state, text, position=0):
        return (f'<span class="rda-status {self.prefix}-status" data-state="{state}" '
                f'data-position="{position}">{esc(text)}</span>')

    def set_status(self, state, text, position=0):
        """Show ``text`` in the status line (as text)."""
        self.state = state
        self.status.object = self._status_html(state, text, position)

    def _set_running(self, running):
        """The parts' running or idle state: one message to the browser (``batched``), not one per part."""
        with batched():
            self.running = running
            set_job_controls(running, self.button, self.cancel_button, self.progress)
            self.progress.visible = running
            if running:
                self.message.clear()

    def _on_queue(self, position):
        if position > 0:
            ahead = "next in line" if position == 1 else f"{position - 1} ahead"
            with_document_lock(self.set_status, "queued",
                               f"Waiting for a worker ({ahead}; the server runs at most "
                               f"{jobs.pool().max_workers} jobs at once)...", position)
        else:
            with_document_lock(self.set_status, "running", "Running...")

    def fail(self, message, kind="danger"):
        """Show a message (e.g. a settings error found before the job was started)."""
        self.message.show(message, kind)

    # ------------------------------------------------------------------ running
    async def run(self, target, args=(), on_part=None, done=None):
        """Run ``target(*args, report, cancel)`` as a job of this panel's kind.

        Parameters
        ----------
        target : callable
            A module-level generator function (see :meth:`rda_app.jobs.Job.run`).
        args : tuple
        on_part : callable, optional
            Called on the event loop with each result as it arrives.
        done : str, optional
            Status text after success (default ``"Done in N s."``).

        Returns
        -------
        list or None
            The job's results, or None when it did not succeed (the message
            says why; nothing is shown when the session has closed).
        """
        if self.running:
            return None
        self.job = job = jobs.Job(self.kind)
        await run_locked(self._set_running, True)
        t0 = time.monotonic()
        parts = outcome = None
        try:
            parts = await job.run(target, args, on_part=on_part, on_progress=progress_updater(self.progress),
                                  on_queue=self._on_queue)
        except rda.SimulationCancelled as exc:
            outcome = ("cancelled", f"{self.what} cancelled: {exc}. The previous results are kept.", "warning")
        except jobs.JobTimeout as exc:
            outcome = ("failed", f"{self.what} {exc}. The previous results are kept.", "warning")
        except Exception as exc:  # noqa: BLE001 - shown to the user, field named
            outcome = ("failed", describe(self.what, exc), "danger")
        if job.reason:  # the server stopped it: the session is gone, there is no page to update
            return None
        await run_locked(self._finish, outcome, time.monotonic() - t0, done)
        return parts

    def _finish(self, outcome, seconds, done):
        with batched():
            self._set_running(False)
            if outcome is None:
                self.progress.value = 100
                self.set_status("done", done or f"Done in {seconds:.1f} s.")
                return
            state, text, kind = outcome
            self.set_status(state, "Cancelled; the previous results are kept." if state == "cancelled"
                            else "Failed; the previous results are kept.")
            self.message.show(text, kind)

    def cancel(self):
        """Ask the job (queued or running) to stop."""
        if self.job is not None:
            self.job.cancel.set()

    def __panel__(self):
        return pn.Column(pn.Row(self.button, self.cancel_button), self.progress, self.status, self.message,
                         sizing_mode="stretch_width")
