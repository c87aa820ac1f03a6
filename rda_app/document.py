"""Changing a session's document only under its lock, from any callback.

Bokeh lets a session's document change only while the session's lock is
held.  Panel calls *some* callbacks with the lock held (a widget change
processed on its own), but not others: every ``async`` callback, the rest of
an ``async`` callback after an ``await``, and, in Panel 1.9, a widget change
that is still pending (debounced) when a Bokeh event arrives, e.g. a vehicle
chosen and a button clicked within ~50 ms (Panel then processes both in a
coroutine without the lock).  A change to a raw Bokeh model (a plot's
ColumnDataSource, a new figure) made there fails with ``RuntimeError:
_pending_writes should be non-None when we have a document lock``.

The app therefore routes every callback that changes the page through
:func:`with_document_lock` (or the :func:`locked` decorator, or
:func:`run_locked` from a coroutine):

* outside a server (tests, notebooks), or on the session's thread while its
  lock is held, the function runs at once;
* otherwise it is queued as a next-tick callback of the session, which Bokeh
  runs with the lock held (callbacks run in the order they were queued).

A queued function that fails cannot raise into the caller: its exception
goes to ``on_error`` (the page shows a message), or is logged.
"""

import asyncio
import contextlib
import functools
import logging
import os

import panel as pn
from bokeh.settings import settings as bokeh_settings
from panel.io.state import set_curdoc

LOG = logging.getLogger("rda_app")


def _server_doc():
    """The current session's document, or None outside a server."""
    doc = pn.state.curdoc
    if doc is None or doc.session_context is None:
        return None
    return doc


def lock_held(doc):
    """True when ``doc``'s session lock is held and we are on the server's event-loop thread.

    Bokeh's ``ServerSession`` keeps a list of pending writes exactly while
    its lock is held; changes made then are sent when the lock is released.
    """
    session = getattr(doc.session_context, "_session", None)
    if session is None:  # the session is being created: nothing is connected yet
        return True
    if getattr(session, "_pending_writes", None) is None:
        return False
    try:
        asyncio.get_running_loop()  # a worker thread has none: it must queue
    except RuntimeError:
        return False
    return True


def _guard(fn, on_error):
    """``fn`` wrapped so that an exception goes to ``on_error`` (or the log), never up."""
    @functools.wraps(fn)
    def guarded(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - a queued callback has nobody to raise to
            if on_error is None:
                LOG.exception("callback %r failed", fn)
            else:
                on_error(exc)
            return None
    return guarded


def with_document_lock(fn, *args, on_error=None, **kwargs):
    """Call ``fn(*args, **kwargs)`` holding the session's document lock.

    Parameters
    ----------
    fn : callable
    on_error : callable, optional
        ``on_error(exc)`` when a *queued* call raises (a call made at once
        raises to the caller as usual).

    Returns
    -------
    bool
        True when ``fn`` ran at once, False when it was queued.
    """
    doc = _server_doc()
    if doc is None or lock_held(doc):
        fn(*args, **kwargs)
        return True
    call = _guard(functools.partial(fn, *args, **kwargs), on_error)

    def queued():
        with set_curdoc(doc):
            call()
    doc.add_next_tick_callback(queued)
    return False


async def run_locked(fn, *args, **kwargs):
    """From a coroutine: run ``fn(*args, **kwargs)`` under the document lock and return its result.

    Exceptions of ``fn`` are raised here, in the awaiting coroutine.
    """
    doc = _server_doc()
    if doc is None or lock_held(doc):
        return fn(*args, **kwargs)
    loop = asyncio.get_running_loop()
    future = loop.create_future()

    def queued():
        if future.cancelled():
            return
        with set_curdoc(doc):
            try:
                result = fn(*args, **kwargs)
            except BaseException as exc:  # noqa: BLE001 - handed to the awaiting coroutine
                future.set_exception(exc)
            else:
                future.set_result(result)
    doc.add_next_tick_callback(queued)
    return await future


def locked(method):
    """Decorator for a callback method: its body runs under the document lock.

    A failure of a queued call goes to the object's ``internal_error(exc)``
    when it has one (the page shows a message and stays usable).
    """
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with_document_lock(method, self, *args, on_error=getattr(self, "internal_error", None), **kwargs)
    return wrapper


@contextlib.contextmanager
def batched():
    """Context manager: the changes made inside reach the browser as one PATCH-DOC message.

    Each message makes BokehJS lay out and paint the whole page again.  A vehicle switch on the
    Simulate page was 12 messages (the description, the default scenario's commands, the figures'
    data and layout), and the browser's main thread took 5.8 s for it instead of 3.0 s on this
    project's 2-core machine (Chromium's profiler, 2026-12-24; tests/ui/test_sessions.py checks the
    one message).  The changes are held in order (``pn.io.hold``, policy ``"collect"``) and
    serialised when the block ends, so a model changed inside must stay in the document while it
    changes.  Only under the lock of a session that exists (a callback of :func:`locked` or
    :func:`run_locked`); elsewhere, e.g. while the page is built, it does nothing.
    """
    doc = _server_doc()
    if doc is None or getattr(doc.session_context, "_session", None) is None or not lock_held(doc):
        yield
        return
    with pn.io.hold(doc, policy="collect"):
        yield


def frozen_models():
    """Context manager: the session document's model graph is walked once, when it exits.

    Bokeh walks every model of a document again after each change of its graph,
    including each JS callback Panel attaches while a layout is added (one per
    ``EditableFloatSlider``): 0.9 s of the Controller tuner's 2.8 s page build
    on this project's 2-core machine (py-spy, 2026-12-23).  Frozen, the walk
    happens once, at the end.  Outside a server it does nothing.
    """
    doc = pn.state.curdoc
    return doc.models.freeze() if doc is not None else contextlib.nullcontext()


def skip_session_validation():
    """Let the tests, not every session, run Bokeh's checks of the app's documents.

    Once the app script has built a session's document, Bokeh's server checks its model
    graph (``bokeh.core.validation``: e.g. a glyph reading a column its source lacks) while
    its setting ``validate_doc`` is on, the default, and logs what it finds.  That check took
    60-84 ms of the 0.5-1.3 s page build of the larger pages on this project's 2-core machine
    (2026-12-24), in every session, to warn of result areas that are empty until their first
    result (W-1002, EMPTY_LAYOUT).  tests/app/test_document_validation.py runs the same check
    on every page's document and fails on any error, and on any warning but that one.  Nothing
    is changed when ``BOKEH_VALIDATE_DOC`` is set: an operator can turn the per-session check
    back on.
    """
    if "BOKEH_VALIDATE_DOC" not in os.environ:
        bokeh_settings.perform_document_validation.set_value(False)
