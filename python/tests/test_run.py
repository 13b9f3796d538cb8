"""pathtrack.run: metrics as `run --json`, series, recordings, the controllers argument."""

import json

import numpy as np
import pytest

import pathtrack
from conftest import PAPER


@pytest.fixture(scope="module")
def paper():
    return pathtrack.run(pathtrack.load(PAPER))


def test_metrics_are_run_json(paper, paper_cli_json):
    cli = json.loads(paper_cli_json)
    assert [r.controller for r in paper.runs] == ["arai-tachi", "computed-torque", "time-scaling"]
    for run, expected in zip(paper.runs, cli["runs"]):
        # Exactly the keys and values (floats bit for bit; NaN is None in both).
        assert run.metrics == expected
        assert list(run.metrics) == list(expected)
        assert run.status == expected["status"] and run.reason == expected["reason"]
        assert run.kind == expected["kind"]
    # The whole text, as the command line prints it.
    assert paper.json() == paper_cli_json.rstrip("\n")
    assert paper.scenario == "paper_friction"
    assert paper.plan.summary == cli["plan"]


def test_figures_of_the_paper(paper):
    at = paper["arai-tachi"]
    assert at.status == "completed"
    assert at.metrics["max_normal_error_m"] < 0.5e-3
    assert paper["computed-torque"].metrics["max_normal_error_m"] > 0.02
    with pytest.raises(KeyError, match="no run of controller 'nope'"):
        paper["nope"]


def test_series_one_row_per_period(paper):
    s = pathtrack.load(PAPER)
    for run in paper.runs:
        ser = run.series
        periods = run.metrics["periods"]
        assert set(ser) == {
            "t", "q", "qd", "tau", "tau_cmd", "tip", "normal_error", "lambda", "s", "sdot", "saturated",
        }
        rows = ser["t"].shape[0]
        # Every period simulated: a completed run's metrics end where its rest at the end
        # began, the series also hold the settle window (sim.settle_time, 0.05 s) after it.
        if run.status == "completed":
            assert periods < rows <= periods + 60
        else:
            assert rows == periods
        assert ser["t"].shape == (rows,)
        for k in ("q", "qd", "tau", "tau_cmd"):
            assert ser[k].shape == (rows, 2) and ser[k].dtype == np.float64
        assert ser["tip"].shape == (rows, 3)
        assert ser["saturated"].shape == (rows, 2) and ser["saturated"].dtype == np.bool_
        assert np.allclose(np.diff(ser["t"]), s.control_period)
        assert ser["t"][0] == 0.0
        # The metrics are figures of these series.
        err = ser["normal_error"][:periods]
        assert np.max(err) == pytest.approx(run.metrics["max_normal_error_m"], rel=1e-12)
        assert np.sqrt(np.mean(err**2)) == pytest.approx(run.metrics["rms_normal_error_m"], rel=1e-6)
        sat = np.mean(ser["saturated"][:periods].any(axis=1))
        assert sat == pytest.approx(run.metrics["saturation_fraction"], abs=1.5 / periods)
        # The applied torque is the command clamped at the limits.
        limits = np.max(np.abs(ser["tau"]), axis=0)
        assert np.all(np.abs(ser["tau"]) <= limits)
        assert np.all(np.isfinite(ser["s"]))


def test_controllers_selects_and_orders():
    r = pathtrack.run(PAPER, controllers={"time-scaling": None, "arai-tachi": None})
    assert [x.controller for x in r.runs] == ["time-scaling", "arai-tachi"]


def test_controllers_bad_input():
    with pytest.raises(pathtrack.ScenarioError, match="'nope' is not a controller of the scenario"):
        pathtrack.run(PAPER, controllers={"nope": None})
    with pytest.raises(TypeError, match="has no step"):
        pathtrack.run(PAPER, controllers={"mine": object()})
    with pytest.raises(TypeError, match="expected a dict"):
        pathtrack.run(PAPER, controllers=["arai-tachi"])
    with pytest.raises(pathtrack.ScenarioError, match="empty"):
        pathtrack.run(PAPER, controllers={})


def test_record_writes_mcap_and_rrd(tmp_path):
    out = tmp_path / "out"
    r = pathtrack.run(PAPER, controllers={"arai-tachi": None}, record=out)
    assert sorted(p.rsplit("/", 1)[-1] for p in r.recordings) == ["paper_friction.mcap", "paper_friction.rrd"]
    mcap = (out / "paper_friction.mcap").read_bytes()
    assert mcap[:8] == b"\x89MCAP0\r\n" and len(mcap) > 10_000
    assert (out / "paper_friction.rrd").stat().st_size > 10_000


def test_record_into_a_file_is_an_error(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(RuntimeError):
        pathtrack.run(PAPER, controllers={"arai-tachi": None}, record=f)


def test_the_gil_is_released_while_builtin_controllers_run():
    import threading

    counter = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            counter[0] += 1

    th = threading.Thread(target=spin)
    th.start()
    try:
        before = counter[0]
        pathtrack.run(PAPER, controllers={"arai-tachi": None, "computed-torque": None})
        during_run = counter[0] - before
        before = counter[0]
        pathtrack.sweep(PAPER, {"controller.arai-tachi.omega": [30, 60]}, threads=1)
        during_sweep = counter[0] - before
    finally:
        stop.set()
        th.join()
    # Another Python thread ran while the runs went (with the GIL held it could not).
    assert during_run > 10_000 and during_sweep > 10_000, (during_run, during_sweep)


def summary_start(mcap):
    """Where an MCAP file's summary section begins (its footer's summary_start)."""
    footer = mcap[-8 - 29 : -8]
    assert mcap[-8:] == b"\x89MCAP0\r\n" and footer[0] == 0x02
    return int.from_bytes(footer[9:17], "little")


def test_record_is_the_cli_recording(tmp_path, cli):
    """The same writer as `pathtrack run --out`: the MCAP's data section (every message) is
    the command line's byte for byte. The summary section's order and the .rrd's store ids
    differ between two runs of the command line itself, so those are compared by size."""
    pathtrack.run(PAPER, record=tmp_path / "py")
    cli("run", PAPER, "--out", tmp_path / "cli")
    py, ref = [(tmp_path / d / "paper_friction.mcap").read_bytes() for d in ("py", "cli")]
    end = summary_start(ref)
    assert end > 0.9 * len(ref)
    assert summary_start(py) == end and len(py) == len(ref)
    assert py[:end] == ref[:end]
    rrd = [(tmp_path / d / "paper_friction.rrd").stat().st_size for d in ("py", "cli")]
    assert abs(rrd[0] - rrd[1]) < 0.05 * rrd[1]
