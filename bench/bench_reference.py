"""The default `climb plan` process against a reference version of the planner, measured side by side (issue 24).

The reference is commit REFERENCE (a3859f5, the planner before the whole-motion and strong-equilibrium rows),
exported with `git archive` into a temporary folder and run with this checkout's interpreter and pinned
dependencies from that folder (its own `planner` and `models` come first on sys.path). Both plan the default
scenario as separate processes, in interleaved pairs (reference, current) so that a change of the machine's
load hits both alike; the ratio of the median CPU times is the figure, the wall times are reported beside it.
Without git or the commit (an exported tarball of climb), the module reports that it could not run.
"""

import shutil
import statistics
import subprocess
import tarfile
import tempfile
from pathlib import Path

from bench.harness import Result, at_most, climb_process

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = "a3859f5"
PAIRS = 7
SCENARIO = Path("scenarios") / "zigzag_30.toml"


def _export(commit, directory):
    """The tree of ``commit`` extracted into ``directory``; False when git or the commit is not available."""
    if shutil.which("git") is None:
        return False
    archive = Path(directory) / "reference.tar"
    done = subprocess.run(["git", "archive", "--format=tar", "-o", str(archive), commit], cwd=ROOT,
                          capture_output=True, text=True)
    if done.returncode != 0:
        return False
    with tarfile.open(archive) as tar:
        tar.extractall(Path(directory) / "tree", filter="data")
    return True


def run() -> list[Result]:
    with tempfile.TemporaryDirectory(prefix="bench-reference-") as directory:
        if not _export(REFERENCE, directory):
            return [Result(f"default process against {REFERENCE}", float("nan"), "x", "", None,
                           f"not measured: git or commit {REFERENCE} not available here")]
        tree = Path(directory) / "tree"
        runs = {"reference": [], "current": []}
        for i in range(PAIRS):
            for name, cwd in (("reference", tree), ("current", ROOT)):
                run_ = climb_process(["plan", cwd / SCENARIO, "-o", Path(directory) / f"{name}_{i}.json"], cwd=cwd)
                if run_.returncode != 0:
                    raise RuntimeError(f"{name} climb plan failed: {run_.failure}")
                runs[name].append(run_)
    cpu = {name: statistics.median(r.cpu_seconds for r in group) for name, group in runs.items()}
    wall = {name: statistics.median(r.seconds for r in group) for name, group in runs.items()}
    return [
        Result(f"default `climb plan` process at {REFERENCE}, CPU", cpu["reference"], "s",
               note=f"median of {PAIRS}; wall {wall['reference']:.3f} s"),
        Result("default `climb plan` process now, CPU", cpu["current"], "s",
               note=f"median of {PAIRS}; wall {wall['current']:.3f} s"),
        at_most(f"default process CPU: now / {REFERENCE}", cpu["current"] / cpu["reference"], "x", 1.0,
                f"{PAIRS} interleaved pairs"),
        at_most("default `climb plan` process now, wall", wall["current"], "s", 0.5,
                "the target holds on an idle machine; a loaded one stretches it"),
    ]
