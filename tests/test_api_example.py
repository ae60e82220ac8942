"""The Python API: the example of docs/plan-file.md runs as written, and the packages' public names (`models.lazy`)."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import models
import planner
from planner.plan.reader import read_plan
import viz
from tests.viz.test_recording import read_chunks, timeline_values
from viz import entities as E

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = (models, planner, viz)


def readme_example():
    """The one ```python block of the "Python API" section of docs/plan-file.md."""
    section = re.search(r"^## Python API\n(.*?)(?:^## |\Z)", (ROOT / "docs" / "plan-file.md").read_text(),
                        re.S | re.M).group(1)
    blocks = re.findall(r"^```python\n(.*?)^```$", section, re.S | re.M)
    assert len(blocks) == 1
    return blocks[0]


@pytest.mark.slow
def test_readme_example_writes_a_verified_plan_its_recording_and_figure(tmp_path, monkeypatch, capsys):
    (tmp_path / "scenarios").mkdir()
    shutil.copy2(ROOT / "scenarios" / "zigzag_30.toml", tmp_path / "scenarios")
    monkeypatch.chdir(tmp_path)
    exec(compile(readme_example(), "docs/plan-file.md (Python API)", "exec"), {"__name__": "readme_example"})
    plan = read_plan(tmp_path / "out" / "zigzag_30.plan.json")
    golden = json.loads((ROOT / "tests" / "golden_costs.json").read_text())
    assert plan.cost == pytest.approx(golden["scenarios"]["zigzag_30"]["cost"], rel=golden["rtol"])
    printed = capsys.readouterr().out
    assert printed.startswith(f"{plan.status} {plan.cost}") and "zigzag_30" in printed
    chunks = read_chunks(tmp_path / "out" / "zigzag_30.rrd")
    assert timeline_values(chunks, E.KNOT_TIMELINE) == list(range(len(plan.knots)))
    assert (tmp_path / "out" / "zigzag_30.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.__name__)
def test_every_public_name_resolves_and_is_listed(package):
    assert package.__all__, package
    for name in package.__all__:
        value = getattr(package, name)
        assert getattr(value, "__name__", name) == name or not callable(value), name
        assert name in dir(package)
    with pytest.raises(AttributeError, match="no_such_name"):
        package.no_such_name


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.__name__)
def test_no_public_name_is_also_a_submodule(package):
    # `import planner.nlp.solve` would replace a function planner.nlp.solve by the module
    submodules = {path.stem for path in Path(package.__file__).parent.iterdir()
                  if path.suffix == ".py" or (path / "__init__.py").is_file()}
    assert set(package.__all__) & submodules == set()


def test_importing_the_packages_loads_no_heavy_dependency():
    code = ("import sys, models, planner, viz\n"
            "print(sorted(m for m in ('numpy', 'casadi', 'rerun', 'matplotlib', 'scipy', 'dask', 'distributed', "
            "'pyarrow', 'mujoco') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
