"""Hostile scenario files: a seeded mutation corpus of the shipped scenarios, and Ipopt failures.

Every broken file must end `climb plan` with exit 2 and one short line naming
the file, the key and what is allowed; no traceback; no plan file written. The
bulk runs in-process (`planner.cli.main` with capsys); a handful run
``python -m planner.cli plan`` in a subprocess to prove the real entry point
behaves the same. Ipopt failures (iteration limit, the shipped infeasible
scenario, other failed statuses) end with exit 3 and the diagnosis.
"""

import copy
import dataclasses
import difflib
import math
import random
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from planner import cli
from planner.base.errors import ScenarioError
from planner.golden import scenario_paths

from tests.mutation import is_ancestor, named_in

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = scenario_paths()
SEED = 20240613
PER_SCENARIO = 40          # random mutations per shipped scenario (plus the fixed ones below)

# --- a minimal TOML writer (the shipped files only use tables, arrays, inline tables and scalars) ---------


def _scalar(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_scalar(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def _key(key):
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else _scalar(key)


def dump_toml(data):
    lines = [f"{_key(k)} = {_scalar(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for name, table in data.items():
        if isinstance(table, dict):
            lines.append(f"\n[{_key(name)}]")
            lines += [f"{_key(k)} = {_scalar(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def test_writer_round_trips_every_shipped_scenario():
    for path in SHIPPED:
        data = tomllib.loads(path.read_text())
        assert tomllib.loads(dump_toml(data)) == data


# --- the mutation corpus ----------------------------------------------------------------------------------

REQUIRED = {  # keys without a default: removing one must say "is missing"
    "terrain", "robot", "start", "gait", "stability", "knots",
    "robot.base_mass", "robot.pad_mass", "robot.pad_radius", "robot.reach", "robot.base_clearance",
    "robot.pad_clearance", "start.footholds", "gait.swings", "stability.sliding_tolerance",
    "knots.stance", "knots.swing", "terrain.mu", "start.footholds.segment", "start.footholds.s",
}
NON_NEGATIVE = {  # numbers whose negative is never allowed
    "robot.base_mass", "robot.pad_mass", "robot.pad_radius", "robot.base_clearance", "robot.pad_clearance",
    "robot.foothold_margin", "robot.base_inertia", "stability.sliding_tolerance", "stability.lambda_margin",
    "stability.kappa_margin", "stability.strong_margin", "gravity", "cost.robustness", "cost.sliding", "cost.smoothness", "solver.tol", "terrain.mu",
    "robot.reach", "knots.stance", "knots.swing", "gait.swings", "solver.max_iter", "terrain.repeat",
}
FREE_STRINGS = {"name", "description"}


def _leaves(data, prefix=""):
    """(path, parent, key) for every value, tables and lists included; path as the error message writes it."""
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        path = (f"{prefix}[{key}]" if isinstance(key, int) else f"{prefix}.{key}" if prefix else key)
        yield path, data, key
        if isinstance(value, (dict, list)):
            yield from _leaves(value, path)


def _base(path):
    """The dotted key without list indices: 'start.footholds[1].s' -> 'start.footholds.s'."""
    return re.sub(r"\[\d+\]", "", path)


def _top_number(path):
    """'robot.reach[0]' -> 'robot.reach'; a path that is a scalar number key or an element of one."""
    return re.sub(r"\[\d+\]$", "", path)


@dataclasses.dataclass
class Mutation:
    name: str
    text: str | bytes          # the mutated file content
    key: str | None            # the key the message must name (or an ancestor of it), None: file-level
    allowed: str               # regex the message must contain (what is allowed)


def _valid_keys(table):
    return [k for k in table if isinstance(k, str)]


def _typo(key, rng):
    """A near miss of ``key``: one adjacent swap, deletion or doubled letter (never the key itself)."""
    for _ in range(20):
        i = rng.randrange(len(key))
        kind = rng.choice(("swap", "drop", "double"))
        if kind == "swap" and i + 1 < len(key):
            typo = key[:i] + key[i + 1] + key[i] + key[i + 2:]
        elif kind == "drop" and len(key) > 3:
            typo = key[:i] + key[i + 1:]
        else:
            typo = key[:i] + key[i] + key[i:]
        if typo != key:
            return typo
    return key + "x"


def mutations(path, rng):
    """A seeded list of broken variants of the scenario file at ``path``."""
    data = tomllib.loads(path.read_text())
    leaves = [leaf for leaf in _leaves(data)]
    out = []

    def variant(name, mutate, key, allowed):
        copy_ = copy.deepcopy(data)
        mutate(copy_)
        out.append(Mutation(name, dump_toml(copy_), key, allowed))

    def locate(root, leaf_path):
        node, parent, last = root, None, None
        for part in re.findall(r"[^.\[\]]+|\[\d+\]", leaf_path):
            key = int(part[1:-1]) if part.startswith("[") else part
            parent, last, node = node, key, node[key]
        return parent, last

    numbers = [(p, parent, k) for p, parent, k in leaves
               if isinstance(parent[k], (int, float)) and not isinstance(parent[k], bool)]
    for _ in range(PER_SCENARIO):
        kind = rng.choice(("string", "bool", "nan", "inf", "table", "negative", "unknown", "missing", "list"))
        if kind in ("string", "bool", "nan", "inf", "table", "list"):
            target, _, _ = rng.choice(numbers)
            value = {"string": "lots", "bool": True, "nan": math.nan, "inf": rng.choice((math.inf, -math.inf)),
                     "table": {"value": 1.0}, "list": [[1.0]]}[kind]
            allowed = (r"finite|must be an integer|list of integers" if kind in ("nan", "inf")
                       else r"must be|must have|needs|must lie|length")

            def mutate(d, target=target, value=value):
                parent, key = locate(d, target)
                parent[key] = value
            variant(f"{kind} at {target}", mutate, target, allowed)
        elif kind == "negative":
            candidates = [(p, parent, k) for p, parent, k in numbers if _top_number(_base(p)) in NON_NEGATIVE
                          or re.fullmatch(r"terrain\.segments\[\d+\]\[0\]", p)]
            target, parent, key = rng.choice(candidates)
            value = -abs(parent[key]) - 1.0

            def mutate(d, target=target, value=value):
                parent, key = locate(d, target)
                parent[key] = value
            variant(f"negative at {target}", mutate, target, r">= 0|> 0|>= 1|>= 2|lo <= hi|<= hi|must be")
        elif kind == "unknown":
            tables = [("", data)] + [(p, parent[k]) for p, parent, k in leaves if isinstance(parent[k], dict)]
            prefix, table = rng.choice(tables)
            keys = _valid_keys(table)
            original = rng.choice(keys)
            typo = _typo(original, rng)
            if typo in keys:
                continue
            known = _known_keys(prefix) or keys
            suggestion = difflib.get_close_matches(typo, sorted(known), n=1)
            target = f"{prefix}.{typo}" if prefix else typo

            def mutate(d, prefix=prefix, original=original, typo=typo):
                table = locate(d, prefix)[0][locate(d, prefix)[1]] if prefix else d
                table[typo] = table.pop(original)
            allowed = (f"did you mean '{suggestion[0]}'" if suggestion else "allowed keys")
            # renaming a required key away may report the missing original first
            variant(f"unknown key {target}", mutate, None, f"{re.escape(allowed)}|is missing")
            out[-1].key = (target, f"{prefix}.{original}" if prefix else original)
        elif kind == "missing":
            candidates = [(p, parent, k) for p, parent, k in leaves if _base(p) in REQUIRED and isinstance(k, str)]
            target, _, _ = rng.choice(candidates)

            def mutate(d, target=target):
                parent, key = locate(d, target)
                del parent[key]
            variant(f"missing {target}", mutate, target, r"is missing; expected|give exactly one of")
            if target == "terrain.mu":
                out[-1].allowed = "is missing; expected"
    return out


_KNOWN = {
    "": ["name", "description", "gravity", "terrain", "robot", "start", "gait", "disturbance", "stability",
         "knots", "cost", "solver", "goal", "timing"],
    "terrain": ["vertices", "segments", "profile", "tolerance", "start", "repeat", "mu"],
    "goal": ["x", "swing_cost", "max_swings", "evaluations"],
    "robot": ["legs", "base_mass", "pad_mass", "pad_radius", "reach", "base_clearance", "pad_clearance",
              "foothold_margin", "base_inertia"],
    "start": ["footholds"], "gait": ["swings", "order", "targets"], "disturbance": ["p", "q", "external_p", "external_q"],
    "stability": ["sliding_tolerance", "lambda_margin", "kappa_margin", "equilibrium", "strong_margin"],
    "knots": ["stance", "swing"],
    "cost": ["robustness", "sliding", "smoothness"], "solver": ["max_iter", "tol", "mu_strategy", "attempts"],
}


def _known_keys(prefix):
    return _KNOWN.get(prefix)


def fixed_mutations(path):
    """The file-level and semantic breakages every scenario gets, whatever the seed."""
    text = path.read_text()
    data = tomllib.loads(text)
    out = [
        Mutation("empty", "", None, "is empty"),
        Mutation("whitespace", "  \n\n", None, "is empty"),
        Mutation("truncated", text[: len(text) // 2].rstrip() + "\n[robot\n", None, "not valid TOML"),
        Mutation("binary", b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe" + bytes(range(256)), None, "not UTF-8|NUL"),
        Mutation("nul", text.replace("\n", "\n\x00", 1), None, "NUL"),
    ]
    footholds = data["start"]["footholds"]
    off = copy.deepcopy(data)
    off["start"]["footholds"][1]["s"] = 25.0
    out.append(Mutation("foothold beyond its segment", dump_toml(off), "start.footholds[1].s", r"must lie on segment"))
    before = copy.deepcopy(data)
    before["start"]["footholds"][0]["s"] = -0.1
    out.append(Mutation("foothold before its segment", dump_toml(before), "start.footholds[0].s", r"must lie on segment"))
    nowhere = copy.deepcopy(data)
    nowhere["start"]["footholds"][2]["segment"] = 99
    out.append(Mutation("foothold on no segment", dump_toml(nowhere), "start.footholds[2].segment",
                        r"must be a segment index in \[0, \d+\]"))
    short = copy.deepcopy(data)
    short["start"]["footholds"] = footholds[:2]
    out.append(Mutation("two start footholds", dump_toml(short), "start.footholds", r"needs one foothold per leg \(3\)"))
    medium = copy.deepcopy(data)
    medium["stability"]["equilibrium"] = "medium"
    out.append(Mutation("unknown equilibrium", dump_toml(medium), "stability.equilibrium",
                        r"must be one of 'strong', 'weak', got 'medium'"))
    return out


def _corpus():
    rng = random.Random(SEED)
    cases = []
    for path in SHIPPED:
        for m in fixed_mutations(path) + mutations(path, rng):
            cases.append(pytest.param(path, m, id=f"{path.stem}: {m.name}"))
    return cases


CORPUS = _corpus()


def _write(tmp_path, mutation):
    path = tmp_path / "mutant.toml"
    shutil.copytree(Path(__file__).resolve().parents[2] / "scenarios" / "profiles", tmp_path / "profiles",
                    dirs_exist_ok=True)     # a scenario's terrain profile, found beside it
    if isinstance(mutation.text, bytes):
        path.write_bytes(mutation.text)
    else:
        path.write_text(mutation.text)
    return path


def check_message(message, path, mutation):
    """One line, naming the file, the key (the mutated one or an ancestor) and what is allowed."""
    assert "Traceback" not in message
    line = message.strip()
    assert "\n" not in line, line
    assert line.startswith(f"climb: {path}: "), line
    assert len(line) < 400, line
    assert re.search(mutation.allowed, line), line
    if mutation.key is not None:
        keys = mutation.key if isinstance(mutation.key, tuple) else (mutation.key,)
        named = named_in(line, "key")
        assert named is not None, line
        assert any(is_ancestor(named, key) for key in keys), f"{line} (expected key {keys})"


def test_corpus_is_large_and_covers_every_kind():
    names = " ".join(case.values[1].name for case in CORPUS)
    assert len(CORPUS) >= 6 * PER_SCENARIO
    for kind in ("string", "bool", "nan", "inf", "negative", "unknown key", "missing", "empty", "truncated",
                 "binary", "foothold beyond"):
        assert kind in names, kind


@pytest.mark.parametrize("scenario, mutation", CORPUS)
def test_mutant_scenario_ends_with_exit_2_and_a_keyed_message(tmp_path, capsys, scenario, mutation):
    path = _write(tmp_path, mutation)
    output = tmp_path / "out" / "plan.json"
    code = cli.main(["plan", str(path), "-o", str(output)])
    captured = capsys.readouterr()
    assert code == 2, captured.err
    check_message(captured.err, path, mutation)
    assert captured.out == ""
    assert not output.exists() and not output.parent.exists()


@pytest.mark.parametrize("scenario, mutation", [c for c in CORPUS if c.values[1].key is not None][:60])
def test_mutant_scenario_fails_in_load_scenario_with_the_same_key(tmp_path, scenario, mutation):
    path = _write(tmp_path, mutation)
    with pytest.raises(ScenarioError) as info:
        from planner.inputs.scenario import load_scenario
        load_scenario(path)
    check_message(f"climb: {info.value}", path, mutation)


def test_directory_and_missing_file(tmp_path, capsys):
    for target, message in ((tmp_path, "is a directory"), (tmp_path / "absent.toml", "no such file")):
        code = cli.main(["plan", str(target), "-o", str(tmp_path / "plan.json")])
        err = capsys.readouterr().err
        assert code == 2 and err.strip() == f"climb: {target}: {message}, expected a .toml file"
        assert not (tmp_path / "plan.json").exists()


MISSPELT = [   # (valid key, its misspelling, the dotted key reported): every table of a scenario file
    pytest.param("pad_clearance", "pad_clarance", "robot.pad_clarance", id="robot, close"),
    pytest.param("reach", "reech", "robot.reech", id="robot, far"),
    pytest.param("foothold_margin", "foothold_margn", "robot.foothold_margn", id="robot, optional"),
    pytest.param("sliding_tolerance", "sliding_tolerence", "stability.sliding_tolerence", id="stability"),
    pytest.param("swings", "swngs", "gait.swngs", id="gait"),
    pytest.param("stance", "stanse", "knots.stanse", id="knots"),
    pytest.param("footholds", "foothols", "start.foothols", id="start"),
    # the terrain needs exactly one of two keys: a typo of one used to read as both missing
    pytest.param("segments", "segmens", "terrain.segmens", id="terrain, one of two"),
]


@pytest.mark.parametrize("valid, typo, reported", MISSPELT)
def test_misspelt_keys_are_named_first_with_the_nearest_valid_key(tmp_path, capsys, valid, typo, reported):
    text = (ROOT / "scenarios" / "zigzag_30.toml").read_text()
    assert len(re.findall(rf"^{valid} = ", text, flags=re.M)) == 1
    path = tmp_path / "typo.toml"
    path.write_text(re.sub(rf"^{valid} = ", f"{typo} = ", text, flags=re.M))
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"climb: {path}: key '{reported}': is not a known key; did you mean '{valid}'?")


def test_a_misspelt_table_is_named_before_anything_else(tmp_path, capsys):
    text = (ROOT / "scenarios" / "zigzag_30.toml").read_text()
    path = tmp_path / "terain.toml"
    # also a bad value further down: the unknown table name comes first
    path.write_text(text.replace("[terrain]", "[terain]").replace("base_mass = 10.0", "base_mass = -1"))
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"climb: {path}: key 'terain': is not a known key; did you mean 'terrain'?")


def test_an_unknown_key_without_a_near_one_lists_the_allowed_keys(tmp_path, capsys):
    path = tmp_path / "extra.toml"
    path.write_text((ROOT / "scenarios" / "zigzag_30.toml").read_text().replace("[knots]", "[knots]\nzzz = 1"))
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"climb: {path}: key 'knots.zzz': is not a known key; allowed keys: stance, swing")


def test_missing_key_says_what_is_expected(tmp_path, capsys):
    text = re.sub(r"^base_mass = .*\n", "", (ROOT / "scenarios" / "zigzag_30.toml").read_text(), flags=re.M)
    path = tmp_path / "missing.toml"
    path.write_text(text)
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"climb: {path}: key 'robot.base_mass': is missing; expected a number > 0")


# --- impossible start stances ---------------------------------------------------------------------------

def _zigzag_with(tmp_path, footholds):
    text = (ROOT / "scenarios" / "zigzag_30.toml").read_text()
    text = re.sub(r"^footholds = .*$", f"footholds = {footholds}", text, flags=re.M)
    path = tmp_path / "stance.toml"
    path.write_text(text)
    return path


IMPOSSIBLE_STARTS = [
    # all three pads on +30 deg segments: parallel tilted normals cannot hold the weight (Prop. 5.1)
    pytest.param("[{ segment = 0, s = 0.3 }, { segment = 2, s = 0.5 }, { segment = 4, s = 0.5 }]", id="normals"),
    # pads 4 m apart: no base position within reach[1] = 1.8 m of all three
    pytest.param("[{ segment = 0, s = 0.5 }, { segment = 1, s = 0.5 }, { segment = 5, s = 0.5 }]", id="reach"),
]


@pytest.mark.parametrize("footholds", IMPOSSIBLE_STARTS)
def test_impossible_start_stance_is_refused(tmp_path, capsys, footholds):
    """Never a traceback, never a plan file."""
    path = _zigzag_with(tmp_path, footholds)
    output = tmp_path / "plan.json"
    code = cli.main(["plan", str(path), "-o", str(output)])
    err = capsys.readouterr().err
    assert code in (2, 3), err
    assert "Traceback" not in err and err.startswith("climb: ")
    assert not output.exists()


@pytest.mark.parametrize("footholds", IMPOSSIBLE_STARTS)
def test_impossible_start_stance_is_a_scenario_error(tmp_path, capsys, footholds):
    path = _zigzag_with(tmp_path, footholds)
    code = cli.main(["plan", str(path), "-o", str(tmp_path / "plan.json")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert named_in(err, "key") == "start.footholds", err


# --- the real entry point, in subprocesses (a handful) ---------------------------------------------------

def _climb(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "planner.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=120)


@pytest.mark.parametrize("index", [0, 3, 7, 12, 25])
def test_mutants_through_the_real_entry_point(tmp_path, index):
    scenario, mutation = CORPUS[index].values
    path = _write(tmp_path, mutation)
    output = tmp_path / "plan.json"
    result = _climb("plan", path, "-o", output)
    assert result.returncode == 2, result.stderr
    check_message(result.stderr, path, mutation)
    assert result.stdout == "" and not output.exists()


# --- Ipopt failures: exit 3 with the diagnosis -----------------------------------------------------------

def test_iteration_limit_is_exit_3_with_the_diagnosis(tmp_path, capsys):
    text = (ROOT / "scenarios" / "zigzag_30.toml").read_text() + "\n[solver]\nmax_iter = 1\n"
    path = tmp_path / "one_iteration.toml"
    path.write_text(text)
    output = tmp_path / "plan.json"
    output.write_text("previous good plan\n")
    code = cli.main(["plan", str(path), "-o", str(output)])
    err = capsys.readouterr().err
    assert code == 3, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("climb: ") and "Traceback" not in err
    assert "Maximum_Iterations_Exceeded" in last and "after 1 iterations" in last
    assert re.search(r"at phase \d+ \((stance|swing)\), knot \d+", last), last
    assert output.read_text() == "previous good plan\n"


def test_shipped_infeasible_scenario_is_exit_3_naming_the_family(tmp_path):
    output = tmp_path / "plan.json"
    result = _climb("plan", ROOT / "scenarios" / "icy_infeasible.toml", "-o", output)
    assert result.returncode == 3, result.stderr
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("climb: no plan: Ipopt stopped with ") and "touchdown_equilibrium" in last, last
    assert "Traceback" not in result.stderr and not output.exists()


@pytest.mark.parametrize("status", ["Restoration_Failed", "Invalid_Number_Detected", "Error_In_Step_Computation"])
def test_other_ipopt_failures_are_exit_3_with_the_diagnosis(tmp_path, capsys, monkeypatch, status):
    """Statuses that are hard to provoke on purpose: a real failed solve with its status replaced."""
    from planner.strategy import attempts as strategy
    from planner.inputs.scenario import load_scenario
    from planner.nlp.solve import solve

    real = solve(dataclasses.replace(load_scenario(ROOT / "scenarios" / "zigzag_30.toml"),
                                     solver=dataclasses.replace(load_scenario(
                                         ROOT / "scenarios" / "zigzag_30.toml").solver, max_iter=1)))
    failed = dataclasses.replace(real, return_status=status, success=False)
    monkeypatch.setattr(strategy, "solve", lambda scenario, listener=None, **options: failed)   # every attempt
    output = tmp_path / "plan.json"
    code = cli.main(["plan", str(ROOT / "scenarios" / "zigzag_30.toml"), "-o", str(output)])
    err = capsys.readouterr().err
    assert code == 3 and status in err and "Traceback" not in err
    assert not output.exists()
