"""The live progress line of `climb plan` on stderr (also per scenario in batch mode, `commands.plan_batch`)."""

import sys
import time


class ProgressLine:
    """The live progress line: overwritten in place on a terminal, every 10th iterate otherwise."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.tty, self.last = self.stream.isatty(), None
        self._started = time.perf_counter()

    def stage(self, text):
        """A step before Ipopt's iterates (`planner.nlp.solve.report_stage`): what runs now, and since when."""
        line = f"  {text} ({time.perf_counter() - self._started:.1f} s)"
        if self.tty:
            self.stream.write("\r\033[K" + line)
            self.stream.flush()
        else:
            print(line, file=self.stream, flush=True)

    def __call__(self, iterate):
        self.last = (f"  iteration {iterate.iteration:4d}   objective {iterate.objective: .6e}   "
                     f"infeasibility {iterate.infeasibility:.2e}")
        if self.tty:
            self.stream.write("\r\033[K" + self.last)
            self.stream.flush()
        elif iterate.iteration % 10 == 0:
            print(self.last, file=self.stream, flush=True)

    def close(self):
        if self.tty and self.last is not None:
            self.stream.write("\n")
        elif self.last is not None:
            print(self.last, file=self.stream, flush=True)
