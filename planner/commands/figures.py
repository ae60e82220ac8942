"""`climb figures -o DIR [--only NAME ...] [--scenario FILE]`: the papers' figures, recomputed, as DIR/NAME.png.

Every region, line and point is computed by the models (and Fig. 10 of Rimon et al. by planning the
default scenario), never copied from the papers. A name says the paper: or_rimon_* are the figures of
Or & Rimon, rimon_* those of Rimon, Mason, Burdick & Or.
"""

import argparse
import sys
from pathlib import Path

from planner.base.errors import UsageError
from planner.commands.outputs import check_batch_directory

ALL_FIGURES_HINT = "figures (all of them unless --only):"


def catalogue():
    """``{name: draw(out_dir) -> path}`` of every figure, in the order of the papers."""
    from viz import figure_maneuver, figures_equilibrium, figures_stability  # matplotlib only when asked for

    return {**figures_equilibrium.FIGURES, **figures_stability.FIGURES, **figure_maneuver.FIGURES}


def summary(draw):
    """The one-line description of a figure: the first line of its docstring."""
    return draw.__doc__.strip().splitlines()[0]


def _figure_list():
    names = catalogue()
    width = max(map(len, names))
    return "\n".join([ALL_FIGURES_HINT] + [f"  {name:<{width}}  {summary(draw)}" for name, draw in names.items()])


class _HelpWithFigures(argparse.Action):
    """-h/--help that lists the figures: the list needs matplotlib, imported only when help is asked for."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="show this help message, with the list of figures, and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        parser.epilog = _figure_list()
        parser.print_help()
        parser.exit()


def register(subparsers):
    parser = subparsers.add_parser("figures", help="reproduce the papers' figures as PNG files",
                                   description=__doc__.split("\n", 1)[1].strip(), add_help=False,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-h", "--help", action=_HelpWithFigures)
    parser.add_argument("-o", "--output", type=Path, default=Path("figures"),
                        help="output directory (created if missing; default: figures)")
    parser.add_argument("--only", nargs="+", metavar="NAME",
                        help="draw only these figures, e.g. or_rimon_fig3 rimon_fig7 (names listed below)")
    parser.add_argument("--scenario", type=Path, metavar="FILE",
                        help="the scenario that rimon_fig10 plans and draws (default: scenarios/zigzag_30.toml of "
                             "the climb source tree, the paper's setting)")
    parser.set_defaults(run=run)


def unknown_figure(name, names):
    """The message for an unknown --only name: the value, what is allowed, and the new name of an old one."""
    renamed = [n for n in names if n.endswith(f"_{name}")]
    hint = f" (did you mean {' or '.join(renamed)}?)" if renamed else ""
    return f"--only: unknown figure {name!r}{hint}; allowed: {', '.join(names)}"


def _maneuver_scenario(path):
    """The scenario rimon_fig10 plans, loaded before any figure is drawn (a bad one is bad input, exit 2)."""
    from planner.inputs.scenario import load_scenario
    from planner.inputs.shipped import shipped_scenarios

    default = shipped_scenarios().get("zigzag_30")
    if path is None and default is None:      # climb installed without its data files
        raise UsageError("--scenario: rimon_fig10 plans the shipped zigzag_30, which this install does not have; "
                         "pass a scenario file with --scenario FILE")
    return load_scenario(path or default)


def _verified_plan(scenario):
    """The plan rimon_fig10 draws: ``scenario`` planned and verified (`plan_scenario`), or its failure raised."""
    from planner.strategy.attempts import plan_scenario

    outcome = plan_scenario(scenario)
    if outcome.plan is None:
        raise outcome.failure()[1]
    return outcome.plan


def run(args):
    from viz.figure_maneuver import NAME as MANEUVER

    figures = catalogue()
    names = list(dict.fromkeys(args.only or figures))
    for name in names:
        if name not in figures:
            raise UsageError(unknown_figure(name, list(figures)))
    if args.scenario is not None and MANEUVER not in names:
        raise UsageError("--scenario: only rimon_fig10 plans a scenario; add it to --only (or drop --only)")
    scenario = _maneuver_scenario(args.scenario) if MANEUVER in names else None
    check_batch_directory(args.output, writes="DIR/NAME.png")
    args.output.mkdir(exist_ok=True)
    for name in names:
        plan = (_verified_plan(scenario),) if name == MANEUVER else ()
        print(f"{name} written to {figures[name](args.output, *plan)}", file=sys.stderr)
    return 0
