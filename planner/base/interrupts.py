"""Interrupts that always stop climb: Ctrl-C (SIGINT) and SIGTERM, in every phase, an Ipopt solve included.

`watched` (around every command, `planner.cli.main`) makes Ctrl-C raise KeyboardInterrupt and SIGTERM raise
`Terminated`, a KeyboardInterrupt, so that both unwind to `planner.cli.main` the same way (exit 130 and
143) and every ``except KeyboardInterrupt`` sees both. Two places lose such an exception:

- Inside Ipopt the only Python that runs is the iteration hook (`planner.nlp.solve.IterationHook`), and CasADi
  catches whatever is raised there: it prints a warning and ends the solve as a User_Requested_Stop, and
  the next solve attempt started. While Ipopt runs, `held` therefore wraps every Python signal handler so
  that the exception it raises is noted instead; the hook asks Ipopt to stop at its next iterate
  (`requested`), and `held` raises the noted exception once the solver has returned.
- CasADi's SWIG wrappers convert their arguments by trying one type after another, calling back into
  Python (``shape``, ``size2``) and clearing any error on the way: an interrupt raised in such a callback is
  gone and the call goes on (measured: Ctrl-C while the plan's report function was built, exit 0 and every
  file written). The handlers of `watched` therefore remember the interrupt they raised, and `check`, called
  between the steps of planning (each stage of a solve, each attempt, each scenario of a batch, before the
  outputs are kept), raises it again.

Signals reach Python handlers in the main thread only: elsewhere (a Dask worker's task thread) `watched`
and `held` do nothing, and an ignored signal (SIG_IGN, e.g. SIGINT in a background job) stays ignored.
"""

import signal
import threading
from contextlib import contextmanager

EXIT_INTERRUPTED = 128 + signal.SIGINT     # 130: the shell's status of a job ended by Ctrl-C
EXIT_TERMINATED = 128 + signal.SIGTERM     # 143: that of a job ended by SIGTERM (kill, a supervisor, a timeout)
HELD_SIGNALS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGALRM", None),
                                 getattr(signal, "SIGHUP", None)) if s is not None)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised as a KeyboardInterrupt: the clean path of Ctrl-C, with exit status 143."""


def exit_status(interrupt):
    """The exit status of a process ended by ``interrupt`` (a KeyboardInterrupt): 143 for SIGTERM, else 130."""
    return EXIT_TERMINATED if isinstance(interrupt, Terminated) else EXIT_INTERRUPTED


def _in_main_thread():
    return threading.current_thread() is threading.main_thread()


_raised = None    # the class of the interrupt a handler of `watched` raised, until the section ends


def _raising(kind):
    def handler(signum, frame):
        global _raised
        _raised = kind
        raise kind()
    return handler


@contextmanager
def watched():
    """Within the body, SIGINT raises KeyboardInterrupt and SIGTERM `Terminated`, each remembered for `check`
    (module docstring); a signal that is ignored or has a handler of its own is left as it is."""
    global _raised
    if not _in_main_thread():
        yield
        return
    ours = {signal.SIGINT: (signal.default_int_handler, _raising(KeyboardInterrupt)),
            signal.SIGTERM: (signal.SIG_DFL, _raising(Terminated))}
    previous = {signum: signal.getsignal(signum) for signum in ours}
    _raised = None
    try:
        for signum, (default, handler) in ours.items():
            if previous[signum] == default:
                signal.signal(signum, handler)
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _raised = None


def check():
    """Raise again an interrupt that a handler of `watched` raised and something swallowed (module docstring)."""
    if _raised is not None:
        raise _raised()


class _Hold:
    """The state of one `held` section: the first exception a signal handler raised in it."""

    def __init__(self):
        self.noted = None

    def note(self, error):
        if self.noted is None:
            self.noted = error

    def wrap(self, handler):
        def noting(signum, frame):
            try:
                handler(signum, frame)
            except BaseException as error:      # noqa: BLE001 (kept, and raised when the section ends)
                self.note(error)
        return noting


_hold = None    # the running `held` section's `_Hold`, or None


def requested():
    """Whether an interrupt waits to be raised (the iteration hook then stops Ipopt)."""
    return _raised is not None or (_hold is not None and _hold.noted is not None)


def note(error):
    """Keep ``error`` (a KeyboardInterrupt raised in a `held` section, e.g. by an iterate listener) for the section
    to raise; False when no section runs (the caller raises it itself)."""
    if _hold is None:
        return False
    _hold.note(error)
    return True


@contextmanager
def held():
    """Run the body with the exceptions of signal handlers kept instead of raised, then raise the first one kept
    (module docstring); `check` first. A no-op outside the main thread and inside another `held` section."""
    global _hold
    if _hold is not None or not _in_main_thread():
        yield
        return
    check()
    hold = _Hold()
    previous = {signum: signal.getsignal(signum) for signum in HELD_SIGNALS}
    _hold = hold
    try:
        for signum, handler in previous.items():
            if callable(handler):
                signal.signal(signum, hold.wrap(handler))
        yield
    finally:
        for signum, handler in previous.items():
            if callable(handler):
                signal.signal(signum, handler)
        _hold = None
        if hold.noted is not None:
            raise hold.noted      # in place of any exception of the body: the interrupt ends the run
        check()
