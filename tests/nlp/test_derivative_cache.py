"""The on-disk cache of the bodies' derivative functions (`planner.nlp.derivative_cache`): same plan with or without
it."""

import json

import numpy as np
import pytest

from planner.nlp import derivative_cache
import planner.nlp.assembly as assembly
from planner.nlp.solve import parameters

from tests.planning import guess_transcription


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache directory, and no derivatives in memory (restored afterwards)."""
    monkeypatch.setenv(derivative_cache.ENVIRONMENT, str(tmp_path))
    monkeypatch.setattr(assembly, "_DERIVATIVES", {})
    return tmp_path


def _evaluate(name="zigzag_30"):
    """Every NLP output, as numbers, of a fresh transcription of ``name`` at its guess."""
    scenario, transcription, x = guess_transcription(name)
    p = parameters(scenario, transcription)
    nlp, grad_f, jac_g, hess_lag = transcription.nlp_functions
    lam = np.linspace(-1.0, 1.0, len(transcription.lbg))
    outputs = [*nlp(x, p), *grad_f(x, p), *jac_g(x, p), hess_lag(x, p, 1.0, lam)]
    return [np.array(o.full()) for o in outputs]


def _entries(directory):
    return sorted((directory / "derivatives").glob("*.json"))


def test_derivatives_read_back_are_the_built_ones(cache):
    built = _evaluate()
    files = _entries(cache)
    assert files, "the first transcription stores its derivatives"
    assembly._DERIVATIVES.clear()
    read = _evaluate()
    assert _entries(cache) == files
    for a, b in zip(built, read):
        assert np.array_equal(a, b)           # bit for bit: the same instructions


def test_an_unreadable_or_foreign_entry_is_rebuilt(cache):
    built = _evaluate()
    first, second = _entries(cache)[:2]
    first.write_text(first.read_text()[:100])                  # truncated
    document = json.loads(second.read_text())
    document["key"] = "another expression"                      # a file that is not this key's
    second.write_text(json.dumps(document))
    assembly._DERIVATIVES.clear()
    again = _evaluate()
    for a, b in zip(built, again):
        assert np.array_equal(a, b)
    assert json.loads(first.read_text())["key"] != "another expression"   # rewritten whole


@pytest.mark.parametrize("setting", ["", "off"])
def test_the_cache_can_be_turned_off(tmp_path, monkeypatch, setting):
    monkeypatch.setenv(derivative_cache.ENVIRONMENT, setting)
    assert derivative_cache.cache_directory() is None
    assert derivative_cache.entry_path("any") is None
    assert derivative_cache.load("any") is None
    derivative_cache.store("any", {"rows": [1, 2]})             # nowhere to go: a no-op


def test_an_unwritable_directory_only_costs_time(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(derivative_cache.ENVIRONMENT, str(blocker))
    derivative_cache.store("key", {"rows": [1]})
    assert derivative_cache.load("key") is None
