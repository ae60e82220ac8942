"""The README and the reference pages in docs/ stay true: every repository path they name exists, every dotted
name of the code imports, every relative link resolves, and every `climb ...` command line in their code blocks
is one the command line accepts (its parser, without running it; the commands themselves run in their own
tests)."""

import importlib
import re
import shlex
from pathlib import Path

import pytest

from planner.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", ROOT / "scenarios" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TOP = ("models", "planner", "viz", "tests", "bench", "scenarios", "docs")


def _texts():
    return {page.relative_to(ROOT).as_posix(): page.read_text() for page in PAGES}


def _named_paths():
    out = set()
    for name, text in _texts().items():
        prose = "\n".join(line for line in text.splitlines() if not line.startswith("    "))  # not example output
        for path in re.findall(rf"(?<![\w/.])(?:{'|'.join(TOP)})/[\w./*-]*[\w*]", prose):
            out.add((name, path))
    return sorted(out)


def _links():
    out = set()
    for name, text in _texts().items():
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
            if not re.match(r"\w+://", target):
                out.add((name, target))
    return sorted(out)


def _command_lines():
    out = []
    for name, text in _texts().items():
        for block in re.findall(r"^```\n(.*?)^```$", text, re.S | re.M):
            for line in block.splitlines():
                command = line.split("#", 1)[0].strip()
                if command.startswith("climb "):
                    out.append((name, command))
    return out


def test_the_pages_name_paths_links_and_commands():
    assert len(_named_paths()) > 50 and len(_links()) > 10 and len(_command_lines()) > 20


@pytest.mark.parametrize("page, path", _named_paths())
def test_a_named_path_exists(page, path):
    assert any(ROOT.glob(path)) if "*" in path else (ROOT / path).exists(), (page, path)


@pytest.mark.parametrize("page, target", _links())
def test_a_relative_link_resolves(page, target):
    assert ((ROOT / page).parent / target).exists(), (page, target)


@pytest.mark.parametrize("page, command", _command_lines())
def test_a_command_line_is_accepted_by_the_parser(page, command):
    """Optional parts written in brackets are left out, alternatives (a|b) take the first, placeholders in
    capitals stand for a file."""
    command = re.sub(r"\s*\[[^\]]*\]", "", command)
    words = [word.split("|")[0] for word in shlex.split(command)[1:]]
    parser = build_parser()
    try:
        parser.parse_args(words)
    except SystemExit as error:
        pytest.fail(f"{page}: {command!r} is refused by the parser (exit {error.code})")


@pytest.mark.parametrize("page", [p.relative_to(ROOT).as_posix() for p in PAGES])
def test_the_dotted_names_import(page):
    text = (ROOT / page).read_text()
    for name in sorted(set(re.findall(r"`((?:models|planner|viz)(?:\.\w+)+)`", text))):
        module_name, _, attribute = name.rpartition(".")
        try:
            importlib.import_module(name)
        except ModuleNotFoundError:
            assert hasattr(importlib.import_module(module_name), attribute), (page, name)
