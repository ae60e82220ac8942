"""Starting rerun viewers on this machine only: analytics off, servers bound to 127.0.0.1.

The rerun CLI has no environment variable for analytics; `disable_analytics` runs its documented
opt-out (``rerun analytics disable``) once per process before any viewer starts.
"""

import atexit
import functools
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


@functools.cache
def disable_analytics():
    """Opt out of rerun's usage analytics (idempotent; writes rerun's own config file)."""
    subprocess.run([rerun_binary(), "analytics", "disable"], stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, timeout=30, check=False)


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
        disable_analytics()
        self.web_port, self.grpc_port = web_port or free_port(), grpc_port or free_port()
        command = [rerun_binary(), "--serve-web", "--bind", HOST, "--web-viewer-port", str(self.web_port),
                   "--port", str(self.grpc_port)]
        if source is not None:
            command.insert(1, str(source))
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                        start_new_session=True)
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
