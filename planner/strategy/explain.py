"""Text for ``climb plan``: one summary line of a plan's contact-sequence search and, with ``--explain``,
why each segment was skipped and what each candidate gave (from the plan file's ``search`` record)."""

import math

from planner.strategy.graph import PRUNE_REASONS

STOPS = {
    "proved": "no candidate left unsolved can be cheaper (the next lower bound {bound} is not below the cost)",
    "exhausted": "every candidate of the graph was tried",
    "budget": "stopped after goal.evaluations solves; an unsolved candidate could cost at most {gap} less "
              "(the next lower bound is {bound})",
}


def _number(value):
    return "none" if value is None or (isinstance(value, float) and not math.isfinite(value)) else f"{value:.6g}"


def _suspects(search):
    count = search["suspect"]
    return "" if not count else (f"; {count} swing(s) set aside, with every candidate making them, after a "
                                 f"solve failed there, which proves nothing, so they are not ruled out")


def _stop(search):
    """Why the search stopped, and what its claim leaves open: candidates of lower bound below the chosen
    cost whose solve failed were not ruled out (a failed solve proves nothing)."""
    text = STOPS[search["stop"]].format(bound=_number(search["next_lower_bound"]), gap=_number(search["gap"]))
    cost = search["candidates"][search["chosen"]]["cost"]
    open_ = sum(c["status"] == "not solved" and c["lower_bound"] is not None and c["lower_bound"] < cost
                for c in search["candidates"])
    if open_:
        text += (f"; but {open_} solved candidate(s) of lower bound below the chosen cost found no plan and have "
                 f"no certificate, so they are not ruled out")
    return text


def search_line(search):
    """The summary line: the chosen sequence, how many candidates, why the search stopped, its time."""
    chosen = search["candidates"][search["chosen"]]
    solved = len(search["candidates"])
    stop = _stop(search)
    return (f"  goal x = {search['goal_x']:g} m: {len(chosen['targets'])} swings onto segments {chosen['targets']} "
            f"(legs {' '.join(map(str, chosen['legs']))}), the best of {solved} candidate(s) solved "
            f"({search['certified']} more certified infeasible before solving{_suspects(search)}); {stop}; search "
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
    lines.append(f"  swings set aside (with every candidate making them) after a solve failed at them: "
                 f"{search['suspect']} (not ruled out: a failed solve proves nothing)")
    lines.append("  segments ahead of the start not used by the chosen sequence:")
    if not search["skipped"]:
        lines.append("    none")
    for row in search["skipped"]:
        x0, x1 = (terrain.vertices[row["segment"] + i][0] for i in (0, 1))
        angle = math.degrees(terrain.angle(row["segment"]))
        lines.append(f"    segment {row['segment']:3d} (x {x0:.3f}..{x1:.3f} m, {angle:+.1f} deg, "
                     f"mu {terrain.mu(row['segment']):.3g}): {row['reason']}: {row['detail']}")
    lines.append("  candidates, in the order solved (lower bound: no plan on the sequence costs less):")
    for i, c in enumerate(search["candidates"]):
        mark = "chosen" if i == search["chosen"] else c["status"]
        detail = "" if c["detail"] is None else f"; {c['detail']}"
        lines.append(f"    {i:3d} {mark:11s} segments {c['targets']}, lower bound {_number(c['lower_bound'])}, "
                     f"cost {_number(c['cost'])}, {c['iterations']} iterations, {c['time_s']:.3g} s{detail}")
    lines.append(f"  stop: {_stop(search)}")
    return "\n".join(lines)
