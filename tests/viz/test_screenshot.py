"""`viz.screenshot`: the rendered-view check, no overwrite on a failed capture, the knot choice, the viewer
protocol, the missing-Chromium message; and (slow, with Chromium installed) a real capture in rerun's web viewer.

The capture pipeline is faked where the test is about what happens to the files: a browser that answers the
viewer's state in rerun's own protobuf encoding and captures a given PNG.
"""

import base64
import io
import shutil

import matplotlib.image
import numpy as np
import pytest

from tests.planning import solved
from viz import entities as E
from viz import recording, screenshot
from viz import viewer_protocol as P
from viz.viewer import ViewerError

SIZE = (120, 160)


def png_bytes(pixels):
    buffer = io.BytesIO()
    matplotlib.image.imsave(buffer, np.asarray(pixels, dtype=np.uint8), format="png")
    return buffer.getvalue()


def loading_screen():
    """rerun's loading screen: near-black page (#0d1011) with a little grey text."""
    pixels = np.full((*SIZE, 3), (13, 16, 17), dtype=np.uint8)
    pixels[60:66, 30:90] = (125, 140, 146)
    return png_bytes(pixels)


def rendered_view(colors=None):
    """A white viewer with a marker of every colour of the key (or of ``colors``)."""
    pixels = np.full((*SIZE, 3), 250, dtype=np.uint8)
    for k, color in enumerate(screenshot.expected_colors() if colors is None else colors):
        row, col = divmod(k, 4)
        pixels[8 + 14 * row:18 + 14 * row, 8 + 26 * col:18 + 26 * col] = color     # 100 px each
    return png_bytes(pixels)


@pytest.fixture(scope="module")
def plan_rrd(tmp_path_factory):
    return recording.write_rrd(solved("zigzag_30")[1], tmp_path_factory.mktemp("rrd") / "shot.rrd")


def test_loading_screen_and_empty_viewer_are_told_from_a_rendered_view():
    assert "loading screen" in screenshot.rendering_problem(loading_screen())
    empty = png_bytes(np.full((*SIZE, 3), 250, dtype=np.uint8))              # the viewer without data
    assert "not drawn" in screenshot.rendering_problem(empty)
    half = rendered_view(screenshot.expected_colors()[:5])
    assert "missing" in screenshot.rendering_problem(half)
    assert screenshot.rendering_problem(rendered_view()) is None
    assert set(screenshot.expected_colors()) == {c for c, _ in recording.LEGEND}


def state_bytes(ranges, cursor=None, play_state=0, loading=()):
    """A GetStateResponse as rerun 0.41 encodes it, for one active recording."""
    f = P._field
    timelines = b"".join(f(2, f(1, f(1, name)) + f(3, f(1, lo) + f(2, hi))) for name, (lo, hi) in ranges.items())
    current = b"" if cursor is None else f(3, f(1, f(1, cursor[0])) + f(3, f(1, cursor[1])))
    store = "Recording:climb:test"
    recording_ = f(1, store) + timelines + current + (f(5, play_state) if play_state else b"")
    return f(2, store) + f(3, recording_) + b"".join(f(7, f(1, name)) for name in loading)


def test_viewer_state_and_time_cursor_messages_round_trip():
    state = P.parse_state(state_bytes({"knot": (0, 21), "time": (0, 19_080_404_521)}, ("time", 3_706_551_164),
                                      P.PLAY_STATE_PAUSED, loading=("z.rrd",)))
    recording_ = state.active_recording
    assert state.loading == ("z.rrd",) and recording_.store_id == "Recording:climb:test"
    assert recording_.timelines == {"knot": (0, 21), "time": (0, 19_080_404_521)}
    assert recording_.cursor == ("time", 3_706_551_164) and recording_.play_state == P.PLAY_STATE_PAUSED
    request = P.fields(P.set_time_cursor_request("knot", 4))
    (inner,) = request[P.SET_TIME_CURSOR]
    parts = P.fields(inner)
    assert P.fields(parts[2][0]) == {1: [b"knot"]} and P.fields(parts[3][0]) == {1: [4]}
    assert parts[5] == [P.PLAY_STATE_PAUSED]


class FakeBrowser:
    """Answers `viz.screenshot`'s JavaScript like rerun's web viewer, and captures ``png``."""

    def __init__(self, ranges, png):
        self.ranges, self.png, self.cursor = ranges, png, None

    def evaluate(self, expression, timeout=60.0):
        if expression == screenshot.STATE_JS:
            return base64.b64encode(state_bytes(self.ranges, self.cursor, P.PLAY_STATE_PAUSED)).decode()
        request = P.fields(base64.b64decode(expression.split("atob('")[1].split("')")[0]))
        parts = P.fields(request[P.SET_TIME_CURSOR][0])
        self.cursor = (P.fields(parts[2][0])[1][0].decode(), P.fields(parts[3][0])[1][0])
        return {}

    def capture(self):
        return self.png

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass


class FakeServer:
    url = "http://127.0.0.1:1/?url=fake"

    def __init__(self, rrd):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass


def fake_viewer(monkeypatch, plan_rrd, png):
    instants = screenshot.Instants(plan_rrd)
    browser = FakeBrowser(instants.ranges, png)
    monkeypatch.setattr(screenshot, "WebViewer", FakeServer)
    monkeypatch.setattr(screenshot, "HeadlessChromium", lambda url, size: browser)
    monkeypatch.setattr(screenshot, "POLL_SECONDS", 0.01)
    return browser


def test_failed_capture_leaves_the_committed_picture_as_it_was(monkeypatch, plan_rrd, tmp_path, capsys):
    fake_viewer(monkeypatch, plan_rrd, loading_screen())
    picture = tmp_path / "docs" / "plan_rerun.png"
    picture.parent.mkdir()
    picture.write_bytes(b"the committed picture")
    code = screenshot.main([str(plan_rrd), str(picture), "--knot", "liftoff", "--timeout", "0.5"])
    assert code == 1
    assert picture.read_bytes() == b"the committed picture"
    assert sorted(p.name for p in picture.parent.iterdir()) == ["plan_rerun.png"]     # no temporary left
    message = capsys.readouterr().err
    assert "loading screen" in message and "no picture was changed" in message


def test_rendered_capture_is_written_at_the_chosen_knot(monkeypatch, plan_rrd, tmp_path):
    good = rendered_view()
    browser = fake_viewer(monkeypatch, plan_rrd, good)
    instants = screenshot.Instants(plan_rrd)
    written = screenshot.screenshots(plan_rrd, [("liftoff", tmp_path / "a.png"), ("last", tmp_path / "b.png")],
                                     timeout=10)
    assert written == [tmp_path / "a.png", tmp_path / "b.png"] and (tmp_path / "a.png").read_bytes() == good
    assert browser.cursor == (E.TIME_TIMELINE, instants.time_of[21])          # the last shot's knot


class SlowClock:
    """`time` for `viz.screenshot`: each look at the clock takes one second, and sleeping takes none."""

    def __init__(self):
        self.now = 0.0

    def monotonic(self):
        self.now += 1.0
        return self.now

    def sleep(self, seconds):
        pass


def test_a_slow_load_leaves_every_picture_its_whole_budget(monkeypatch, plan_rrd, tmp_path):
    """Loading takes most of the budget (as `make screenshot` once did under load); then three pictures, each within
    the budget on its own but not all within what the load left, are still taken."""
    browser = fake_viewer(monkeypatch, plan_rrd, rendered_view())
    clock = SlowClock()
    monkeypatch.setattr(screenshot, "time", clock)
    loading, answer = {"polls": 0}, browser.evaluate

    def slow_state(expression, timeout=60.0):
        if expression == screenshot.STATE_JS:
            loading["polls"] += 1
            if loading["polls"] < 28:           # half-loaded: the knot timeline not complete yet
                return base64.b64encode(state_bytes({E.KNOT_TIMELINE: (0, 3)})).decode()
        return answer(expression, timeout)
    monkeypatch.setattr(browser, "evaluate", slow_state)
    shots = [(choice, tmp_path / f"{choice}.png") for choice in ("0", "liftoff", "last")]
    assert screenshot.screenshots(plan_rrd, shots, timeout=30) == [out for _, out in shots]
    assert clock.now > 1 + 30                  # the load and the pictures took more than one budget in all
    with pytest.raises(ViewerError, match="finish loading"):
        loading["polls"] = 0
        screenshot.screenshots(plan_rrd, shots, timeout=20)    # a load longer than the budget still fails


def test_knot_choices_resolve_on_the_recording(plan_rrd):
    plan = solved("zigzag_30")[1]
    instants = screenshot.Instants(plan_rrd)
    liftoffs = [g for g, (_, _, k) in enumerate(plan.knots) if k.liftoff]
    assert instants.knot("liftoff") == liftoffs[0] and instants.knot("last") == len(plan.knots) - 1
    assert instants.knot("0") == 0
    times = recording.knot_times(plan)
    assert instants.cursor(liftoffs[0]) == (E.TIME_TIMELINE, round(times[liftoffs[0]] * 1e9))
    assert instants.cursor(0) == (E.TIME_TIMELINE, 0)
    assert instants.ranges[E.KNOT_TIMELINE] == (0, len(plan.knots) - 1)
    for bad, words in (("22", "knots 0 to 21"), ("first", "liftoff")):
        with pytest.raises(ViewerError, match=words):
            instants.knot(bad)


def test_missing_chromium_names_the_package(monkeypatch, plan_rrd, tmp_path, capsys):
    from viz import chromium

    monkeypatch.setattr(chromium.shutil, "which", lambda name: None)
    monkeypatch.setattr(screenshot, "WebViewer", FakeServer)
    assert screenshot.main([str(plan_rrd), str(tmp_path / "x.png")]) == 1
    assert "apt-get install chromium" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_missing_websockets_is_one_line_and_exit_2(monkeypatch, plan_rrd, tmp_path, capsys):
    """A plain pip install has no websockets (a development dependency): one line naming it, not a traceback."""
    import builtins

    real_import = builtins.__import__

    def no_websockets(name, *args, **kwargs):
        if name.startswith("websockets"):
            raise ModuleNotFoundError("No module named 'websockets'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_websockets)
    monkeypatch.setattr(screenshot, "WebViewer", FakeServer)
    assert screenshot.main([str(plan_rrd), str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pip install websockets" in err and "Traceback" not in err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs Debian's chromium (apt-get install chromium)")
def test_real_capture_in_the_web_viewer(plan_rrd, tmp_path):
    """rerun's own web viewer in headless Chromium: the capture at a liftoff passes the rendered-view check."""
    (out,) = screenshot.screenshots(plan_rrd, [("liftoff", tmp_path / "liftoff.png")], size=(1200, 800))
    assert screenshot.rendering_problem(out.read_bytes()) is None
    assert matplotlib.image.imread(out).shape[:2] == (800, 1200)
