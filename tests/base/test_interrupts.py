"""Ctrl-C and SIGTERM end `climb plan` (one scenario and batch mode) in every phase: exit 130 (143 for SIGTERM),
no new file, every file that existed before left as it was, no traceback. Real `climb` processes, signalled at
instants read from their stderr: the selection stage, inside Ipopt (its 10th iterate printed), and the
timing and verification of the solved plan (planner.base.interrupts)."""

import json
import signal
from pathlib import Path

import pytest

from tests.interrupting import Child

ROOT = Path(__file__).resolve().parents[2]
LONG = ROOT / "scenarios" / "long_zigzag.toml"       # 16 swings: a second or more in Ipopt after its 10th iterate
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
PREVIOUS = "a plan from an earlier run\n"
IN_IPOPT = "iteration   10"
SELECTING = "choosing the clearance planes"
VERIFYING = "timing and verifying the plan of attempt 1"
STOPS_WITHIN_S = 20.0    # [s] from the signal to the exit (the fault: 30 s later a long climb still ran)


def _stopped(child, signum, status, directory, before):
    code, out, err = child.finish(STOPS_WITHIN_S)
    assert code == status, f"exit status {code} (None: still running {STOPS_WITHIN_S:g} s after the signal)\n{err}"
    assert "climb: interrupted" in err and "Traceback" not in err and "KeyboardInterruptException" not in err, err
    assert {p.name: p.read_bytes() for p in directory.iterdir()} == before, "a file was added or changed"
    return out, err


@pytest.mark.slow
@pytest.mark.parametrize("marker", [SELECTING, IN_IPOPT, VERIFYING])
def test_ctrl_c_stops_climb_plan_in_every_phase(tmp_path, marker):
    """Inside Ipopt, CasADi used to swallow the KeyboardInterrupt of the iteration hook: the next attempt started
    (or the stopped iterate was written as a plan)."""
    plan = tmp_path / "plan.json"
    plan.write_text(PREVIOUS)
    child = Child(["plan", LONG, "-o", plan, "--figure", tmp_path / "plan.png"])
    child.wait_for(marker)
    child.send(signal.SIGINT)
    _stopped(child, signal.SIGINT, 130, tmp_path, {"plan.json": PREVIOUS.encode()})


@pytest.mark.slow
def test_sigterm_inside_ipopt_takes_the_same_path_with_its_own_status(tmp_path):
    child = Child(["plan", LONG, "-o", tmp_path / "plan.json"])
    child.wait_for(IN_IPOPT)
    child.send(signal.SIGTERM)
    _, err = _stopped(child, signal.SIGTERM, 143, tmp_path, {})
    assert "climb: interrupted (SIGTERM)" in err


@pytest.mark.slow
def test_ctrl_c_inside_ipopt_stops_a_batch_after_its_finished_plans(tmp_path):
    """The first scenario's plan is complete; the second, interrupted in Ipopt, writes nothing."""
    out = tmp_path / "plans"
    child = Child(["plan", DEFAULT, LONG, "-o", out])
    child.wait_for("[2/2]")
    child.wait_for(IN_IPOPT)
    child.send(signal.SIGINT)
    first = out / "zigzag_30.plan.json"
    stdout, _ = _stopped(child, signal.SIGINT, 130, out, {first.name: first.read_bytes()})
    assert json.loads(first.read_text())["status"] == "optimal"
    assert "interrupted after 1 of 2 scenarios" in stdout


def test_a_keyboard_interrupt_in_the_iteration_hook_stops_ipopt_and_is_raised(tmp_path):
    """CasADi catches what the hook raises and ends the solve as User_Requested_Stop: the interrupt was lost."""
    from planner.inputs.scenario import load_scenario
    from planner.strategy.attempts import plan_scenario

    seen = []

    def interrupt_at_the_third(iterate):
        seen.append(iterate.iteration)
        if iterate.iteration == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        plan_scenario(load_scenario(DEFAULT), interrupt_at_the_third)
    assert seen == [0, 1, 2, 3]          # Ipopt stopped there: no later iterate, no second attempt


CHILD = """
import os, signal, sys, time
from planner.base import interrupts
signal.signal(signal.SIGINT, signal.default_int_handler)
with interrupts.watched():
    try:
        os.kill(os.getpid(), signal.{signal})
        time.sleep(1)
    except KeyboardInterrupt:
        pass                       # swallowed, as CasADi's argument conversion does
    print("swallowed", flush=True)
    interrupts.check()             # between two steps of planning: raised again
    print("not raised", flush=True)
"""


@pytest.mark.parametrize("name, kind", [("SIGINT", "KeyboardInterrupt"), ("SIGTERM", "Terminated")])
def test_an_interrupt_something_swallowed_is_raised_again(name, kind):
    import subprocess
    import sys
    result = subprocess.run([sys.executable, "-c", CHILD.replace("{signal}", name)], capture_output=True, text=True,
                            timeout=60)
    assert result.stdout == "swallowed\n", result.stderr
    assert result.stderr.strip().endswith(f"planner.base.interrupts.{kind}" if kind == "Terminated" else kind), \
        result.stderr
