"""TOML input: every unreadable or wrong file ends in one ScenarioError naming file and key."""

import pytest

from planner.base.errors import ScenarioError
from planner.base.tomlio import load_document
from planner.inputs.stance import load_stance

GOOD_STANCE = """
[[contacts]]
point = [0.0, 0.0]
normal = [0.0, 2.0]
mu = 0.5

[[contacts]]
point = [1.0, 0.0]
normal = [0.0, 1.0]
mu = 0.5
pad_radius = 2.5

[box]
p = [-0.1, 0.1]
"""


@pytest.fixture
def write(tmp_path):
    def _write(text, name="stance.toml"):
        path = tmp_path / name
        path.write_bytes(text if isinstance(text, bytes) else text.encode())
        return path
    return _write


@pytest.mark.parametrize("content, message", [
    ("", "is empty"),
    (b"\x89PNG\r\n\x1a\n\x00\x00", "not UTF-8|NUL"),
    ("[[contacts]]\npoint = [0.0, ", "not valid TOML"),
    ("a = \x00", "NUL bytes"),
])
def test_unreadable_files(write, content, message):
    path = write(content)
    with pytest.raises(ScenarioError, match=message) as info:
        load_document(path)
    assert str(path) in str(info.value)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        load_document(tmp_path / "absent.toml")
    with pytest.raises(ScenarioError, match="is a directory"):
        load_document(tmp_path)


def test_good_stance_is_validated(write):
    stance = load_stance(write(GOOD_STANCE))
    assert stance.contacts[0].normal == (0.0, 1.0)
    assert stance.contacts[1].pad_curvature == pytest.approx(0.4)
    assert stance.box.p == (-0.1, 0.1) and stance.box.q == (0.0, 0.0)
    assert stance.wrench.force == (0.0, -1.0)


@pytest.mark.parametrize("old, new, key, allowed", [
    ("mu = 0.5\n\n[[contacts]]", "mu = -0.5\n\n[[contacts]]", "contacts[0].mu", ">= 0"),
    ("mu = 0.5\n\n[[contacts]]", "mu = nan\n\n[[contacts]]", "contacts[0].mu", "finite"),
    ("mu = 0.5\n\n[[contacts]]", 'mu = "low"\n\n[[contacts]]', "contacts[0].mu", "a number"),
    ("normal = [0.0, 2.0]", "normal = [0.0, 0.0]", "contacts[0].normal", "non-zero"),
    ("normal = [0.0, 2.0]", "normal = [0.0]", "contacts[0].normal", "2 numbers"),
    ("pad_radius = 2.5", "pad_raduis = 2.5", "contacts[1].pad_raduis", "did you mean 'pad_radius'"),
    ("pad_radius = 2.5", "pad_radius = -2.5", "contacts[1].pad_radius", ">= 0"),
    ("p = [-0.1, 0.1]", "p = [0.1, -0.1]", "box.p", "lo <= hi"),
    ("point = [0.0, 0.0]\n", "", "contacts[0].point", "is missing"),
    ("[box]", "[boxes]", "boxes", "did you mean 'box'"),
])
def test_bad_stance_names_file_key_and_allowed_values(write, old, new, key, allowed):
    assert old in GOOD_STANCE
    path = write(GOOD_STANCE.replace(old, new, 1))
    with pytest.raises(ScenarioError) as info:
        load_stance(path)
    message = str(info.value)
    assert str(path) in message and f"'{key}'" in message and allowed in message
    assert "\n" not in message


def test_no_contacts_is_an_error(write):
    with pytest.raises(ScenarioError, match="'contacts'.*array of tables"):
        load_stance(write("contacts = []\n"))
