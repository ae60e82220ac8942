"""Starting rerun viewers on this machine only: analytics off for our processes, servers bound to 127.0.0.1.

Analytics are turned off per process, never in the user's rerun configuration: the rerun 0.41 binary
sends none when the ``CI`` environment variable is set (its own switch for automated runs; it then
reads and writes no analytics files either), unless ``FORCE_RERUN_ANALYTICS`` forces them, so every
viewer we start gets `viewer_environment`. The user's own ``rerun analytics enable|disable`` setting,
which applies to the viewers they start themselves, is left as it is.
"""

import atexit
import os
import re
import shutil
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path

from models.errors import ClimbError

HOST = "127.0.0.1"
URL_PATTERN = re.compile(r"https?://\S+\?url=\S+")


class ViewerError(ClimbError):
    """The rerun viewer could not be started."""


def rerun_binary():
    """Path of the ``rerun`` executable of the installed rerun-sdk (the binary itself, not the Python wrapper,
    so that ending the process we started ends the viewer), else ``rerun`` on PATH."""
    try:
        import rerun_cli
        binary = Path(rerun_cli.__file__).parent / "rerun"
    except ImportError:
        binary = None
    found = str(binary) if binary is not None and binary.exists() else shutil.which("rerun")
    if found is None:
        raise ViewerError("the 'rerun' command is not installed in this environment; "
                          "install the pinned rerun-sdk (pip install -c requirements.lock -e .)")
    return found


def viewer_environment():
    """The environment of a rerun process we start: ours, with rerun's analytics off for that process only."""
    env = {name: value for name, value in os.environ.items() if name != "FORCE_RERUN_ANALYTICS"}
    env["CI"] = "1"
    return env


def free_port():
    """A TCP port on 127.0.0.1 that is free right now."""
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def _signal_group(pid, sig):
    try:
        os.killpg(pid, sig)
    except ProcessLookupError:
        pass


class WebViewer:
    """``rerun --serve-web`` on 127.0.0.1: a gRPC proxy for logging SDKs and the web viewer over HTTP.

    ``source`` is an .rrd file to serve, or None to wait for a recording (`grpc_url` takes it).
    Use as a context manager or call `stop`; the server process is ended by its own id.
    """

    def __init__(self, source=None, web_port=None, grpc_port=None, timeout=30.0):
        self.web_port, self.grpc_port = web_port or free_port(), grpc_port or free_port()
        command = [rerun_binary(), "--serve-web", "--bind", HOST, "--web-viewer-port", str(self.web_port),
                   "--port", str(self.grpc_port)]
        if source is not None:
            command.insert(1, str(source))
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                        env=viewer_environment(), start_new_session=True)
        atexit.register(self.stop)          # in its own session, the server would outlive an uncaught error
        self.url = self._wait_for_url(timeout)

    @property
    def grpc_url(self):
        return f"rerun+http://{HOST}:{self.grpc_port}/proxy"

    def _wait_for_url(self, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            line = self.process.stdout.readline()
            if not line and self.process.poll() is not None:
                self.stop()
                raise ViewerError(f"'rerun --serve-web' exited with code {self.process.returncode} before serving")
            match = URL_PATTERN.search(line)
            if match:
                threading.Thread(target=self._drain, daemon=True).start()
                return match.group(0).replace("localhost", HOST)
        self.stop()
        raise ViewerError(f"'rerun --serve-web' printed no viewer URL within {timeout:g} s")

    def _drain(self):
        for _ in self.process.stdout:      # keep the pipe from filling up while the server runs
            pass

    def stop(self):
        """End the server: its own process group (it was started in a new session), by id."""
        atexit.unregister(self.stop)
        if self.process.poll() is None:
            _signal_group(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                _signal_group(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
