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
