"""The benchmark harness: peak RSS of child processes, the CPU line, and the report / record split."""

import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

import bench.__main__ as bench_main
from bench.harness import Result, cpu_description, python_process

ROOT = Path(__file__).resolve().parent.parent
ALLOCATE = """\
import sys
block = b"x" * (int(sys.argv[1]) << 20)   # written, so resident
print(len(block) >> 20)
sys.exit(int(sys.argv[2]))
"""


@pytest.fixture
def allocate(tmp_path):
    (tmp_path / "allocate.py").write_text(ALLOCATE)
    return tmp_path


def test_peak_rss_of_a_child_counts_its_own_allocation(allocate):
    run = python_process("allocate", [200, 0], cwd=allocate)
    assert (run.returncode, run.stdout) == (0, "200\n")
    assert 200 <= run.peak_mb < 300


def test_peak_rss_of_a_small_child_of_a_large_parent_is_small(allocate):
    # the parent's own 300 MB is what ru_maxrss (os.wait4, RUSAGE_CHILDREN) of any child would report
    ballast = b"x" * (300 << 20)
    python_process("allocate", [200, 0], cwd=allocate)
    small = python_process("allocate", [1, 3], cwd=allocate)
    assert len(ballast) == 300 << 20
    assert small.returncode == 3
    assert small.peak_mb < 60


def test_a_child_killed_before_its_exit_handlers_has_no_peak(tmp_path):
    (tmp_path / "crash.py").write_text("import os, sys\nprint('dying', file=sys.stderr)\nos._exit(7)\n")
    run = python_process("crash", [], cwd=tmp_path)
    assert (run.returncode, run.peak_mb, run.failure) == (7, None, "dying")


def test_cpu_description_names_the_model_and_counts_cpus():
    cpuinfo = "".join(f"processor\t: {i}\nmodel name\t: Example CPU 9000 @ 3.0GHz\ncpu cores\t: 4\n\n"
                      for i in range(8))
    assert cpu_description(cpuinfo).startswith("Example CPU 9000 @ 3.0GHz, 8 logical CPUs (")
    assert "logical CPUs" in cpu_description()


def _fake_modules(monkeypatch, runs):
    """Make `python -m bench` see the modules ``runs`` {name: run function}."""
    for name, run in runs.items():
        monkeypatch.setitem(sys.modules, f"bench.{name}", types.SimpleNamespace(run=run))
    monkeypatch.setattr(bench_main, "_modules", lambda only: list(runs))


def test_a_crashing_module_is_reported_the_others_run_and_the_exit_status_is_1(tmp_path, monkeypatch):
    def crash():
        raise RuntimeError("solver exploded")

    _fake_modules(monkeypatch, {"bench_crash": crash,
                                "bench_fine": lambda: [Result("answer", 42.0, "x", "<= 50 x", True)]})
    report = tmp_path / "out" / "REPORT.md"
    assert bench_main.main(["--report", str(report)]) == 1
    text = report.read_text()
    assert "## crash\n\n**failed**: RuntimeError: solver exploded" in text
    assert "| answer | 42 | x | <= 50 x | yes |  |" in text
    assert "logical CPUs" in text.splitlines()[3]


def _make_bench_record(tmp_path, bench_exit):
    """`make bench-record` in a scratch directory, the bench replaced by a script that writes a report and
    exits ``bench_exit``; returns make's exit code."""
    fake_bin = tmp_path / "bin"
    fake_bin.mkdir()
    python = fake_bin / "python"
    python.write_text(f"#!/bin/sh\nmkdir -p out/bench\necho new > out/bench/REPORT.md\nexit {bench_exit}\n")
    python.chmod(0o755)
    (tmp_path / "bench").mkdir()
    (tmp_path / "bench" / "REPORT.md").write_text("old\n")
    stamp = tmp_path / "stamp"
    stamp.touch()
    return subprocess.run(["make", "-s", "-f", ROOT / "Makefile", "-C", tmp_path, "-o", stamp, "bench-record",
                           f"BIN={fake_bin}", f"STAMP={stamp}"], capture_output=True, text=True).returncode


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_bench_record_replaces_the_record_only_after_a_bench_that_succeeded(tmp_path):
    failed, succeeded = tmp_path / "failed", tmp_path / "succeeded"
    failed.mkdir()
    succeeded.mkdir()
    assert _make_bench_record(failed, bench_exit=1) != 0
    assert (failed / "bench" / "REPORT.md").read_text() == "old\n"
    assert (failed / "out" / "bench" / "REPORT.md").read_text() == "new\n"
    assert _make_bench_record(succeeded, bench_exit=0) == 0
    assert (succeeded / "bench" / "REPORT.md").read_text() == "new\n"
    assert not (succeeded / "bench" / "REPORT.md.tmp").exists()
