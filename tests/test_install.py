"""climb as a user gets it from `pip install .`: a wheel built from a copy of the source tree, installed
non-editably into a fresh venv, run from a directory outside the source tree.

To stay fast and offline, the wheel is built with this environment's setuptools (--no-build-isolation) and
the fresh venv finds the dependencies (casadi, rerun-sdk, ...) through a .pth line naming this environment's
site-packages. That line is added only after the install, so pip never sees the editable climb there, and
a .pth line adds a plain directory: the editable install's own .pth finder in it is not run. The test
checks that the imported packages are the installed ones.
"""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
from pathlib import Path

import pytest

from planner.plan.document import SCHEMA

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("models", "planner", "viz")
SCENARIO = ROOT / "scenarios" / "zigzag_30.toml"
# A data file the build must carry into the wheel: the package-data rule for planner/plan/schemas/*.json.
PROBE = Path("planner") / "plan" / "schemas" / "install_probe.json"

pytestmark = pytest.mark.slow


def _data_files(root):
    """Every non-Python file of the source packages, relative to ``root`` (what setuptools must add)."""
    return sorted(path.relative_to(root) for package in PACKAGES for path in (root / package).rglob("*")
                  if path.is_file() and path.suffix not in (".py", ".pyc") and "__pycache__" not in path.parts)


def _copy_source(dest):
    """The files a build reads, without the checkout's build leftovers (egg-info, caches)."""
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, dest / name)
    for package in (*PACKAGES, "scenarios"):
        shutil.copytree(ROOT / package, dest / package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    (dest / PROBE).parent.mkdir(exist_ok=True)
    (dest / PROBE).write_text("{}\n")


def _run(args, cwd, env):
    done = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{args} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done


def _purelib(python):
    return Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               capture_output=True, text=True, check=True).stdout.strip())


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """``(venv directory, its site-packages, environment)`` with climb installed from a wheel."""
    base = tmp_path_factory.mktemp("install")
    source, wheels, env_dir = base / "source", base / "wheels", base / "venv"
    source.mkdir()
    _copy_source(source)
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    env["CLIMB_CACHE_DIR"] = str(base / "cache")     # a new user's empty derivative cache
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check"]
    _run([*pip, "wheel", "--no-deps", "--no-build-isolation", "--wheel-dir", wheels, source], base, env)
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    wheel, = wheels.glob("climb-*.whl")
    _run([*pip, "--python", python, "install", "--no-deps", "--no-index", wheel], base, env)
    site = _purelib(python)
    (site / "climb_test_dependencies.pth").write_text(sysconfig.get_path("purelib") + "\n")
    return env_dir, site, env


def test_the_wheel_installs_every_package_and_data_file(installed):
    _, site, _ = installed
    expected = [*_data_files(ROOT), PROBE]
    assert [path for path in expected if not (site / path).is_file()] == []
    for package in PACKAGES:   # every module and sub-package (planner.commands, planner.nlp.constraints, ...)
        modules = sorted(p.relative_to(ROOT) for p in (ROOT / package).rglob("*.py") if "__pycache__" not in p.parts)
        assert [m for m in modules if not (site / m).is_file()] == []


def test_the_wheel_carries_the_license(installed):
    _, site, _ = installed
    dist_info, = site.glob("climb-*.dist-info")
    metadata = (dist_info / "METADATA").read_text()
    assert "License-Expression: MIT" in metadata
    assert (dist_info / "licenses" / "LICENSE").read_text() == (ROOT / "LICENSE").read_text()


def test_the_wheel_offers_mujoco_only_as_the_sim_extra(installed):
    """`pip install .` installs no MuJoCo; `pip install 'climb[sim]'` adds it (climb simulate's engine)."""
    _, site, _ = installed
    dist_info, = site.glob("climb-*.dist-info")
    requires = [line for line in (dist_info / "METADATA").read_text().splitlines() if line.startswith("Requires-Dist:")]
    mujoco = [line for line in requires if "mujoco" in line]
    assert "Provides-Extra: sim" in (dist_info / "METADATA").read_text()
    assert 'Requires-Dist: mujoco==4.0.1; extra == "sim"' in mujoco
    assert all("extra ==" in line for line in mujoco)


def test_installed_packages_are_imported_not_the_checkout(installed, tmp_path):
    env_dir, site, env = installed
    done = _run([env_dir / "bin" / "python", "-c",
                 "import json, models, planner, planner.commands, viz\n"
                 "print(json.dumps([m.__file__ for m in (models, planner, planner.commands, viz)]))"],
                tmp_path, env)
    for path in map(Path, json.loads(done.stdout)):
        assert path.is_relative_to(site), path


def test_installed_climb_helps_and_reports_its_version(installed, tmp_path):
    env_dir, _, env = installed
    climb = env_dir / "bin" / "climb"
    help_text = _run([climb, "--help"], tmp_path, env).stdout
    for command in ("plan", "replay", "verify", "export", "simulate", "region", "figures"):
        assert command in help_text
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert _run([climb, "--version"], tmp_path, env).stdout == f"climb {version}\n"


def test_installed_climb_plans_and_verifies_the_default_scenario(installed, tmp_path):
    env_dir, _, env = installed
    climb = env_dir / "bin" / "climb"
    _run([climb, "plan", SCENARIO, "-o", "plan.json"], tmp_path, env)
    plan = json.loads((tmp_path / "plan.json").read_text())
    golden = json.loads((ROOT / "tests" / "golden_costs.json").read_text())
    expected = golden["scenarios"]["zigzag_30"]
    assert plan["schema"] == SCHEMA
    assert plan["status"] == expected["status"]
    assert plan["cost"] == pytest.approx(expected["cost"], rel=golden["rtol"])
    _run([climb, "verify", "plan.json"], tmp_path, env)


def test_the_wheel_installs_the_shipped_scenarios_as_data(installed):
    env_dir, _, _ = installed
    shipped = sorted(p.relative_to(ROOT / "scenarios") for pattern in ("*.toml", "profiles/*.csv", "stances/*.toml",
                                                                       "sweeps/*.toml")
                     for p in (ROOT / "scenarios").glob(pattern))
    folder = env_dir / "share" / "climb" / "scenarios"
    assert shipped and [p for p in shipped if not (folder / p).is_file()] == []


def test_installed_climb_lists_copies_and_plans_a_shipped_scenario_by_name(installed, tmp_path):
    """From a plain install, outside the source tree: climb scenarios lists them, copies one out with its terrain
    profile, and climb plan NAME plans a shipped one."""
    env_dir, _, env = installed
    climb = env_dir / "bin" / "climb"
    listed = _run([climb, "scenarios"], tmp_path, env).stdout
    assert all(p.stem in listed for p in (ROOT / "scenarios").glob("*.toml"))
    assert str(env_dir / "share" / "climb" / "scenarios") in listed
    _run([climb, "scenarios", "rocky_climb"], tmp_path, env)
    assert (tmp_path / "rocky_climb.toml").read_text() == (ROOT / "scenarios" / "rocky_climb.toml").read_text()
    assert (tmp_path / "profiles" / "rocky_slope.csv").is_file()
    _run([climb, "plan", "zigzag_30", "-o", "named.json"], tmp_path, env)
    assert json.loads((tmp_path / "named.json").read_text())["scenario"]["name"] == "zigzag_30"
