"""Screenshots of a climb recording in rerun's own web viewer, at chosen knots, with headless Chromium.

    .venv/bin/python -m viz.screenshot plan.rrd docs/rerun_knot0.png [--knot 0|liftoff|last|N]
    .venv/bin/python -m viz.screenshot plan.rrd --shot 0 a.png --shot liftoff b.png --shot last c.png

Serves the .rrd with ``rerun --serve-web`` on 127.0.0.1 and opens it in headless Chromium (software
WebGL, `viz.chromium`); one viewer load serves every picture. For each picture it waits until the viewer
reports the whole recording loaded (every timeline with the range it has in the file), moves the time
cursor to the knot (on `time` at the knot's instant for timed plans, else on `knot`), paused, reads the
cursor back, and captures once two captures in a row agree (the view has settled); the loading and each picture
have a time budget of their own (``--timeout``). A capture is written,
atomically, only if it shows a rendered view (`rendering_problem`): the light viewer with the colour key
and the legs drawn, not the dark loading screen or an empty viewer. A failure leaves an existing picture
as it was and names the reason.
"""

import argparse
import base64
import io
import sys
import time
from pathlib import Path

import numpy as np

from models.errors import ClimbError
from planner.base.atomic import write_atomically
from planner.base.errors import MissingExtraError

from . import entities as E
from .chromium import HeadlessChromium
from .viewer import ViewerError, WebViewer
from .viewer_protocol import PLAY_STATE_PAUSED, parse_state, set_time_cursor_request

KNOT_CHOICES = "a plan knot number, 'liftoff' (the first liftoff knot) or 'last'"
STATE_JS = ("(() => { const h = window._handle; if (!h) return null; const b = h.viewer_state(); let s = '';"
            " for (let i = 0; i < b.length; i++) s += String.fromCharCode(b[i]); return btoa(s); })()")
POLL_SECONDS = 1.0
COLOR_TOLERANCE = 24              # per RGB channel, for anti-aliased and blended pixels
MIN_COLOR_PIXELS = 40             # a legend marker is about 20 px across
MIN_LUMINANCE = 0.5               # rerun's light theme is mostly white; its loading screen is near black


class Instants:
    """Where each plan knot is in a recording: its `knot` number and, for timed plans, its `time` [ns]."""

    def __init__(self, rrd):
        import rerun.chunk as rc
        import pyarrow as pa

        self.ranges, self.time_of, self.liftoffs = {}, {}, []
        for chunk in rc.RrdReader(str(rrd)).stream():
            if chunk.is_static:
                continue
            batch = chunk.to_record_batch()
            columns = {name: batch.column(name).cast(pa.int64()).to_pylist() for name in chunk.timeline_names}
            for name, values in columns.items():
                lo, hi = self.ranges.get(name, (min(values), max(values)))
                self.ranges[name] = (min(lo, *values), max(hi, *values))
            entity = str(chunk.entity_path).lstrip("/")
            if entity == E.PHASE and E.KNOT_TIMELINE in columns:
                times = columns.get(E.TIME_TIMELINE, [None] * len(columns[E.KNOT_TIMELINE]))
                for g, t in zip(columns[E.KNOT_TIMELINE], times):
                    if t is not None or g not in self.time_of:
                        self.time_of[g] = t
            if entity == E.KAPPA_G and E.KNOT_TIMELINE in columns:
                self.liftoffs += columns[E.KNOT_TIMELINE]
        if not self.time_of:
            raise ViewerError(f"{rrd}: not a climb plan recording (no knots on the '{E.KNOT_TIMELINE}' timeline)")

    def knot(self, choice):
        """The plan knot of ``choice`` (see `KNOT_CHOICES`), or a `ViewerError` naming what exists."""
        last = max(self.time_of)
        if choice == "last":
            return last
        if choice == "liftoff":
            if not self.liftoffs:
                raise ViewerError("--knot liftoff: the recording has no liftoff knot")
            return min(self.liftoffs)
        try:
            g = int(choice)
        except ValueError:
            raise ViewerError(f"--knot {choice}: expected {KNOT_CHOICES}") from None
        if g not in self.time_of:
            raise ViewerError(f"--knot {choice}: the plan has knots 0 to {last}")
        return g

    def cursor(self, g):
        """``(timeline, time)`` of the time cursor at plan knot ``g``."""
        t = self.time_of[g]
        return (E.KNOT_TIMELINE, g) if t is None else (E.TIME_TIMELINE, t)


def expected_colors():
    """RGB colours every rendered view shows: the colour key's markers (`viz.recording.LEGEND`)."""
    from .recording import LEGEND

    return [color for color, _ in LEGEND]


def rendering_problem(png, colors=None):
    """Why the PNG bytes ``png`` do not show a rendered climb view, or None when they do.

    A rendered view is rerun's light theme (mean luminance above `MIN_LUMINANCE`: the loading screen is
    near black) with every colour of ``colors`` (default `expected_colors`) on at least `MIN_COLOR_PIXELS`
    pixels (an empty or half-loaded viewer lacks them).
    """
    import matplotlib.image

    pixels = matplotlib.image.imread(io.BytesIO(png), format="png")[..., :3]
    pixels = np.round(pixels * 255.0) if pixels.dtype != np.uint8 else pixels.astype(float)
    luminance = float((pixels @ [0.2126, 0.7152, 0.0722]).mean()) / 255.0
    if luminance < MIN_LUMINANCE:
        return f"it shows the viewer's loading screen (mean luminance {luminance:.2f})"
    missing = [c for c in (expected_colors() if colors is None else colors)
               if np.count_nonzero(np.all(np.abs(pixels - c) <= COLOR_TOLERANCE, axis=-1)) < MIN_COLOR_PIXELS]
    if missing:
        return f"the view is not drawn yet (colours {', '.join(map(str, missing))} of the key are missing)"
    return None


def _state(browser):
    encoded = browser.evaluate(STATE_JS)
    return None if encoded is None else parse_state(base64.b64decode(encoded))


def _wait(what, deadline, check):
    """Poll ``check`` until it returns a true value (returned) or the deadline passes (a `ViewerError`)."""
    while True:
        result = check()
        if result:
            return result
        if time.monotonic() > deadline:
            raise ViewerError(f"the viewer did not {what} in time")
        time.sleep(POLL_SECONDS)


def wait_loaded(browser, ranges, deadline):
    """Wait until the active recording has every timeline of ``ranges`` ({name: (start, end)}) complete."""
    def loaded():
        state = _state(browser)
        recording = state and not state.loading and state.active_recording
        return recording and all(recording.timelines.get(name) == span for name, span in ranges.items())
    _wait("finish loading the recording", deadline, loaded)


def move_cursor(browser, timeline, at, deadline):
    """Put the time cursor at ``at`` on ``timeline``, paused, and wait until the viewer reports it there."""
    request = base64.b64encode(set_time_cursor_request(timeline, at)).decode()
    browser.evaluate(f"window._handle.viewer_control(Uint8Array.from(atob('{request}'), c => c.charCodeAt(0)))")

    def there():
        recording = _state(browser).active_recording
        return recording.cursor == (timeline, at) and recording.play_state == PLAY_STATE_PAUSED
    _wait(f"move its time cursor to {timeline} {at}", deadline, there)


def settled_capture(browser, deadline):
    """A capture that shows a rendered view and equals the one before it."""
    previous = None

    def settled():
        nonlocal previous
        png = browser.capture()
        same, previous = png == previous, png
        return png if same and rendering_problem(png) is None else None
    try:
        return _wait("settle on a rendered view", deadline, settled)
    except ViewerError as error:
        reason = rendering_problem(previous) if previous is not None else None
        raise ViewerError(f"{error}" + (f": {reason}" if reason else "")) from None


def screenshots(rrd, shots, size=(1600, 1000), timeout=300.0, report=None):
    """Render ``rrd`` once and write each ``(knot choice, PNG path)`` of ``shots``; returns the paths.

    Every knot is resolved before the viewer starts; each PNG is written atomically after its check,
    so a failure leaves the pictures not yet written as they were. ``timeout`` [s] bounds each step on its own:
    the loading of the recording, then each picture (cursor moved, view settled), so that a slow load on a busy
    machine leaves the pictures their whole budget (a single budget for all of it once ran out under load).
    ``report`` (a callable taking a line of text) hears how long each step took.
    """
    rrd = Path(rrd).resolve()
    if not rrd.is_file():
        raise ViewerError(f"{rrd}: no such recording")
    instants = Instants(rrd)
    plan = [(instants.knot(str(choice)), Path(out)) for choice, out in shots]
    written = []
    with WebViewer(rrd) as viewer, HeadlessChromium(viewer.url, size) as browser:
        started = time.monotonic()
        wait_loaded(browser, instants.ranges, started + timeout)
        if report:
            report(f"the viewer loaded {rrd.name} in {time.monotonic() - started:.0f} s")
        for g, out in plan:
            started = time.monotonic()
            move_cursor(browser, *instants.cursor(g), started + timeout)
            png = settled_capture(browser, started + timeout)
            write_atomically(out, png)
            written.append(out)
            if report:
                report(f"screenshot of plan knot {g} written to {out} ({time.monotonic() - started:.0f} s)")
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rrd", help="recording of a plan (.rrd)")
    parser.add_argument("out", nargs="?", help="PNG to write (with --knot)")
    parser.add_argument("--knot", default="0", help=f"knot to show: {KNOT_CHOICES} (default 0)")
    parser.add_argument("--shot", nargs=2, action="append", metavar=("KNOT", "PNG"), default=[],
                        help="a knot and the PNG to write; repeat for several pictures of one viewer load")
    parser.add_argument("--size", default="1600x1000", help="viewport WIDTHxHEIGHT in pixels (default 1600x1000)")
    parser.add_argument("--timeout", type=float, default=300.0,
                        help="seconds for each step: loading the recording, then each picture (default 300)")
    args = parser.parse_args(argv)
    shots = ([(args.knot, args.out)] if args.out else []) + [tuple(s) for s in args.shot]
    if not shots:
        parser.error("give a PNG to write, or --shot KNOT PNG")
    try:
        width, height = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        parser.error(f"--size {args.size}: expected WIDTHxHEIGHT, e.g. 1600x1000")
    try:
        screenshots(args.rrd, shots, (width, height), args.timeout, report=lambda line: print(line, file=sys.stderr))
    except ClimbError as error:          # the viewer, Chromium, a missing package or an output path
        print(f"viz.screenshot: {error}; no picture was changed by the failed capture", file=sys.stderr)
        return 2 if isinstance(error, MissingExtraError) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
