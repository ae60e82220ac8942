"""Why a solve failed: the phase, knot and constraint family with the largest violation.

Ipopt returns its last iterate even when it gives up (local infeasibility,
iteration limit, restoration failure). Evaluating every constraint row there
and taking the largest violation ``max(lb - g, g - ub, 0)`` names the condition
that could not be met, which `planner.plan.schedule` maps back to a phase and knot.
"""

from dataclasses import asdict, dataclass

import numpy as np

from planner.base.errors import InfeasibleError, SolverError

FEASIBLE = 1e-6   # violation below which the last iterate counts as feasible (Ipopt failed otherwise)


@dataclass(frozen=True)
class Diagnosis:
    return_status: str
    iterations: int
    phase: int                # phase index in the plan
    phase_kind: str           # "stance" or "swing"
    knot: int                 # knot index inside the phase
    family: str               # constraint family (planner/nlp/constraints/<family>.py)
    detail: str               # which condition of the family
    violation: float          # largest violation (units of the family's rows)

    @property
    def infeasible(self):
        return self.violation > FEASIBLE

    def message(self):
        where = f"phase {self.phase} ({self.phase_kind}), knot {self.knot}"
        if not self.infeasible:
            return (f"Ipopt stopped with {self.return_status} after {self.iterations} iterations at a point that "
                    f"meets every constraint (largest violation {self.violation:.2e}: {self.family} at {where}); "
                    f"try a larger solver.max_iter or a looser solver.tol")
        return (f"no plan: Ipopt stopped with {self.return_status} after {self.iterations} iterations; the largest "
                f"violation is {self.family} ({self.detail}) = {self.violation:.3g} at {where}")

    def error(self):
        """The `InfeasibleError` (or `SolverError` when the last iterate is feasible) to raise."""
        if not self.infeasible:
            return SolverError(self.message())
        return InfeasibleError(self.message(), phase=self.phase, knot=self.knot, family=self.family,
                               violation=self.violation)

    def to_dict(self):
        return asdict(self)


def diagnose(solution):
    """The `Diagnosis` of a solution (meaningful when ``solution.success`` is False)."""
    tr = solution.transcription
    violation = np.maximum(np.maximum(tr.lbg - solution.g, solution.g - tr.ubg), 0.0)
    row = int(np.argmax(violation))
    block = tr.rows[tr.row_block[row]]
    knot = tr.knots[tr.row_knot[row]]
    phase = tr.schedule.phases[knot.phase]
    detail = block.detail
    if block.labels:
        first = int(np.flatnonzero(tr.row_block == tr.row_block[row])[0])
        detail = f"{detail}; {block.labels[(row - first) % len(block.labels)]}"
    return Diagnosis(return_status=solution.return_status, iterations=solution.iterations, phase=knot.phase,
                     phase_kind=phase.kind, knot=knot.index, family=block.family, detail=detail,
                     violation=float(violation[row]))
