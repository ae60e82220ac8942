"""`climb figures`: --help lists every figure with a one-line description; an unknown --only name is bad input."""

import pytest

from planner.cli import main
from planner.commands.figures import catalogue


def test_help_lists_every_figure_with_a_plain_description(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["figures", "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    listed = {line.split()[0]: line.split(None, 1)[1] for line in out.split("figures (all of them unless --only):")[1]
              .strip().splitlines()}
    assert list(listed) == list(catalogue()) == [
        "or_rimon_fig1a", "or_rimon_fig1b", "or_rimon_fig2a", "or_rimon_fig2b", "or_rimon_fig3", "or_rimon_fig6",
        "rimon_fig5", "rimon_fig7", "rimon_fig8a", "rimon_fig8b", "rimon_fig9", "rimon_fig10"]
    for name, description in listed.items():
        paper = "Or & Rimon Fig. " if name.startswith("or_rimon_") else "Rimon et al. Fig. "
        assert description.startswith(paper + name.rsplit("fig", 1)[1].rstrip("ab")), (name, description)
    assert "`" not in out and ".py" not in out and "viz." not in out and "planner." not in out


@pytest.mark.parametrize("value, hint", [("fig3", "did you mean or_rimon_fig3?"),
                                         ("fig10", "did you mean rimon_fig10?"), ("nonsense", None)])
def test_an_unknown_name_is_bad_input_naming_it_and_the_allowed_ones(value, hint, tmp_path, capsys):
    out_dir = tmp_path / "figures"
    assert main(["figures", "--only", "or_rimon_fig1a", value, "-o", str(out_dir)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and not out_dir.exists()           # nothing drawn before the check
    message, = captured.err.strip().splitlines()
    assert f"unknown figure {value!r}" in message and "allowed: or_rimon_fig1a, " in message
    assert all(name in message for name in catalogue())
    assert (hint in message) if hint else "did you mean" not in message


def test_a_bad_scenario_for_fig10_is_bad_input_before_any_figure_is_drawn(tmp_path, capsys):
    out_dir = tmp_path / "figures"
    missing = tmp_path / "missing.toml"
    assert main(["figures", "-o", str(out_dir), "--scenario", str(missing)]) == 2
    assert str(missing) in capsys.readouterr().err and not out_dir.exists()


def test_scenario_without_fig10_is_refused(tmp_path, capsys):
    assert main(["figures", "--only", "rimon_fig7", "--scenario", "x.toml", "-o", str(tmp_path / "f")]) == 2
    assert "--scenario: only rimon_fig10" in capsys.readouterr().err
