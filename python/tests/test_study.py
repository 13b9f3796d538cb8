"""pathtrack.sweep and pathtrack.montecarlo: bit-identical to the command line's --json."""

import json

import pytest

import pathtrack
from conftest import PAPER, SCENARIOS

MC = SCENARIOS / "mc_friction.toml"
AXIS = "controller.arai-tachi.omega"


@pytest.fixture(scope="module")
def sweep():
    return pathtrack.sweep(pathtrack.load(PAPER), {AXIS: [30, 60.0]}, threads=2)


def test_sweep_is_the_cli_json(sweep, cli, tmp_path):
    out = tmp_path / "sweep.json"
    cli("sweep", PAPER, "--set", f"{AXIS}=30,60", "--threads", "1", "--json", out)
    # Byte for byte, from another thread count.
    assert sweep.json() == out.read_text()
    assert sweep.to_dict() == json.loads(out.read_text())


def test_sweep_records(sweep):
    recs = sweep.records()
    assert len(recs) == len(sweep) == 2 * 3
    doc = sweep.to_dict()
    for rec, (point, run) in zip(recs, [(p, r) for p in doc["points"] for r in p["runs"]]):
        assert rec["index"] == point["index"]
        assert rec[AXIS] == point["values"][0]
        assert {k: rec[k] for k in run} == run
    assert [r[AXIS] for r in recs] == [30.0] * 3 + [60.0] * 3
    assert sweep.kind == "sweep" and sweep.scenario == "paper_friction"
    assert sweep.summary == doc["summary"]
    # omega = 60 is the scenario as written: the figures of a plain run.
    plain = pathtrack.run(PAPER, controllers={"arai-tachi": None})
    assert recs[3]["max_normal_error_m"] == plain.runs[0].metrics["max_normal_error_m"]


def test_sweep_to_pandas(sweep):
    pd = pytest.importorskip("pandas")
    df = sweep.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 6
    assert set(df[AXIS]) == {30.0, 60.0}


def test_sweep_bad_input():
    s = pathtrack.load(PAPER)
    with pytest.raises(pathtrack.ScenarioError, match="controller.arai-tachi.nope"):
        pathtrack.sweep(s, {"controller.arai-tachi.nope": [1, 2]})
    with pytest.raises(pathtrack.ScenarioError, match="'fast' is not a number"):
        pathtrack.sweep(s, {AXIS: [30, "fast"]})
    with pytest.raises(pathtrack.ScenarioError, match="not a finite number"):
        pathtrack.sweep(s, {AXIS: [float("inf")]})
    with pytest.raises(pathtrack.ScenarioError, match="given twice"):
        pathtrack.sweep(s, {AXIS: [30, 30]})
    with pytest.raises(pathtrack.ScenarioError, match="threads=0"):
        pathtrack.sweep(s, {AXIS: [30]}, threads=0)
    with pytest.raises(pathtrack.ScenarioError, match="axes is empty"):
        pathtrack.sweep(s, {})
    with pytest.raises(pathtrack.ScenarioError, match="path.radius"):
        pathtrack.sweep(s, {"path.radius": [-1.0]})


def test_montecarlo_is_the_cli_json(cli, tmp_path):
    study = pathtrack.montecarlo(MC, runs=3, seed=7, threads=2)
    out = tmp_path / "mc.json"
    cli("montecarlo", MC, "--runs", "3", "--seed", "7", "--threads", "1", "--json", out)
    assert study.json() == out.read_text()
    recs = study.records()
    assert len(recs) == 3 * len(study.controllers)
    doc = json.loads(out.read_text())
    first = doc["points"][0]
    assert recs[0]["index"] == 0
    assert {k: recs[0][k] for k in first["runs"][0]} == first["runs"][0]
    # The point's drawn parameters, as the study file writes them.
    assert first["sample"] and {k: recs[0][k] for k in first["sample"]} == first["sample"]
    assert study.kind == "montecarlo"
    assert study.summary == doc["summary"]


def test_montecarlo_bad_input():
    with pytest.raises(pathtrack.ScenarioError, match="no \\[montecarlo\\] table"):
        pathtrack.montecarlo(PAPER, runs=2)
    with pytest.raises(pathtrack.ScenarioError, match="runs=0"):
        pathtrack.montecarlo(MC, runs=0)


def test_ctrl_c_interrupts_a_sweep():
    """SIGINT during a study: the runs stop, KeyboardInterrupt is raised, and the next study
    runs as usual."""
    import subprocess
    import sys
    import textwrap

    script = textwrap.dedent(
        f"""
        import os, signal, threading, time
        import pathtrack
        s = pathtrack.load({str(PAPER)!r})
        axes = {{"controller.arai-tachi.omega": [20 + i for i in range(60)]}}
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
        start = time.perf_counter()
        try:
            pathtrack.sweep(s, axes, threads=2)
            print("not interrupted")
        except KeyboardInterrupt:
            print("interrupted after", round(time.perf_counter() - start, 2))
        study = pathtrack.sweep(s, {{"controller.arai-tachi.omega": [60]}})
        print("then", study.records()[0]["status"])
        """
    )
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.split("\n")
    assert lines[0].startswith("interrupted after"), p.stdout
    assert float(lines[0].split()[-1]) < 5.0
    assert lines[1] == "then completed"
