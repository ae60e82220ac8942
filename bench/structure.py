"""The structure of climb's code, read from its imports (issue 27's drawing): `python -m bench.structure`.

Prints the floors of ``planner`` (the longest chain of imports between its modules), the import circles
(strongly connected sets of modules), the imports from ``viz`` into ``planner``, every import against the arrows
of `ARROWS`, and the walk of a scenario from `planner.batch.plan_one` (the files of the first `WALK_CALLS` calls
into climb's code that hold the scenario: how many stays, in how many files, how many returns to a file left
before). tests/test_architecture.py fails on a circle or an import against the arrows.
"""

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("models", "planner", "viz")
WALK_CALLS = 400

_PLAN_DATA = ("models", "planner.base", "planner.inputs", "planner.plan")
_BELOW_JOBS = _PLAN_DATA + ("planner.nlp", "planner.verify", "planner.strategy")
ARROWS = {   # unit -> the units its modules may import (besides its own); a unit is the longest matching prefix
    "models": (),
    "planner.base": ("models",),
    "planner.inputs": ("models", "planner.base"),
    "planner.plan": ("models", "planner.base", "planner.inputs"),
    "viz": _PLAN_DATA,
    "planner.nlp": _PLAN_DATA,
    "planner.verify": _PLAN_DATA + ("planner.nlp.cost",),    # the cost's terms, recomputed
    "planner.strategy": _PLAN_DATA + ("planner.nlp", "planner.verify"),
    "planner.batch": _BELOW_JOBS,
    "planner.golden": _BELOW_JOBS,
    "planner.sim": _PLAN_DATA + ("viz",),
    "planner.sweeps": _BELOW_JOBS + ("planner.batch", "viz"),
    "planner.commands": _BELOW_JOBS + ("planner.batch", "planner.sim", "planner.sweeps", "viz"),
    "planner.cli": ("models", "planner.base", "planner.commands"),
    "planner": ("models.lazy",),   # the package's public names are imported on first use, by name
}


def module_files(root=ROOT):
    """``{dotted module name: path}`` of every module of `PACKAGES` under ``root``."""
    modules = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def import_graph(root=ROOT):
    """``{module: [(line, imported module), ...]}``: every import statement of every module (those inside
    functions too), resolved to the climb module it loads."""
    modules = module_files(root)
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = []
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    head = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(head + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            else:
                continue
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target and target != name:
                    edges.append((node.lineno, target))
        graph[name] = edges
    return graph


def unit_of(module):
    """The unit of `ARROWS` ``module`` belongs to (the longest prefix), or None."""
    units = [u for u in ARROWS if module == u or module.startswith(u + ".")]
    return max(units, key=len, default=None)


def allowed(importer, imported):
    """Whether `ARROWS` lets ``importer`` import ``imported``."""
    unit = unit_of(importer)
    if unit_of(imported) == unit:
        return True
    return any(imported == a or imported.startswith(a + ".") for a in ARROWS[unit])


def against_the_arrows(graph):
    """``[(importer, line, imported)]`` of every import `ARROWS` forbids."""
    return [(name, line, target) for name, edges in graph.items() for line, target in edges
            if not allowed(name, target)]


def circles(graph):
    """The strongly connected sets of more than one module (Tarjan's algorithm, iteratively)."""
    successors = {name: sorted({t for _, t in edges}) for name, edges in graph.items()}
    index, low, stack, on_stack, found = {}, {}, [], set(), []
    for start in successors:
        if start in index:
            continue
        work = [(start, 0)]
        while work:
            node, i = work.pop()
            if i == 0:
                index[node] = low[node] = len(index)
                stack.append(node)
                on_stack.add(node)
            for j in range(i, len(successors[node])):
                nxt = successors[node][j]
                if nxt not in index:
                    work += [(node, j + 1), (nxt, 0)]
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                if low[node] == index[node]:
                    members = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        members.append(member)
                        if member == node:
                            break
                    if len(members) > 1:
                        found.append(sorted(members))
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
    return found


def floors(graph, package="planner"):
    """The floors of ``package``: the longest chain of imports between its parts (its own modules and
    sub-packages, each taken whole; a circle counts as one floor)."""
    def part(name):
        return ".".join(name.split(".")[:2])

    inside = {part(n) for n in graph if n.startswith(package + ".")}
    below = {p: set() for p in inside}
    for name, edges in graph.items():
        if part(name) in inside:
            below[part(name)] |= {part(t) for _, t in edges if part(t) in inside and part(t) != part(name)}
    height = {}

    def floor(p, seen=()):
        if p not in height:
            height[p] = 1 + max((floor(q, seen + (p,)) for q in below[p] if q not in seen), default=0)
        return height[p]

    return max(floor(p) for p in inside)


def scenario_walk(scenario_path=ROOT / "scenarios" / "zigzag_30.toml", calls=WALK_CALLS):
    """The files a loaded scenario visits from `planner.batch.plan_one`: the file of each of the first ``calls``
    calls into climb's code whose frame holds the scenario. ``(files in order, stays, distinct files, returns)``."""
    from planner.batch import plan_one
    from planner.inputs.scenario import load_scenario

    scenario, visited = load_scenario(scenario_path), []

    def tracer(frame, event, arg):
        if event == "call" and len(visited) < calls:
            path = Path(frame.f_code.co_filename)
            if path.is_relative_to(ROOT) and path.relative_to(ROOT).parts[0] in PACKAGES:
                if any(value is scenario for value in frame.f_locals.values()):
                    visited.append(str(path.relative_to(ROOT)))
        return None

    sys.settrace(tracer)
    try:
        plan_one(scenario, scenario.name)
    finally:
        sys.settrace(None)
    stays = [f for i, f in enumerate(visited) if i == 0 or visited[i - 1] != f]
    return stays, len(stays), len(set(stays)), len(stays) - len(set(stays))


def main():
    graph = import_graph()
    viz = [(n, line, t) for n, edges in graph.items() if unit_of(n) == "viz" for line, t in edges
           if t.startswith("planner")]
    print(f"floors inside planner: {floors(graph)}")
    print(f"circles: {len(circles(graph))} {circles(graph)}")
    print(f"imports from viz into planner: {len(viz)} ({', '.join(sorted({t for _, _, t in viz}))})")
    print(f"imports against the arrows: {against_the_arrows(graph)}")
    stays, count, files, returns = scenario_walk()
    print(f"the scenario's walk from plan_one: {count} stays in {files} files, {returns} returns")
    print("  " + " -> ".join(Path(s).stem for s in stays))


if __name__ == "__main__":
    main()
