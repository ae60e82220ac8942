"""Run every benchmark module (bench/bench_*.py, each with ``run() -> list[Result]``) and write a report.

    python -m bench --report bench/REPORT.md [--only NAME]
"""

import argparse
import importlib
import pkgutil
import platform
import sys
import time
from pathlib import Path

import bench


def _modules(only):
    names = sorted(m.name for m in pkgutil.iter_modules(bench.__path__) if m.name.startswith("bench_"))
    return [n for n in names if only is None or only in n]


def _format(value):
    return f"{value:.4g}"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    parser.add_argument("--report", type=Path, default=Path("bench/REPORT.md"))
    parser.add_argument("--only", help="run only modules whose name contains this")
    args = parser.parse_args(argv)
    lines = ["# climb benchmark report", "",
             f"- date: {time.strftime('%Y-%m-%d %H:%M:%S')}",
             f"- machine: {platform.machine()}, {platform.processor() or 'unknown cpu'}, Python {platform.python_version()}",
             "- each time is the median of several runs (bench/harness.py); ratios come from one run", ""]
    failures = 0
    for name in _modules(args.only):
        module = importlib.import_module(f"bench.{name}")
        print(f"running {name} ...", flush=True)
        rows = module.run()
        lines += [f"## {name.removeprefix('bench_')}", "", "| benchmark | value | unit | target | met | note |",
                  "|---|---|---|---|---|---|"]
        for row in rows:
            met = "" if row.met is None else ("yes" if row.met else "**no**")
            failures += row.met is False
            lines.append(f"| {row.name} | {_format(row.value)} | {row.unit} | {row.target} | {met} | {row.note} |")
            print(f"  {row.name}: {_format(row.value)} {row.unit} {row.target} {met}", flush=True)
        lines.append("")
    args.report.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.report.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(args.report)
    print(f"report written to {args.report} ({failures} target(s) missed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
