"""Command-line options for viewers, shared by `climb plan` and `climb replay`.

Kept apart from `viz.live` so that parsing arguments does not import rerun.
"""


def add_viewer_arguments(parser):
    """Add ``--rrd FILE | --spawn | --serve`` and ``--figure PNG`` to an argparse parser."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--rrd", metavar="FILE", help="write a rerun recording (.rrd), atomically")
    group.add_argument("--spawn", action="store_true", help="stream to a native rerun viewer (started on 127.0.0.1)")
    group.add_argument("--serve", action="store_true",
                       help="serve rerun's web viewer on 127.0.0.1 and stream to it (Ctrl-C stops it)")
    parser.add_argument("--figure", metavar="PNG", help="also draw the whole plan with matplotlib into this PNG")


def wants_viewer(args):
    """Whether ``args`` (from `add_viewer_arguments`) ask for a recording."""
    return bool(args.rrd or args.spawn or args.serve)
