"""`climb figures -o DIR [--only NAME ...]`: the papers' figures, drawn from computed regions."""

from pathlib import Path


def _catalogue():
    from viz import figures_equilibrium, figures_stability

    return {**figures_equilibrium.FIGURES, **figures_stability.FIGURES}


def register(subparsers):
    parser = subparsers.add_parser("figures", help="reproduce the papers' figures as PNG files",
                                   description=__doc__)
    parser.add_argument("-o", "--output", type=Path, default=Path("figures"), help="output directory")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="draw only these figures (e.g. fig3 fig7)")
    parser.set_defaults(run=run)


def run(args):
    from ..errors import ScenarioError

    catalogue = _catalogue()
    names = args.only or sorted(catalogue)
    unknown = [n for n in names if n not in catalogue]
    if unknown:
        raise ScenarioError(f"--only: unknown figure {unknown[0]!r}; allowed: {', '.join(sorted(catalogue))}")
    args.output.mkdir(parents=True, exist_ok=True)
    for name in names:
        print(f"{name}: {catalogue[name](args.output)}")
    return 0
