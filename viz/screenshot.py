"""Screenshot a rerun recording in rerun's web viewer with headless Chromium (Debian's ``chromium``).

    .venv/bin/python -m viz.screenshot plan.rrd docs/plan_rerun.png [--size 1400x900]

Serves the .rrd with ``rerun --serve-web`` on 127.0.0.1 (analytics off), points headless Chromium
(software WebGL) at the URL the viewer prints, and always stops the server afterwards. Chromium's
``--virtual-time-budget`` lets the viewer load and render before the picture is taken.
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from .viewer import ViewerError, WebViewer

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--no-first-run", "--run-all-compositor-stages-before-draw", "--hide-scrollbars"]


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    raise ViewerError("headless Chromium is needed for screenshots: apt-get install chromium")


def screenshot(rrd, out, size=(1400, 900), budget_ms=90000, timeout=180, attempts=3):
    """Render ``rrd`` in the web viewer (time cursor at the end) and write the PNG ``out``; returns its path.

    A picture of the loading screen (the viewer's bundle not started in time) is retried.
    """
    out = Path(out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    for attempt in range(1, attempts + 1):
        out.unlink(missing_ok=True)
        with WebViewer(Path(rrd).resolve()) as viewer, tempfile.TemporaryDirectory() as profile:
            command = [chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                       f"--window-size={size[0]},{size[1]}", f"--virtual-time-budget={budget_ms}",
                       f"--screenshot={out}", viewer.url]
            result = subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)
        if not out.exists():
            raise ViewerError(f"chromium wrote no screenshot (exit {result.returncode}): {result.stderr[-500:]}")
        if looks_rendered(out):
            return out
        print(f"attempt {attempt}: the viewer was still loading; retrying", file=sys.stderr)
    raise ViewerError(f"the viewer did not finish loading in {attempts} attempts ({out} shows the loading screen)")


def looks_rendered(png):
    """False for the viewer's dark, almost uniform loading screen (mean luminance below 0.2)."""
    import matplotlib.image

    pixels = matplotlib.image.imread(png)[..., :3]
    return float(pixels.mean()) > 0.2


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rrd", help="recording to show (.rrd)")
    parser.add_argument("out", help="PNG to write")
    parser.add_argument("--size", default="1400x900", help="window size WIDTHxHEIGHT (default 1400x900)")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    try:
        print(screenshot(args.rrd, args.out, (width, height)))
    except (ViewerError, subprocess.TimeoutExpired) as error:
        print(f"viz.screenshot: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
