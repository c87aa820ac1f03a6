"""The end-of-run check on the server log: client disconnects pass, real server errors fail the run."""

from serving import server_tracebacks

DISCONNECT = """2026-12-15 17:03:03,078 Task exception was never retrieved
Traceback (most recent call last):
  File "tornado/websocket.py", line 1140, in wrapper
    await fut
tornado.iostream.StreamClosedError: Stream is closed

During handling of the above exception, another exception occurred:

Traceback (most recent call last):
  File "tornado/websocket.py", line 1142, in wrapper
    raise WebSocketClosedError()
tornado.websocket.WebSocketClosedError
2026-12-15 17:03:04,000 WebSocket connection opened
"""

EARLY_CLOSE = """2026-12-15 18:17:01,898 Uncaught exception GET /app/ws (::1)
Traceback (most recent call last):
  File "tornado/websocket.py", line 605, in on_connection_close
    self.on_close()
  File ".venv/lib/python3.11/site-packages/bokeh/server/views/ws.py", line 310, in on_close
    self.connection.session.notify_connection_lost()
    ^^^^^^^^^^^^^^^^^^^^^^^
  File ".venv/lib/python3.11/site-packages/bokeh/server/connection.py", line 65, in session
    assert self._session is not None
           ^^^^^^^^^^^^^^^^^^^^^^^^^
AssertionError
"""

OUR_ASSERT = """Traceback (most recent call last):
  File "rda_app/jobs.py", line 10, in submit
    assert self._pool is not None
AssertionError
"""

BUG = """Traceback (most recent call last):
  File "rda_app/pages/simulate.py", line 3, in run
    x = table["speed"]
KeyError: 'speed'
"""


def test_a_client_disconnect_is_not_a_server_error():
    assert server_tracebacks(DISCONNECT) == []


def test_a_server_error_is_reported_even_after_a_disconnect():
    found = server_tracebacks(DISCONNECT + BUG)
    assert len(found) == 1 and found[0].endswith("KeyError: 'speed'")


def test_a_real_error_chained_to_a_disconnect_is_still_reported():
    chained = BUG + "\nDuring handling of the above exception, another exception occurred:\n\n" + DISCONNECT
    assert len(server_tracebacks(chained)) == 1


def test_bokehs_early_close_race_is_not_a_server_error():
    assert server_tracebacks(EARLY_CLOSE) == []


def test_our_own_assertion_errors_still_fail_the_run():
    assert len(server_tracebacks(EARLY_CLOSE + OUR_ASSERT)) == 1
