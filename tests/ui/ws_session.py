"""A browser session without a browser: Bokeh's websocket protocol, spoken by a test.

The load test (``test_load.py``) puts a classroom's sessions on one server.  In a classroom every student's
browser draws on the student's own machine; 30 Chromium pages on the server's 2 cores would measure
Chromium, not the server (measured: for ten Simulate runs at once the pages took 34.7 s of CPU, the
server 1.4 s and its workers 0.9 s).  So each session here is a :class:`ScriptedSession`: it loads
the page over HTTP as a browser does (the server builds the session's document then), opens the
session's websocket with the token of that page, pulls the document, says the document is ready
(Panel's ``onload`` callbacks run then, as they do for a page), and then sends what a page sends when
its user acts: a button's click event and a widget's new value.  It keeps a copy of every model's
attributes, updated by the server's patches, and notes when a patch arrives, so a latency runs from
the moment the click left to the moment the answer arrived (what a browser on another machine would
receive; its drawing is its own).

The framing (header, metadata, content and binary buffers) is Bokeh's own
(:mod:`bokeh.protocol`); what is sent is what BokehJS sends: a ``MessageSent`` event of type
``bokeh_event`` for a click and for ``document_ready``, a ``ModelChanged`` event for a value.  Data
arriving in binary buffers are kept as bytes; :meth:`ScriptedSession.column` decodes a column.
"""

import asyncio
import base64
import concurrent.futures
import re
import time

import numpy as np
from bokeh.client.websocket import WebSocketClientConnectionWrapper
from bokeh.protocol import Protocol
from bokeh.protocol.messages.patch_doc import patch_doc
from bokeh.protocol.receiver import Receiver
from tornado.httpclient import AsyncHTTPClient, HTTPRequest
from tornado.websocket import websocket_connect

TOKEN = re.compile(r'"token":\s*"([^"]+)"')
#: the largest message a session accepts [bytes] (the server's --websocket-max-message-size is smaller)
MAX_MESSAGE = 64 * 2**20
#: the attributes of a layout that hold what it shows (a model's other references, e.g. a callback's
#: arguments, lead elsewhere)
LAYOUT_KEYS = ("children", "child", "tabs")


class SessionClosed(Exception):
    """The server closed the session's websocket."""


def _event(name, entries):
    return {"kind": "MessageSent", "msg_type": "bokeh_event",
            "msg_data": {"type": "event", "name": name, "values": {"type": "map", "entries": entries}}}


class ScriptedSession:
    """One session of ``url``, driven over its websocket (:func:`open_session` makes one)."""

    def __init__(self, ws):
        self._ws = ws
        self._conn = WebSocketClientConnectionWrapper(ws)
        self._receiver = Receiver(Protocol())
        self.models = {}              # id -> {"name": model type, "attributes": {...}}
        self.errors = []              # ERROR messages of the server
        self.patches = []             # the events of each PATCH-DOC message received, in order
        self._changed = asyncio.Event()
        self._reader = None
        self.closed = False

    # ------------------------------------------------------------------ connection
    async def _message(self):
        while True:
            fragment = await self._ws.read_message()
            if fragment is None:
                raise SessionClosed("the server closed the websocket")
            message = await self._receiver.consume(fragment)
            if message is not None:
                return message

    async def _start(self):
        ack = await self._message()
        assert ack.msgtype == "ACK", ack.msgtype
        await Protocol().create("PULL-DOC-REQ").send(self._conn)
        reply = await self._message()
        while reply.msgtype == "PATCH-DOC":   # a change made before the pull: the pulled document holds it
            reply = await self._message()
        assert reply.msgtype == "PULL-DOC-REPLY", reply.msgtype
        self._collect(reply.content["doc"], {})
        self._reader = asyncio.get_running_loop().create_task(self._read())
        await self._send([_event("document_ready", [])])

    async def _read(self):
        try:
            while True:
                message = await self._message()
                if message.msgtype == "PATCH-DOC":
                    buffers = {b.id: b.data for b in message.buffers}
                    events = message.content.get("events", [])
                    self.patches.append(events)
                    for event in events:
                        self._apply(event, buffers)
                elif message.msgtype == "ERROR":
                    self.errors.append(message.content.get("text", ""))
                self._changed.set()
        except SessionClosed:
            self.closed = True
            self._changed.set()

    async def _send(self, events):
        await patch_doc(patch_doc.create_header(), {}, {"events": events}).send(self._conn)

    def close(self):
        """Close the websocket, as a closed tab does."""
        if self._reader is not None:
            self._reader.cancel()
        self._ws.close()

    # ------------------------------------------------------------------ the document's copy
    def _collect(self, value, buffers):
        """Register every model representation in ``value`` (buffer references become their bytes)."""
        if isinstance(value, dict):
            if value.get("type") == "bytes" and isinstance(value.get("data"), dict):
                value["data"] = buffers.get(value["data"].get("id"), value["data"])
                return
            if value.get("type") == "object" and "id" in value and "attributes" in value:
                self.models[value["id"]] = value
            for v in value.values():
                self._collect(v, buffers)
        elif isinstance(value, list):
            for v in value:
                self._collect(v, buffers)

    def _apply(self, event, buffers):
        kind = event.get("kind")
        self._collect(event, buffers)
        target = self.models.get((event.get("model") or {}).get("id"))
        if target is None:
            return
        attributes = target.setdefault("attributes", {})
        if kind == "ModelChanged":
            attributes[event["attr"]] = event["new"]
        elif kind == "ColumnDataChanged":
            data = dict(_entries(attributes.get("data")))
            data.update(_entries(event.get("data")))
            attributes["data"] = {"type": "map", "entries": list(data.items())}

    def find(self, **attrs):
        """Ids of the models whose attributes equal ``attrs`` (``type=`` matches the model type's tail)."""
        kind = attrs.pop("type", None)
        return [i for i, m in self.models.items()
                if (kind is None or m.get("name", "").split(".")[-1] == kind)
                and all(m.get("attributes", {}).get(k) == v for k, v in attrs.items())]

    def one(self, **attrs):
        """The id of the one model with ``attrs`` (an AssertionError names them otherwise)."""
        found = self.find(**attrs)
        assert len(found) == 1, f"{len(found)} models with {attrs}"
        return found[0]

    def source(self, name):
        """The ColumnDataSource named ``name`` (None if there is none), as ``(id, its data object)``."""
        ids = self.find(type="ColumnDataSource", name=name)
        return (ids[-1], self.models[ids[-1]]["attributes"].get("data")) if ids else None

    def column(self, name, column):
        """Column ``column`` of the source named ``name``, decoded (a list of floats)."""
        _, data = self.source(name)
        return _decode(dict(_entries(data))[column])

    def texts(self):
        """Every ``text`` and ``object`` attribute of the document (HTML panes and Markdown)."""
        return [m["attributes"][k] for m in self.models.values() for k in ("text", "object")
                if isinstance(m.get("attributes", {}).get(k), str)]

    def inside(self, css_class, kind):
        """Ids of the models of type ``kind`` in the layouts whose ``css_classes`` hold ``css_class``."""
        found, seen = [], set()

        def walk(value):
            if isinstance(value, list):
                for v in value:
                    walk(v)
            elif isinstance(value, dict):
                model = self.models.get(value.get("id")) if isinstance(value.get("id"), str) else None
                if model is None:
                    for v in value.values():
                        walk(v)
                elif model["id"] not in seen:
                    seen.add(model["id"])
                    if model.get("name", "").split(".")[-1] == kind:
                        found.append(model["id"])
                    walk([model.get("attributes", {}).get(k) for k in LAYOUT_KEYS])
        walk([{"id": i} for i, m in self.models.items()
              if css_class in (m.get("attributes", {}).get("css_classes") or [])])
        return found

    # ------------------------------------------------------------------ acting and waiting
    async def click(self, model_id):
        """Send a click of the button ``model_id``; returns the moment it left (``time.perf_counter``)."""
        t0 = time.perf_counter()
        await self._send([_event("button_click", [["model", {"id": model_id}]])])
        return t0

    async def set(self, model_id, attr, value):
        """Send a new ``attr`` of model ``model_id`` (a typed value); returns the moment it left."""
        self.models[model_id]["attributes"][attr] = value
        t0 = time.perf_counter()
        await self._send([{"kind": "ModelChanged", "model": {"id": model_id}, "attr": attr, "new": value}])
        return t0

    async def until(self, predicate, what, timeout):
        """Wait until ``predicate()`` holds after a patch; returns that patch's arrival time."""
        async def wait():
            while not predicate():
                if self.closed:
                    raise SessionClosed(f"{what}: the server closed the session")
                self._changed.clear()
                await self._changed.wait()
            return time.perf_counter()
        try:
            return await asyncio.wait_for(wait(), timeout)
        except TimeoutError:
            raise AssertionError(f"{what}: not within {timeout:.0f} s") from None


def _entries(value):
    return value.get("entries", []) if isinstance(value, dict) else []


def _decode(value):
    """A serialised column (an ``ndarray`` in bytes or base64, or a plain list) as a list of floats."""
    if isinstance(value, list):
        return [float(v) for v in value]
    raw = value["array"]["data"] if value.get("type") == "ndarray" else value
    raw = base64.b64decode(raw) if isinstance(raw, str) else bytes(raw)
    order = "<" if value.get("order", "little") == "little" else ">"
    return np.frombuffer(raw, dtype=np.dtype(value["dtype"]).newbyteorder(order)).astype(float).tolist()


async def open_session(url):
    """Load ``url`` (``http://host:port/app?...``) and open its session's websocket, as a page does."""
    response = await AsyncHTTPClient().fetch(url, request_timeout=600)
    token = TOKEN.search(response.body.decode("utf-8")).group(1)
    ws_url = url.split("?")[0].replace("http://", "ws://", 1) + "/ws"
    ws = await websocket_connect(HTTPRequest(ws_url, request_timeout=600), subprotocols=["bokeh", token],
                                 max_message_size=MAX_MESSAGE)
    session = ScriptedSession(ws)
    await session._start()
    return session


def run(coroutine):
    """Run ``coroutine`` in an event loop of its own thread and return its result.

    A test process may already run an event loop in its main thread (Playwright's sync API does, once a
    browser test has run in it), and ``asyncio.run`` refuses to start a second one there."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, coroutine).result()
