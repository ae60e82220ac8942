"""Text for ``climb plan``: one summary line of a plan's contact-sequence search and, with ``--explain``,
why each segment was skipped and what each candidate gave (from the plan file's ``search`` record)."""

import math

from planner.strategy.graph import PRUNE_REASONS

STOPS = {
    "proved": "the best of the stated search space (up to Ipopt's local optima): every candidate not solved has a "
              "lower bound of at least the cost (the next is {bound})",
    "exhausted": "the best of the stated search space (up to Ipopt's local optima): every candidate of the graph "
                 "was tried",
    "open": "not proved: the bound or the queue ended the search, but {open} candidate(s) found no plan and have no "
            "certificate, so they are not ruled out and could cost up to {gap} less: {listed}",
    "budget": "not proved: stopped after goal.evaluations candidates; a candidate not ruled out could cost up to "
              "{gap} less (the next lower bound is {bound}{also})",
}


def _number(value):
    return "none" if value is None or (isinstance(value, float) and not math.isfinite(value)) else f"{value:.6g}"


def _listed(search):
    return "; ".join(f"segments {search['candidates'][i]['targets']} (lower bound "
                     f"{_number(search['candidates'][i]['lower_bound'])})" for i in search["open"])


def _stop(search):
    """Why the search stopped and what it claims: the best of the stated space, or the gap and every candidate
    not ruled out (a failed solve proves nothing)."""
    also = "" if not search["open"] else f"; and {len(search['open'])} solved without a plan: {_listed(search)}"
    return STOPS[search["stop"]].format(bound=_number(search["next_lower_bound"]), gap=_number(search["gap"]),
                                        open=len(search["open"]), listed=_listed(search), also=also)


def search_line(search):
    """The summary line: the chosen sequence, how many candidates, why the search stopped, its time."""
    chosen = search["candidates"][search["chosen"]]
    solved = len(search["candidates"])
    stop = _stop(search)
    return (f"  goal x = {search['goal_x']:g} m: {len(chosen['targets'])} swings onto segments {chosen['targets']} "
            f"(legs {' '.join(map(str, chosen['legs']))}), the best of {solved} candidate(s) solved in "
            f"{search['solves']} NLP solves ({search['certified']} more certified infeasible before solving); "
            f"{stop}; search "
            f"{search['time_s']:.3g} s ({search['states']} stances in the graph, built in "
            f"{search['graph_time_s']:.3g} s); climb plan --explain says why segments were skipped")


def explain(search, terrain):
    """The ``--explain`` report: pruned swings by condition, every segment skipped and why, the candidates."""
    lines = ["contact-sequence search (" + search["algorithm"] + ")",
             f"  graph: {search['states']} stances reachable; swings refused by a necessary condition:"]
    for reason, count in sorted(search["pruned"].items()):
        lines.append(f"    {reason:10s} {count:6d}  {PRUNE_REASONS[reason]}")
    lines.append(f"  liftoffs certified infeasible: {search['dead_states']}, dropping {search['certified']} "
                 f"candidate(s) before solving")
    lines.append("  segments ahead of the start not used by the chosen sequence:")
    if not search["skipped"]:
        lines.append("    none")
    for row in search["skipped"]:
        x0, x1 = (terrain.vertices[row["segment"] + i][0] for i in (0, 1))
        angle = math.degrees(terrain.angle(row["segment"]))
        lines.append(f"    segment {row['segment']:3d} (x {x0:.3f}..{x1:.3f} m, {angle:+.1f} deg, "
                     f"mu {terrain.mu(row['segment']):.3g}): {row['reason']}: {row['detail']}")
    lines.append("  candidates, in the order solved (lower bound: no plan on the sequence costs less; a failed one "
                 "is retried with every other attempt, then from its neighbour's solution):")
    for i, c in enumerate(search["candidates"]):
        mark = "chosen" if i == search["chosen"] else c["status"]
        detail = "" if c["detail"] is None else f"; {c['detail']}"
        lines.append(f"    {i:3d} {mark:11s} segments {c['targets']}, lower bound {_number(c['lower_bound'])}, "
                     f"cost {_number(c['cost'])}, {c['solves']} solve(s), {c['iterations']} iterations, "
                     f"{c['time_s']:.3g} s{detail}")
    lines.append(f"  stop: {_stop(search)}")
    return "\n".join(lines)
