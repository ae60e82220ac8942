"""Golden optimal costs: one file with the cost, status and Ipopt iterations (all attempts) of every scenario.

    python -m planner.golden            # re-solve every scenario and compare with the file
    python -m planner.golden --update   # re-solve and rewrite tests/golden_costs.json

tests/cli/test_golden.py re-solves each scenario and compares the cost with rtol 1e-6
and the status exactly. Update the file (and say why in the commit) whenever a
change to the model, the cost or a scenario moves an optimum on purpose.
"""

import argparse
import json
import math
import sys
from pathlib import Path

from planner.base.atomic import write_atomically
from planner.base.errors import InfeasibleError
from planner.inputs.scenario import load_scenario
from planner.strategy.attempts import plan_scenario

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
GOLDEN = ROOT / "tests" / "golden_costs.json"
RTOL = 1e-6


def scenario_paths():
    """Every shipped scenario file, sorted by name."""
    return sorted(SCENARIOS.glob("*.toml"))


def record(path):
    """``{"status", "cost", "iterations"}`` of one scenario, re-solved now."""
    scenario = load_scenario(path)
    try:
        outcome = plan_scenario(scenario)
    except InfeasibleError:          # refused before solving (contact normals, certificates)
        return {"status": "refused", "cost": None, "iterations": 0}
    iterations = sum(a["iterations"] for a in outcome.attempts)
    if outcome.plan is None:         # the first attempt's Ipopt status: an iteration limit proves nothing
        return {"status": outcome.attempts[0]["return_status"], "cost": None, "iterations": iterations}
    return {"status": outcome.plan.status, "cost": outcome.plan.cost, "iterations": iterations}


def load_golden(path=GOLDEN):
    return json.loads(Path(path).read_text())["scenarios"]


def matches(expected, actual):
    """True when the status agrees and the costs agree to RTOL (iteration counts are informative only)."""
    if expected["status"] != actual["status"]:
        return False
    if expected["cost"] is None or actual["cost"] is None:
        return expected["cost"] is actual["cost"]
    return math.isclose(actual["cost"], expected["cost"], rel_tol=RTOL, abs_tol=1e-12)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m planner.golden", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--update", action="store_true", help=f"rewrite {GOLDEN.relative_to(ROOT)}")
    args = parser.parse_args(argv)
    actual = {path.stem: record(path) for path in scenario_paths()}
    if args.update:
        write_atomically(GOLDEN, json.dumps({"rtol": RTOL, "scenarios": actual}, indent=2, sort_keys=True) + "\n")
        for name, entry in actual.items():
            print(f"{name}: {entry['status']}, cost {entry['cost']}, {entry['iterations']} iterations")
        print(f"written {GOLDEN}")
        return 0
    expected = load_golden()
    bad = 0
    for name, entry in actual.items():
        ok = name in expected and matches(expected[name], entry)
        bad += not ok
        print(f"{'ok  ' if ok else 'DIFF'} {name}: {entry} (golden {expected.get(name)})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
