"""`climb verify PLAN [--json]`: re-check every knot of a plan file with the numeric models, independently of the NLP.

Robust frictional equilibrium for the four box vertices (an LP per knot and
vertex, Or & Rimon Thm. 1-2), three-leg lambdas, the two-leg equilibrium line
and kappa_G at liftoff, the bounded-sliding cone during each swing (Rimon et al.
Thm. 1, eq. 20, Lemma 6.2), footholds on their segments, reach and clearances;
`planner.verify` lists every condition and its tolerance. Exit 0 when all hold,
1 with the list of violations (phase, knot, condition, amount), 2 when the file
is not a readable plan.
"""

import json

from ..plan_reader import read_plan
from ..verify import verify_plan

EXIT_VIOLATIONS = 1


def register(subparsers):
    parser = subparsers.add_parser("verify", help="independently re-check every knot of a plan file",
                                   description=__doc__)
    parser.add_argument("plan", help="plan file written by `climb plan` (.json)")
    parser.add_argument("--json", action="store_true", help="print a machine-readable report (JSON) on stdout")
    parser.set_defaults(run=run)


def run(args):
    report = verify_plan(read_plan(args.plan))
    if args.json:
        print(json.dumps({"file": str(args.plan), **report.to_dict()}, indent=2))
    else:
        print(report.format(f"{args.plan} ({report.name})"))
    return 0 if report.ok else EXIT_VIOLATIONS
