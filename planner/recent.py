"""`Recent`: a cache of built solvers and transcriptions that keeps only the most recently used.

A batch of scenarios (`planner.batch`) or a long session builds many problem
structures; keeping all of them would grow memory without bound (tens of MB per
long structure), while the reuse that pays happens between neighbours: the
selection rounds and attempts of one scenario, and scenarios of equal structure.
"""

from collections import OrderedDict


class Recent(OrderedDict):
    """At most ``size`` entries; the least recently used is dropped first."""

    def __init__(self, size):
        super().__init__()
        self.size = size

    def get_or_build(self, key, build):
        """The entry of ``key``, built with ``build()`` on a miss."""
        if key in self:
            self.move_to_end(key)
            return self[key]
        value = self[key] = build()
        while len(self) > self.size:
            self.popitem(last=False)
        return value
