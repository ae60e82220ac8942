"""Hostile plan files: a seeded mutation corpus of a real plan's JSON.

Wrong schema, missing fields, tampered numbers (NaN, infinities, strings, null,
wrong lengths), broken files: `climb verify` (and `climb replay`, once it
exists) ends with exit 2 and one line naming the file and the field; never a
traceback.
"""

import base64
import copy
import importlib.util
import json
import math
import random
import re

import numpy as np
import pytest

from planner import cli
from planner.base.errors import PlanFileError
from planner.commands import verify as verify_command
from planner.plan.reader import read_plan
from tests.mutation import is_ancestor, named_in
from tests.planning import solved

SEED = 1234
COUNT = 150

# Fields whose value is free-form or optional: a mutation there may be valid.
FREE = re.compile(r"^(diagnosis|scenario\.(name|description)|solver\.return_status"
                  r"|solver\.attempts\[\d+\]\.(name|return_status))(\.|\[|$)")
OPTIONAL = re.compile(r"(^diagnosis$|^scenario\.gait\.targets$|\.predicted_sliding$)")
NULLABLE = re.compile(r"(\.margins\.\w+|\.kappa_G|\.internal_force|\.pad_curvature|solve_time_s|build_time_s"
                      r"|\.predicted_sliding|^timing\.(intervals|phases)\[\d+\]\.duration|^scenario\.timing\.\w+"
                      r"|^scenario\.gait\.targets|^diagnosis)$")


# The trajectory has thousands of samples: the corpus mutates the first few, like every other field.
TRIMMED = re.compile(r"^(trajectory\.samples|timing\.intervals)\[([3-9]|\d\d+)\]")


@pytest.fixture(autouse=True)
def wired(monkeypatch):
    if verify_command not in cli.COMMANDS:
        monkeypatch.setattr(cli, "COMMANDS", cli.COMMANDS + (verify_command,))


@pytest.fixture(scope="module")
def good():
    return solved("zigzag_30")[1].to_dict()


def _paths(data, prefix=""):
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        path = f"{prefix}[{key}]" if isinstance(key, int) else (f"{prefix}.{key}" if prefix else key)
        yield path, value
        if isinstance(value, (dict, list)):
            yield from _paths(value, path)


def _copy_along(root, path):
    """``(data, parent, key)``: a copy of ``root`` in which only the dicts and lists on ``path`` are new (shallow
    copies), so that ``parent[key]`` (the node at ``path``) can be edited without touching ``root``. The rest
    is shared with ``root``, which is not edited: equal to an edit of ``copy.deepcopy(root)`` at a fraction of
    the cost (a deep copy of the plan, thousands of trajectory samples, takes ~0.05 s; the corpus made 150)."""
    data = node = copy.copy(root)
    parent, key = None, None
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", path):
        key = int(part[1:-1]) if part.startswith("[") else part
        parent, node = node, node[key]
        if isinstance(node, (dict, list)):
            node = parent[key] = copy.copy(node)
    return data, parent, key


def _corpus(good):
    """(name, mutated data, path the message must name or be an ancestor of) triples, seeded; the mutated
    data share every unedited dict and list with ``good`` (`_copy_along`)."""
    rng = random.Random(SEED)
    paths = [(p, v) for p, v in _paths(good) if not FREE.search(p) and not TRIMMED.search(p) and p != "schema"]
    numbers = [(p, v) for p, v in paths if isinstance(v, (int, float)) and not isinstance(v, bool)]
    vectors = [(p, v) for p, v in paths if isinstance(v, list) and len(v) == 2
               and all(isinstance(x, float) for x in v)]
    # a key whose value is null may be absent (the reader's default)
    keys = [(p, v) for p, v in paths if re.search(r"\.\w+$|^\w+$", p) and not OPTIONAL.search(p) and v is not None]
    out = []
    while len(out) < COUNT:
        kind = rng.choice(("nan", "inf", "string", "bool", "null", "long", "short", "delete", "object"))
        if kind in ("long", "short"):
            path, value = rng.choice(vectors)
            new = value + [1.0] if kind == "long" else value[:1]
        elif kind == "delete":
            path, _ = rng.choice(keys)
            data, parent, key = _copy_along(good, path)
            del parent[key]
            out.append((f"delete {path}", data, path))
            continue
        else:
            path, value = rng.choice(numbers)
            if kind == "null" and NULLABLE.search(path):
                continue
            new = {"nan": math.nan, "inf": rng.choice((math.inf, -math.inf)), "string": "1.0", "bool": True,
                   "null": None, "object": {"value": 1.0}}[kind]
        data, parent, key = _copy_along(good, path)
        parent[key] = new
        out.append((f"{kind} at {path}", data, path))
    return out


@pytest.fixture(scope="module")
def corpus(good):
    return _corpus(good)


def test_copy_along_edits_like_a_deep_copy_and_leaves_the_original(good):
    before = json.dumps(good)
    for path, delete in (("phases[1].knots[2].com", False), ("trajectory.samples.t", True), ("status", False)):
        data, parent, key = _copy_along(good, path)
        deep = node = copy.deepcopy(good)                            # the reference: walk a deep copy by hand
        *parents, last = [int(p[1:-1]) if p.startswith("[") else p for p in re.findall(r"[^.\[\]]+|\[\d+\]", path)]
        for part in parents:
            node = node[part]
        assert key == last and parent[key] == node[last]
        if delete:
            del parent[key], node[last]
        else:
            parent[key] = node[last] = "edited"
        assert data == deep and data != good
        assert json.dumps(good) == before                            # the original is untouched


def test_corpus_rejects_every_mutant_with_exit_2_naming_the_field(corpus, tmp_path, capsys):
    path = tmp_path / "mutant.json"
    failures = []
    for name, data, mutated in corpus:
        path.write_text(json.dumps(data, allow_nan=True))
        code = cli.main(["verify", str(path)])
        captured = capsys.readouterr()
        line = captured.err.strip()
        named = named_in(line, "field")
        ok = (code == 2 and captured.out == "" and "\n" not in line and "Traceback" not in line
              and line.startswith(f"climb: {path}: field '") and named is not None
              and (is_ancestor(named, mutated) or is_ancestor(mutated, named)))
        if not ok:
            failures.append(f"{name}: exit {code}: {line or captured.out[:200]}")
    assert not failures, "\n".join(failures[:20])


def test_corpus_covers_every_kind(corpus):
    names = " ".join(name for name, _, _ in corpus)
    for kind in ("nan", "inf", "string", "bool", "null", "long", "short", "delete", "object"):
        assert f"{kind} " in names


@pytest.mark.parametrize("content, message", [
    (None, "no such file"),
    ("", "is empty"),
    ("{\"schema\": \"climb.plan/1\", \"status\": ", "is not valid JSON .*a truncated file"),
    (b"\x89PNG\r\n\x1a\n\x00\xff\xfe", "is not UTF-8"),
    ("[1, 2, 3]", "field '<top level>': a plan file must be a JSON object"),
    ("{\"status\": \"optimal\"}", "field 'schema': must be one of 'climb.plan/1', 'climb.plan/2', 'climb.plan/3', "
                                  "'climb.plan/4'"),
    ("{\"schema\": \"climb.plan/0\"}", "field 'schema': must be one of 'climb.plan/1', 'climb.plan/2', 'climb.plan/3', "
                                       "'climb.plan/4' .*got \"climb.plan/0\""),
    ("{\"schema\": \"climb.plan/1\"}", "field 'scenario': is missing"),
    ("[" * 100000, r"(is not a plan file \(JSON nested too deeply\)|is not valid JSON)"),
])
def test_broken_files(tmp_path, capsys, content, message):
    path = tmp_path / "plan.json"
    if content is not None:
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
    assert cli.main(["verify", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert re.match(f"climb: {re.escape(str(path))}: {message}", err), err
    assert "\n" not in err


def test_directory(tmp_path, capsys):
    assert cli.main(["verify", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == f"climb: {tmp_path}: is a directory, expected a plan file (.json)"


def _column(data, name, rows):
    """Samples column ``name`` of ``data`` with its first samples replaced by ``rows``, encoded as the file holds it."""
    samples = data["trajectory"]["samples"]
    column = np.frombuffer(base64.b64decode(samples[name]), dtype="<f8").reshape(samples["count"], -1).copy()
    column[:len(rows)] = np.array(rows, dtype=float).reshape(len(rows), -1)
    return base64.b64encode(column.astype("<f8").tobytes()).decode("ascii")


@pytest.mark.parametrize("edit, field, message", [
    (lambda d: d.update(schema="climb.plan/5"), "schema",
     "must be one of 'climb.plan/1', 'climb.plan/2', 'climb.plan/3', 'climb.plan/4'"),
    (lambda d: d["trajectory"]["samples"].update(t="0.0, 0.1"), "trajectory.samples.t", "must be base64 text"),
    (lambda d: d["trajectory"]["samples"].update(count=d["trajectory"]["samples"]["count"] + 1),
     "trajectory.samples.t", r"must hold \d+ float64 values \(shape \(\d+,\)\), got \d+"),
    (lambda d: d["trajectory"]["samples"].update(t=_column(d, "t", [0.0, math.nan])), "trajectory.samples.t",
     "must hold finite numbers, got nan at value 1"),
    (lambda d: d["trajectory"]["samples"].update(phase=_column(d, "phase", [0.0, 9.0])), "trajectory.samples",
     r"sample 1: phase must be an integer in \[0, 4\], got 9"),
    (lambda d: d["trajectory"]["samples"].update(loaded=_column(d, "loaded", [[1.0, 1.0, 0.5]])),
     "trajectory.samples", r"sample 0: loaded must be 0 or 1 per leg, got \[1.0, 1.0, 0.5\]"),
    (lambda d: d["trajectory"]["samples"].update(encoding="utf-8"), "trajectory.samples.encoding",
     "must be one of 'base64, little-endian float64, row-major'"),
    (lambda d: d["phases"][1]["knots"][2].update(com=[1.0, "x"]), "phases[1].knots[2].com",
     r"must be a list of 2 finite numbers, got \[1.0, \"x\"\]"),
    (lambda d: d["phases"][0]["knots"][0].pop("base"), "phases[0].knots[0].base", "is missing"),
    (lambda d: d["phases"][0]["knots"][0]["pads"].pop(), "phases[0].knots[0].pads", "must have 3 items, got 2"),
    (lambda d: d["phases"][2]["knots"][0]["lambdas"].append(0.5), "phases[2].knots[0].lambdas",
     "must have 3 items, got 4"),
    (lambda d: d["phases"][1].update(kind="hop"), "phases[1].kind", "must be one of 'stance', 'swing'"),
    (lambda d: d["phases"][1].update(swing_leg=7), "phases[1].swing_leg", r"must be an integer in \[0, 2\]"),
    (lambda d: d["footholds"][3].update(segment=99), "footholds[3].segment", r"must be an integer in \[0, 7\]"),
    (lambda d: d["footholds"].pop(), "footholds", "must have 5 items, got 4"),
    (lambda d: d["scenario"]["robot"].update(reach=[1.8, 0.3]), "scenario.robot.reach", r"must be \[lo, hi\]"),
    (lambda d: d["scenario"]["robot"].update(base_mass=-1.0), "scenario.robot.base_mass", "must be > 0 kg"),
    (lambda d: d["scenario"]["terrain"]["mu"].pop(), "scenario.terrain.mu", "needs one value per segment"),
    (lambda d: d["scenario"]["start"][0].update(s=99.0), "scenario.start.footholds[0].s", "must lie on segment"),
    (lambda d: d.update(status="great"), "status", "must be one of 'optimal', 'feasible', 'failed'"),
    (lambda d: d["phases"][0]["knots"][0]["margins"].pop("robust_equilibrium"),
     "phases[0].knots[0].margins.robust_equilibrium", "is missing"),
    (lambda d: d["phases"][0]["knots"][0]["margins"].pop("base_clearance"),
     "phases[0].knots[0].margins.base_clearance", "is missing"),
])
def test_named_tampering(good, tmp_path, capsys, edit, field, message):
    data = copy.deepcopy(good)
    edit(data)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert re.match(f"climb: {re.escape(str(path))}: field '{re.escape(field)}': {message}", err), err
    with pytest.raises(PlanFileError):
        read_plan(path)


def test_json_nan_literal_is_rejected(good, tmp_path, capsys):
    text = json.dumps(good).replace(str(good["phases"][0]["knots"][1]["com"][0]), "NaN", 1)
    path = tmp_path / "plan.json"
    path.write_text(text)
    assert cli.main(["verify", str(path)]) == 2
    assert "field 'phases[0].knots[1].com': must be a list of 2 finite numbers, got [NaN" in capsys.readouterr().err


@pytest.mark.skipif(importlib.util.find_spec("planner.commands.replay") is None,
                    reason="planner/commands/replay.py is not written yet")
@pytest.mark.parametrize("content, message", [
    ("", "is empty"),
    ("{\"schema\": \"climb.plan/5\"}", "schema"),
    ("{\"schema\": \"climb.plan/1\"}", "is missing"),
])
def test_replay_says_what_is_wrong(tmp_path, capsys, monkeypatch, content, message):
    from planner.commands import replay
    if replay not in cli.COMMANDS:
        monkeypatch.setattr(cli, "COMMANDS", cli.COMMANDS + (replay,))
    path = tmp_path / "plan.json"
    path.write_text(content)
    assert cli.main(["replay", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"climb: {path}") and message in err and "\n" not in err
