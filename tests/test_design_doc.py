"""docs/DESIGN.md names only files and code that exist: every repository path and every dotted name."""

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TEXT = (ROOT / "docs" / "DESIGN.md").read_text()
TOP = ("models", "planner", "viz", "tests", "bench", "scenarios", "docs")
PATHS = sorted(set(re.findall(rf"\b(?:{'|'.join(TOP)})/[\w./-]*", TEXT)))
DOTTED = sorted(set(re.findall(r"`((?:models|planner|viz)(?:\.\w+)+)`", TEXT)))


def test_the_document_names_paths_and_code():
    assert len(PATHS) > 30 and len(DOTTED) > 20


@pytest.mark.parametrize("path", PATHS)
def test_named_path_exists(path):
    assert (ROOT / path.rstrip(".")).exists(), path


@pytest.mark.parametrize("name", DOTTED)
def test_named_code_exists(name):
    module_name, _, attribute = name.rpartition(".")
    try:   # a module (planner.nlp.solve) or a name in one (planner.nlp.solve.check_normals)
        importlib.import_module(name)
    except ModuleNotFoundError:
        assert hasattr(importlib.import_module(module_name), attribute), name
