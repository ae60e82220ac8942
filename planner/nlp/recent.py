"""`Recent`: a cache of built solvers and transcriptions that keeps only the most recently used.

A batch of scenarios (`planner.batch`) or a long session builds many problem
structures; keeping all of them would grow memory without bound (a 64-swing
structure holds about 100 MB), while the reuse that pays happens between
neighbours: the attempts of one scenario, and scenarios of equal structure. The
budget counts knots, so many small structures stay cached but a long climb keeps
only the latest (its selection rounds never reuse an earlier one).
"""

from collections import OrderedDict


class Recent(OrderedDict):
    """Entries whose total ``weight(key)`` stays within ``budget``, the least recently used dropped first;
    the newest entry stays whatever its weight."""

    def __init__(self, budget, weight):
        super().__init__()
        self.budget, self.weight = budget, weight

    def get_or_build(self, key, build):
        """The entry of ``key``, built with ``build()`` on a miss."""
        if key in self:
            self.move_to_end(key)
            return self[key]
        value = self[key] = build()
        while len(self) > 1 and sum(map(self.weight, self)) > self.budget:
            self.popitem(last=False)
        return value
