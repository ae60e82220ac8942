"""Live rerun streaming of a solve (`LiveRecorder`) and the viewer options shared by `climb plan` and `climb replay`.

Every Ipopt iterate is logged on the `ipopt_iter` timeline, but only light geometry (the COM path,
bases and pads of all knots) and the objective and infeasibilities; iterates are buffered (the hook
only appends) and sent in columns (`RecordingStream.send_columns`) at most every `FLUSH_SECONDS`
and at the end, so streaming costs the solve little (bench/bench_viz.py). At the end the plan is logged on the
`knot` timeline of the same recording (`viz.recording.log_plan`). Viewers run on 127.0.0.1 only,
with rerun's analytics off for those processes only (`viz.viewer`).
"""

import math
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import rerun as rr

from . import entities as E
from .blueprint import default_blueprint
from .options import add_viewer_arguments, wants_viewer  # noqa: F401  (re-exported for callers)
from .palette import BASE_COLOR, BLACK, BLUE, COM_COLOR, SKY_BLUE, VERMILLION
from .recording import AtomicRrd, log_plan, log_world, new_recording, plan_blueprint
from .regions import Bounds
from .viewer import HOST, ViewerError, WebViewer, free_port, rerun_binary, viewer_environment

PAD_COLOR = (127, 140, 141)   # pads of the iterate (legs are not drawn live)
FLUSH_SECONDS = 0.5       # [s] a batch of iterates is sent when the oldest unsent one is this old


class Sink:
    """Where a recording goes: an .rrd file (atomic), a spawned native viewer, or a local web viewer."""

    def __init__(self, rec, rrd=None, spawn=False, serve=False, out=None):
        # out: the notices' stream, by default the sys.stderr of the moment (not of import time)
        self.rec, self.file, self.web, self.native = rec, None, None, False
        self.out = sys.stderr if out is None else out
        if rrd:
            self.file = AtomicRrd(rec, rrd)
        elif spawn:
            self.native = True
            rec.connect_grpc(_spawn_native_viewer())
        elif serve:
            self.web = WebViewer()
            try:
                rec.connect_grpc(self.web.grpc_url)
            except BaseException:
                self.web.stop()
                raise
            print(f"rerun web viewer: {self.web.url}", file=out, flush=True)

    @classmethod
    def from_args(cls, rec, args):
        return cls(rec, rrd=args.rrd, spawn=args.spawn, serve=args.serve)

    def close(self, wait=True):
        """Finish the file, or flush the stream; with ``wait``, a web viewer keeps serving until Ctrl-C."""
        if self.file is not None:
            self.file.commit()
            print(f"rerun recording written to {self.file.path}", file=self.out, flush=True)
            return
        try:
            self.rec.flush()
        except RuntimeError as error:        # the SDK reports a closed viewer connection this way
            raise ViewerError(f"the rerun viewer closed the connection ({error}); "
                              + ("is there a display? use --rrd FILE or --serve instead" if self.native else
                                 "was it stopped?")) from None
        if self.web is not None:
            previous = signal.signal(signal.SIGTERM, _interrupt)     # a kill also stops the server
            try:
                if wait:
                    print(f"serving {self.web.url} ; press Ctrl-C to stop", file=self.out, flush=True)
                    while self.web.process.poll() is None:
                        time.sleep(0.5)
            except KeyboardInterrupt:
                pass
            finally:
                signal.signal(signal.SIGTERM, previous)
                self.rec.disconnect()
                self.web.stop()

    def abort(self):
        if self.file is not None:
            self.file.abort()
        elif self.web is not None:
            self.web.stop()


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _spawn_native_viewer(timeout=15.0):
    """Start a detached native viewer listening on 127.0.0.1 and return its gRPC URL."""
    port = free_port()
    process = subprocess.Popen([rerun_binary(), "--bind", HOST, "--port", str(port), "--expect-data-soon"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=viewer_environment(),
                               start_new_session=True)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise ViewerError(f"the native rerun viewer exited (code {process.returncode}); is there a display? "
                              f"use --rrd FILE or --serve instead")
        with socket.socket() as s:
            if s.connect_ex((HOST, port)) == 0:
                return f"rerun+http://{HOST}:{port}/proxy"
        time.sleep(0.1)
    process.kill()               # ours, by its id: a viewer that never listened is of no use
    process.wait(timeout=10)
    raise ViewerError(f"the native rerun viewer did not listen on {HOST}:{port} within {timeout:g} s")


def scenario_bounds(scenario, margin=0.5):
    """World box of the terrain the gait walks on (start to last target segment, or, for a [goal] whose
    targets the search has not chosen yet, to the goal), before a plan exists."""
    vertices = np.asarray(scenario.terrain.vertices, dtype=float)
    segments = [f.segment for f in scenario.start] + [target for _, target in scenario.swing_targets()]
    if scenario.goal is not None:
        segments.append(int(np.searchsorted(vertices[:, 0], scenario.goal.x)))
    used = vertices[min(segments):min(max(segments) + 2, len(vertices))]
    height = scenario.robot.reach[1]
    return Bounds(float(used[:, 0].min() - margin), float(used[:, 0].max() + margin),
                  float(used[:, 1].min() - margin), float(used[:, 1].max() + height))


class LiveRecorder:
    """Streams a solve: pass `listener` (or the recorder itself) as the planner's iteration hook, then `finish`.

    ``scenario`` is the validated `planner.inputs.scenario.Scenario`; the sink is one of ``rrd`` (path),
    ``spawn`` or ``serve``. Iterates are plain arrays (`planner.nlp.solve.Iterate`); an optional
    ``dual_infeasibility`` attribute is logged when the planner provides it.
    """

    def __init__(self, scenario, rrd=None, spawn=False, serve=False, recording_id=None, out=None):
        self.rec = new_recording(recording_id)
        self.sink = Sink(self.rec, rrd=rrd, spawn=spawn, serve=serve, out=out)
        try:
            bounds = scenario_bounds(scenario)
            self.rec.send_blueprint(default_blueprint(bounds, live=True, planned=False))
            log_world(self.rec, scenario.to_dict(), bounds)
            for name, radius, color in (("com", 0.008, COM_COLOR), ("base", 0.03, BASE_COLOR),
                                        ("pads", 0.025, PAD_COLOR)):
                archetype = rr.LineStrips2D if name == "com" else rr.Points2D
                self.rec.log(f"{E.ITERATE}/{name}", archetype.from_fields(radii=radius, colors=color), static=True)
            log_solve_styles(self.rec)
            self.rec.flush()         # the set-up is written now, not by rerun's threads while Ipopt runs
        except BaseException:
            self.sink.abort()
            raise
        self._batch, self._started, self.iterates = [], 0.0, 0

    @classmethod
    def from_args(cls, args, scenario):
        """The recorder ``args`` ask for (`add_viewer_arguments`), or None."""
        if not wants_viewer(args):
            return None
        return cls(scenario, rrd=args.rrd, spawn=args.spawn, serve=args.serve)

    def __call__(self, iterate):
        """The iteration hook: buffer the iterate; send the batch when it is `FLUSH_SECONDS` old."""
        if not self._batch:
            self._started = time.perf_counter()
        self._batch.append(iterate)
        self.iterates += 1
        if time.perf_counter() - self._started >= FLUSH_SECONDS:
            self.flush()

    def listener(self, *others):
        """A hook that feeds this recorder and then every callable of ``others`` (e.g. the progress line)."""
        def hook(iterate):
            self(iterate)
            for other in others:
                other(iterate)

        def stage(text):
            for other in others:
                report = getattr(other, "stage", None)
                if report is not None:
                    report(text)
        hook.stage = stage
        return hook

    def flush(self):
        """Send the buffered iterates as columns on the `ipopt_iter` timeline."""
        batch, self._batch = self._batch, []
        if not batch:
            return
        n = len(batch)
        index = [rr.TimeColumn(E.IPOPT_TIMELINE, sequence=[it.iteration for it in batch])]
        knots, legs = batch[0].pads.shape[:2]
        self.rec.send_columns(f"{E.ITERATE}/com", index,
                              rr.LineStrips2D.columns(strips=[it.com for it in batch]).partition([1] * n))
        self.rec.send_columns(f"{E.ITERATE}/base", index,
                              rr.Points2D.columns(positions=np.concatenate([it.base for it in batch]))
                              .partition([knots] * n))
        self.rec.send_columns(f"{E.ITERATE}/pads", index,
                              rr.Points2D.columns(positions=np.concatenate([it.pads.reshape(-1, 2) for it in batch]))
                              .partition([knots * legs] * n))
        self.rec.send_columns(E.SOLVE_OBJECTIVE, index, rr.Scalars.columns(scalars=[it.objective for it in batch]))
        self.rec.send_columns(f"{E.SOLVE_INFEASIBILITY}/primal", index,
                              rr.Scalars.columns(scalars=[_log10(it.infeasibility) for it in batch]))
        dual = [getattr(it, "dual_infeasibility", None) for it in batch]
        if all(d is not None for d in dual):
            self.rec.send_columns(f"{E.SOLVE_INFEASIBILITY}/dual", index,
                                  rr.Scalars.columns(scalars=[_log10(d) for d in dual]))

    def log_ipopt_history(self, history):
        """Log Ipopt's own per-iteration record (plain lists, e.g. CasADi's ``stats()["iterations"]``).

        ``history["inf_du"]`` (dual infeasibility) and ``history["inf_pr"]`` (Ipopt's scaled primal
        infeasibility) go on `ipopt_iter`, entry i at iteration i.
        """
        for key, name in (("inf_du", "dual"), ("inf_pr", "ipopt_primal")):
            values = history.get(key) if history else None
            if values:
                index = [rr.TimeColumn(E.IPOPT_TIMELINE, sequence=range(len(values)))]
                self.rec.send_columns(f"{E.SOLVE_INFEASIBILITY}/{name}", index,
                                      rr.Scalars.columns(scalars=[_log10(float(v)) for v in values]))

    def finish(self, plan=None, wait=True, ipopt_history=None):
        """Send the last iterates (and ``ipopt_history``, see `log_ipopt_history`), log ``plan`` (if any)
        on the `knot` timeline, and close the sink."""
        try:
            self.flush()
            self.log_ipopt_history(ipopt_history)
            if plan is not None:
                self.rec.send_blueprint(plan_blueprint(plan, live=True))
                log_plan(self.rec, plan)
        except BaseException:
            self.sink.abort()
            raise
        self.sink.close(wait=wait)

    def abort(self):
        """Drop the recording (an .rrd file is not written)."""
        self.sink.abort()


IPOPT_NOTE = ("The Ipopt plots are on the **ipopt_iter** timeline (one step per Ipopt iteration), not on the plan's "
              "knot or time timeline: pick ipopt_iter in the time panel's timeline menu to see them.")
SOLVE_SERIES = ((E.SOLVE_OBJECTIVE, BLACK, "objective"),
                (f"{E.SOLVE_INFEASIBILITY}/primal", BLUE, "primal (largest constraint violation)"),
                (f"{E.SOLVE_INFEASIBILITY}/ipopt_primal", SKY_BLUE, "primal (Ipopt's, scaled)"),
                (f"{E.SOLVE_INFEASIBILITY}/dual", VERMILLION, "dual"))


def log_solve_styles(rec):
    """Static: the Ipopt panel's note (its plots are on `ipopt_iter`) and the colour and name of each series."""
    rec.log(E.IPOPT_NOTE, rr.TextDocument(IPOPT_NOTE, media_type=rr.MediaType.MARKDOWN), static=True)
    for entity, color, name in SOLVE_SERIES:
        rec.log(entity, rr.SeriesLines(colors=color, names=name, widths=1.5), static=True)


def _log10(value):
    return math.log10(value) if value > 0 else -16.0
