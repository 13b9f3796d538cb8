"""A controller in Python, in the loop, in-process."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import pathtrack
from conftest import PAPER, PD, SCENARIOS, with_process_pd


def scenario_with_process_pd():
    return pathtrack.Scenario.from_str(with_process_pd(PAPER.read_text()), SCENARIOS)


def test_bit_identical_to_the_process_port():
    s = scenario_with_process_pd()
    pd = PD(kp=100.0, kd=16.0)
    r = pathtrack.run(s, controllers={"python-pd": None, "inproc-pd": pd})
    proc, inproc = r.runs
    assert proc.kind == "process" and inproc.kind == "python"
    assert proc.status == "stalled"  # the model-free PD stops short under friction
    mp = {k: v for k, v in proc.metrics.items() if k not in ("controller", "kind")}
    mi = {k: v for k, v in inproc.metrics.items() if k not in ("controller", "kind")}
    assert mi == mp
    for k in proc.series:
        assert np.array_equal(proc.series[k], inproc.series[k], equal_nan=k != "saturated"), k
    # setup(info) got the process port's set-up line.
    assert len(pd.setups) == 1
    info = pd.setups[0]
    assert info["protocol"] == "pathtrack-controller/1"
    assert info["name"] == "inproc-pd"
    assert info["joints"] == ["joint1", "joint2"] or len(info["joints"]) == 2
    assert info["control_period"] == 0.001
    assert info["config"] == {}
    assert info["plan"]["duration"] == r.plan.duration
    assert info["plan"]["t"] == r.plan.t.tolist()


class Raising:
    def __init__(self, at):
        self.at = at

    def step(self, t, q, qd):
        if t >= self.at:
            raise ValueError(f"bad gain at t = {t}")
        return np.zeros(2)


def test_an_exception_ends_the_run_fault():
    r = pathtrack.run(PAPER, controllers={"bad": Raising(0.1), "arai-tachi": None})
    bad, at = r.runs
    assert bad.status == "fault"
    assert bad.reason.endswith("ValueError: bad gain at t = 0.1")
    assert bad.metrics["periods"] == 100
    assert bad.series["t"].shape == (100,)
    # The next run is not affected.
    assert at.status == "completed"


def test_setup_raising_faults_at_the_first_period():
    class BadSetup:
        def setup(self, info):
            raise RuntimeError("no gains")

        def step(self, t, q, qd):
            return [0.0, 0.0]

    r = pathtrack.run(PAPER, controllers={"x": BadSetup()})
    assert r.runs[0].status == "fault"
    assert "setup: RuntimeError: no gains" in r.runs[0].reason


@pytest.mark.parametrize(
    "ret, why",
    [
        ([1.0], "needs a sequence of 2 finite numbers"),
        (np.zeros(3), "an array of 3 values"),
        ("ab", "needs a sequence of 2"),
        ([float("nan"), 0.0], "not a finite number"),
        (None, "needs a sequence of 2"),
    ],
)
def test_a_bad_torque_faults(ret, why):
    class Bad:
        def step(self, t, q, qd):
            return ret

    r = pathtrack.run(PAPER, controllers={"x": Bad()})
    assert r.runs[0].status == "fault"
    assert why in r.runs[0].reason


def test_inputs_are_numpy_and_tuples_lists_arrays_work():
    seen = []

    class Zero:
        def __init__(self, kind):
            self.kind = kind

        def step(self, t, q, qd):
            if not seen:
                seen.append((type(t), type(q), q.dtype, q.shape, type(qd)))
            z = [0.0, 0.0]
            return {"list": z, "tuple": tuple(z), "array": np.array(z), "f32": np.zeros(2, np.float32)}[self.kind]

    r = pathtrack.run(PAPER, controllers={k: Zero(k) for k in ("list", "tuple", "array", "f32")})
    assert seen[0] == (float, np.ndarray, np.float64, (2,), np.ndarray)
    ref = r.runs[0].metrics
    for run in r.runs[1:]:
        assert {k: v for k, v in run.metrics.items() if k != "controller"} == {
            k: v for k, v in ref.items() if k != "controller"
        }


def test_keyboard_interrupt_in_step_stops_the_call():
    class Interrupt:
        def step(self, t, q, qd):
            if t > 0.05:
                raise KeyboardInterrupt
            return [0.0, 0.0]

    with pytest.raises(KeyboardInterrupt):
        pathtrack.run(PAPER, controllers={"x": Interrupt(), "arai-tachi": None})


@pytest.mark.parametrize("which", ["builtin", "python"])
def test_ctrl_c_interrupts_a_run(tmp_path, which):
    """SIGINT while the runs go: KeyboardInterrupt soon, and the recording says so."""
    script = textwrap.dedent(
        f"""
        import os, signal, sys, threading, time
        sys.path.insert(0, {str(SCENARIOS.parent / "python" / "tests")!r})
        import pathtrack
        from conftest import PAPER, PD
        # 40 runs of one controller: far longer than the 0.5 s before the signal.
        if {which!r} == "builtin":
            text = PAPER.read_text() + "".join(
                f'\\n[controller.at{{i}}]\\nkind = "arai-tachi"\\nomega = 60.0\\nks = 20.0\\n'
                for i in range(40)
            )
            s = pathtrack.Scenario.from_str(text, PAPER.parent)
            ctl = {{f"at{{i}}": None for i in range(40)}}
        else:
            s = pathtrack.load(PAPER)
            ctl = {{f"pd{{i}}": PD() for i in range(40)}}
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
        start = time.perf_counter()
        try:
            pathtrack.run(s, controllers=ctl, record={str(tmp_path)!r})
            print("not interrupted")
        except KeyboardInterrupt:
            print("interrupted after", time.perf_counter() - start)
        """
    )
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("interrupted after"), p.stdout + p.stderr
    assert float(p.stdout.split()[-1]) < 5.0
    assert (tmp_path / "paper_friction.interrupted.mcap").exists(), list(tmp_path.iterdir())
    assert not (tmp_path / "paper_friction.mcap").exists()
