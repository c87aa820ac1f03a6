"""Starting a real ``panel serve`` for tests: free port, own process group, stopped with it.

The command is the README's quick-start line (README.md, "Quick start"), so the
tests run exactly what users run, on a free port instead of 5006.
"""

import os
import pathlib
import re
import shlex
import signal
import socket
import subprocess
import sys
import time
import urllib.request

REPO = pathlib.Path(__file__).resolve().parents[2]
README = REPO / "README.md"
ARTIFACTS = REPO / "test-artifacts"


def quick_start_argv():
    """The quick-start ``panel serve ...`` command of README.md as argv, without its ``--port``."""
    text = README.read_text(encoding="utf-8")
    match = re.search(r"panel serve rda_app/app\.py[^\n`]*", text)
    assert match, "README.md has no 'panel serve rda_app/app.py ...' command"
    argv = shlex.split(match.group(0).split("&&")[0])
    if "--port" in argv:
        i = argv.index("--port")
        del argv[i:i + 2]
    return argv


def free_port():
    """A TCP port nobody listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def panel_executable():
    """The ``panel`` launcher of the interpreter running the tests."""
    return str(pathlib.Path(sys.executable).with_name("panel"))


class Server:
    """A ``panel serve`` subprocess in its own process group.

    Parameters
    ----------
    argv : list of str
        Starting with ``"panel"`` (replaced by this venv's launcher).
    port : int
    env : dict, optional
        Extra environment variables.
    """

    def __init__(self, argv, port, env=None, log_name="panel-serve.log"):
        self.port = port
        self.url = f"http://localhost:{port}/"
        ARTIFACTS.mkdir(exist_ok=True)
        self.log_path = ARTIFACTS / log_name
        self._log = open(self.log_path, "w", encoding="utf-8")
        full_env = {**os.environ, **(env or {})}
        self.started = time.perf_counter()
        self.proc = subprocess.Popen([panel_executable(), *argv[1:]], cwd=REPO, env=full_env,
                                     stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)

    def wait_http(self, path="", timeout=120.0):
        """Wait until ``GET path`` answers 200; return the body.

        A refused connection (the server not listening yet) is retried; a request the server has
        accepted is given the rest of ``timeout`` to answer: a page rendered by a busy server is slow,
        and abandoning it only makes the server render it again.
        """
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"panel serve exited with {self.proc.returncode}:\n{self.log()}")
            try:
                with urllib.request.urlopen(self.url + path, timeout=max(1.0, deadline - time.monotonic())) as resp:
                    if resp.status == 200:
                        return resp.read().decode("utf-8", "replace")
            except OSError as exc:
                last = exc
            time.sleep(0.1)
        raise TimeoutError(f"{self.url}{path} did not answer in {timeout} s ({last}):\n{self.log()}")

    def log(self):
        self._log.flush()
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def stop(self):
        """Stop the whole process group (server, forkserver and workers)."""
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)
            except ProcessLookupError:
                pass
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)  # stragglers of the group
        except (ProcessLookupError, PermissionError):
            pass
        self._log.close()


#: exceptions that only mean "the browser went away while the server wrote to it": a tab closed mid-update.
#: Tornado logs them as "Task exception was never retrieved"; they are not server bugs.
CLIENT_GONE = ("tornado.websocket.WebSocketClosedError", "tornado.iostream.StreamClosedError")
#: Bokeh's own race when a browser closes its websocket before the server finished creating its session:
#: ``WSHandler.on_close`` reads ``connection.session``, which asserts that the session exists. The exception
#: is recognised by its last frame, not by its type (our own AssertionErrors still fail the run).
CLIENT_GONE_EARLY = ('bokeh/server/connection.py", line', "in session", "assert self._session is not None")


def _client_gone(block):
    last = block[-1]
    if last.startswith(CLIENT_GONE):
        return True
    frames = "\n".join(block[-6:])
    return last.strip() == "AssertionError" and all(marker in frames for marker in CLIENT_GONE_EARLY)


def server_tracebacks(text):
    """The tracebacks in a server log whose final exception is not a client disconnect.

    A traceback runs from its ``Traceback (most recent call last):`` line to the first line that is not
    indented (the exception).  Each block of a chained traceback is judged on its own, so a real error that a
    disconnect followed is still reported.
    """
    problems, block = [], []
    for line in text.splitlines():
        if line.startswith("Traceback (most recent call last)"):
            block.append(line)
        elif block and (line.startswith(" ") or not line.strip() or line.startswith("During handling")
                        or line.startswith("The above exception")):
            block.append(line)
        elif block:
            block.append(line)
            if not _client_gone(block):
                problems.append("\n".join(block))
            block = []
    return problems


def child_processes(pid):
    """Process ids whose parent is ``pid`` (from /proc; zombies left out)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] not in "ZX":
            out.append(int(entry))
    return out


def job_workers(server_pid):
    """The job workers of the server: children of its forkserver(s)."""
    return [w for child in child_processes(server_pid) for w in child_processes(child)]
