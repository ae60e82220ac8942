"""Headless Chromium driven over the DevTools protocol: open a page, run JavaScript, capture the viewport.

Chromium runs with software WebGL (SwiftShader), a throw-away profile, its DevTools endpoint on
127.0.0.1 and host resolution limited to 127.0.0.1, so a page it opens reaches nothing but this machine.
The process is started in its own session and ended by its id.
"""

import base64
import contextlib
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request

from planner.base.errors import MissingExtraError

from .viewer import HOST, ViewerError, free_port

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--no-first-run", "--hide-scrollbars", "--mute-audio",
                  f"--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE {HOST}"]


def chromium_binary():
    """Path of a Chromium executable, or a `ViewerError` naming the package to install."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise ViewerError("screenshots need headless Chromium, which is not installed: apt-get install chromium")


class HeadlessChromium:
    """One headless Chromium showing ``url`` in a ``size`` (width, height) viewport; use as a context manager."""

    def __init__(self, url, size=(1600, 1000), timeout=60.0):
        try:
            from websockets.sync.client import connect      # a dev dependency: screenshots are a developer tool
        except ImportError as error:
            raise MissingExtraError(f"screenshots need the websockets package ({error}): pip install websockets, "
                                    f"or the development install (make test sets it up)") from None

        binary, port = chromium_binary(), free_port()
        self.profile = tempfile.mkdtemp(prefix="climb-chromium-")
        self.process = subprocess.Popen(
            [binary, *CHROMIUM_FLAGS, f"--user-data-dir={self.profile}",
             f"--window-size={size[0]},{size[1]}", f"--remote-debugging-address={HOST}",
             f"--remote-debugging-port={port}", url],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        self._id, self._open = 0, contextlib.ExitStack()
        try:
            self.socket = self._open.enter_context(connect(self._page_socket(port, timeout), max_size=None,
                                                           open_timeout=timeout))
            self.call("Emulation.setDeviceMetricsOverride", width=size[0], height=size[1], deviceScaleFactor=1,
                      mobile=False)
        except BaseException:
            self.close()
            raise

    def _page_socket(self, port, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise ViewerError(f"chromium exited with code {self.process.returncode} before opening the page")
            try:
                with urllib.request.urlopen(f"http://{HOST}:{port}/json", timeout=5) as answer:
                    pages = [t for t in json.load(answer) if t.get("type") == "page"]
                if pages:
                    return pages[0]["webSocketDebuggerUrl"]
            except OSError:
                pass
            time.sleep(0.2)
        raise ViewerError(f"chromium opened no DevTools endpoint within {timeout:g} s")

    def call(self, method, timeout=60.0, **params):
        """Send one DevTools command and return its result (a `ViewerError` on a protocol error)."""
        self._id += 1
        self.socket.send(json.dumps({"id": self._id, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while True:
            message = json.loads(self.socket.recv(timeout=max(deadline - time.monotonic(), 0.01)))
            if message.get("id") == self._id:
                if "error" in message:
                    raise ViewerError(f"chromium: {method} failed: {message['error'].get('message')}")
                return message["result"]

    def evaluate(self, expression, timeout=60.0):
        """The JSON value of a JavaScript expression (awaited when it is a promise); JavaScript errors raise."""
        result = self.call("Runtime.evaluate", timeout=timeout, expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise ViewerError(f"javascript error in the viewer page: {text}")
        return result["result"].get("value")

    def capture(self):
        """PNG bytes of the viewport as painted now."""
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def close(self):
        """End Chromium (its own process group, by id) and remove its profile."""
        self._open.close()
        if self.process.poll() is None:
            try:
                os.killpg(self.process.pid, signal.SIGTERM)
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=10)
            except ProcessLookupError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
