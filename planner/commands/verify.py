"""`climb verify PLAN [--scenario FILE [--steps N]] [--json]`: re-check a plan file with the numeric models,
independently of the NLP.

Robust frictional equilibrium for the four box vertices (an LP per knot and
vertex, Or & Rimon Thm. 1-2), three-leg lambdas, the two-leg equilibrium line
and kappa_G at liftoff, the bounded-sliding cone during each swing (Rimon et al.
Thm. 1, eq. 20, Lemma 6.2), footholds on their segments, reach and clearances,
the motion between knots and the touchdown instants; the values the file stores
for the viewer and the figures (forces, multipliers, kappa_G, margins, predicted
sliding) must equal their recomputation. `planner.verify` lists every condition
and its tolerance.

Without --scenario the checks trust the scenario embedded in the plan, and the
report says so. With --scenario FILE they run against your scenario file
instead (--steps N overrides its gait.swings, as for `climb plan --steps N`),
and the report lists every difference between the plan's copy and the file
(key, plan value, file value).

Exit 0 when all hold, 1 with the list of violations (phase, knot, condition,
amount), 2 when the plan or the scenario file is not readable or invalid.
"""

import json

from ..plan_reader import read_plan
from ..scenario import load_scenario
from ..verify import verify_plan
from .plan import _positive

EXIT_VIOLATIONS = 1


def register(subparsers):
    parser = subparsers.add_parser("verify", help="independently re-check every knot of a plan file",
                                   description=__doc__)
    parser.add_argument("plan", help="plan file written by `climb plan` (.json)")
    parser.add_argument("--scenario", metavar="FILE",
                        help="check against this scenario file (.toml) instead of the plan's embedded copy, and "
                             "list the differences between the two")
    parser.add_argument("--steps", type=_positive, metavar="N",
                        help="with --scenario: number of swings (overrides gait.swings, as `climb plan --steps`)")
    parser.add_argument("--json", action="store_true", help="print a machine-readable report (JSON) on stdout")
    parser.set_defaults(run=run, parser=parser)


def run(args):
    if args.steps is not None and args.scenario is None:
        args.parser.error("--steps needs --scenario FILE (it overrides the file's gait.swings)")
    plan = read_plan(args.plan)
    scenario = None if args.scenario is None else load_scenario(args.scenario, swings=args.steps)
    report = verify_plan(plan, scenario=scenario)
    if args.json:
        print(json.dumps({"file": str(args.plan), "scenario_file": args.scenario, **report.to_dict()}, indent=2))
    else:
        print(report.format(f"{args.plan} ({report.name})"))
    return 0 if report.ok else EXIT_VIOLATIONS
