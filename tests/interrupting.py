"""A real `climb` child process, signalled at an instant read from its stderr (tests/base/test_interrupts.py,
tests/sweeps/test_sweeps_faults.py).

The child gets SIGINT's default action, as a shell gives a foreground job: this process may ignore SIGINT
(pytest-xdist's workers do), an ignored SIGINT is inherited, and Python then keeps it ignored. It runs in a
session of its own, and a signal goes to its whole process group, as a terminal sends Ctrl-C.
"""

import os
import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

CLIMB = Path(sys.executable).with_name("climb")


class Child:
    """``climb argv`` running; its stderr read line by line in a thread (`wait_for`), its stdout kept."""

    def __init__(self, argv, env=None):
        self.process = subprocess.Popen([str(CLIMB), *map(str, argv)], text=True, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, start_new_session=True, env=env,
                                        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        self.lines, self._queue, self._out = [], queue.Queue(), []
        self._readers = [threading.Thread(target=self._read, daemon=True),
                         threading.Thread(target=lambda: self._out.append(self.process.stdout.read()), daemon=True)]
        for reader in self._readers:
            reader.start()

    def _read(self):
        for line in self.process.stderr:
            self._queue.put(line)
        self._queue.put(None)

    def wait_for(self, marker, within_s=120.0):
        """Read stderr until a line containing ``marker``; that line (AssertionError when the child ends or
        ``within_s`` passes first)."""
        deadline = time.monotonic() + within_s
        while True:
            try:
                line = self._queue.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise AssertionError(f"no {marker!r} on stderr within {within_s:g} s:\n{''.join(self.lines)}") from None
            if line is None:
                raise AssertionError(f"climb ended before {marker!r}:\n{''.join(self.lines)}")
            self.lines.append(line)
            if marker in line:
                return line

    def send(self, signum):
        os.killpg(self.process.pid, signum)

    def finish(self, within_s):
        """(exit status, stdout, stderr) once the child has ended; None for the status when it still runs after
        ``within_s`` seconds (it is then killed)."""
        try:
            code = self.process.wait(timeout=within_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            code = None
        for reader in self._readers:
            reader.join(timeout=10)
        while not self._queue.empty():
            line = self._queue.get()
            if line is not None:
                self.lines.append(line)
        return code, "".join(self._out), "".join(self.lines)
