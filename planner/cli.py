"""The `climb` command line."""
import sys


def main(argv=None):
    print("climb: no commands yet", file=sys.stderr)
    return 2
