"""pathtrack.plan."""

import json

import numpy as np

import pathtrack
from conftest import PAPER


def test_plan_arrays_and_figures(paper_cli_json):
    p = pathtrack.plan(pathtrack.load(PAPER))
    n = p.nodes
    for a in (p.s, p.sdot, p.sddot, p.t):
        assert isinstance(a, np.ndarray) and a.shape == (n,) and a.dtype == np.float64
    assert p.q.shape == (n, 2)
    assert p.resolution == 500
    assert np.all(np.diff(p.t) >= 0) and p.t[0] == 0.0
    assert abs(p.t[-1] - p.duration) < 1e-9
    assert np.all(np.diff(p.s) > 0)
    assert np.all(p.sdot >= 0)
    assert 0.9 < p.duration < 1.1  # the plan of the paper's circle: 0.980 s
    assert p.switching_points and all(isinstance(k, str) for _, k in p.switching_points)
    assert isinstance(p.zero_inertia_points, list)
    assert 0 <= p.max_torque_excess < 1e-3  # the replay's excess: 2.5e-4
    # The summary is the plan `run --json` reports, value for value.
    assert p.summary == json.loads(paper_cli_json)["plan"]
    assert p.summary["duration_s"] == p.duration


def test_plan_accepts_a_path():
    assert pathtrack.plan(str(PAPER)).duration == pathtrack.plan(pathtrack.load(PAPER)).duration
