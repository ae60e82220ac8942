"""The live progress line of `climb plan` on stderr (also per scenario in batch mode, `commands.plan_batch`)."""

import sys


class ProgressLine:
    """The live progress line: overwritten in place on a terminal, every 10th iterate otherwise."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.tty, self.last = self.stream.isatty(), None

    def __call__(self, iterate):
        self.last = (f"  iteration {iterate.iteration:4d}   objective {iterate.objective: .6e}   "
                     f"infeasibility {iterate.infeasibility:.2e}")
        if self.tty:
            self.stream.write("\r" + self.last)
            self.stream.flush()
        elif iterate.iteration % 10 == 0:
            print(self.last, file=self.stream, flush=True)

    def close(self):
        if self.tty and self.last is not None:
            self.stream.write("\n")
        elif self.last is not None:
            print(self.last, file=self.stream, flush=True)
