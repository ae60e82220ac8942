"""Run every benchmark module (bench/bench_*.py, each with ``run() -> list[Result]``) and write a report.

    python -m bench [--report out/bench/REPORT.md] [--only NAME]

`make bench` writes out/bench/REPORT.md (not tracked); `make bench-record` runs it and, only when every
module ran, copies it over the committed record bench/REPORT.md. The report is written atomically once all
modules have run; a module that raises is reported as failed, the others still run, and the exit status is 1.
"""

import argparse
import importlib
import pkgutil
import platform
import sys
import time
import traceback
from pathlib import Path

import bench
from bench.harness import cpu_description


def _modules(only):
    names = sorted(m.name for m in pkgutil.iter_modules(bench.__path__) if m.name.startswith("bench_"))
    return [n for n in names if only is None or only in n]


def _format(value):
    return f"{value:.4g}"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    parser.add_argument("--report", type=Path, default=Path("out/bench/REPORT.md"))
    parser.add_argument("--only", help="run only modules whose name contains this")
    args = parser.parse_args(argv)
    lines = ["# climb benchmark report", "",
             f"- date: {time.strftime('%Y-%m-%d %H:%M:%S')}",
             f"- machine: {platform.machine()}, {cpu_description()}, Python {platform.python_version()}",
             "- each time is the median of several runs (bench/harness.py); ratios come from one run", ""]
    missed, crashed = 0, []
    for name in _modules(args.only):
        print(f"running {name} ...", flush=True)
        lines.append(f"## {name.removeprefix('bench_')}")
        lines.append("")
        try:
            rows = importlib.import_module(f"bench.{name}").run()
        except Exception as error:   # the other modules still run; the exit status says the bench failed
            traceback.print_exc()
            crashed.append(name)
            lines += [f"**failed**: {type(error).__name__}: {error}", ""]
            continue
        lines += ["| benchmark | value | unit | target | met | note |", "|---|---|---|---|---|---|"]
        for row in rows:
            met = "" if row.met is None else ("yes" if row.met else "**no**")
            missed += row.met is False
            lines.append(f"| {row.name} | {_format(row.value)} | {row.unit} | {row.target} | {met} | {row.note} |")
            print(f"  {row.name}: {_format(row.value)} {row.unit} {row.target} {met}", flush=True)
        lines.append("")
    args.report.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.report.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(args.report)
    print(f"report written to {args.report} ({missed} target(s) missed)")
    if crashed:
        print(f"bench failed: {', '.join(crashed)} raised an error (see above and the report)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
