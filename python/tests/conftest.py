"""Shared fixtures: the repository's scenarios and the command-line binary to compare with."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
PAPER = SCENARIOS / "paper_friction.toml"
PD_PY = SCENARIOS / "controllers" / "pd.py"


def _find_cli():
    if os.environ.get("PATHTRACK_BIN"):
        return Path(os.environ["PATHTRACK_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if not target.is_absolute():
        target = REPO / target
    candidate = target / "release" / "pathtrack"
    if candidate.exists():
        return candidate
    found = shutil.which("pathtrack")
    return Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    """Runs the command line (`pathtrack ARGS`) in the repository; returns the completed
    process. Skips where no binary is built, unless PATHTRACK_REQUIRE_CLI=1 (the CI)."""
    binary = _find_cli()
    if binary is None or not binary.exists():
        if os.environ.get("PATHTRACK_REQUIRE_CLI") == "1":
            pytest.fail("no pathtrack binary (set PATHTRACK_BIN or build target/release/pathtrack)")
        pytest.skip("no pathtrack binary: set PATHTRACK_BIN or run cargo build --release")

    def run(*args, check=True):
        p = subprocess.run(
            [str(binary), *map(str, args)],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=600,
        )
        if check and p.returncode != 0:
            raise AssertionError(f"pathtrack {' '.join(map(str, args))}: exit {p.returncode}: {p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def paper_cli_json(cli):
    """`pathtrack run --json --no-record scenarios/paper_friction.toml` (absolute path)."""
    out = cli("run", "--json", "--no-record", PAPER).stdout
    return out


class PD:
    """The law of scenarios/controllers/pd.py, operation for operation, as an in-process
    controller (setup(info), step(t, q, qd) -> tau)."""

    def __init__(self, kp=None, kd=None, fd_step_s=0.005):
        self.kp_arg, self.kd_arg, self.h = kp, kd, float(fd_step_s)
        self.setups = []

    def setup(self, info):
        import bisect

        self.setups.append(info)
        n = len(info["joints"])
        self.n = n
        self.limits = info["effort_limits"]
        self.kp = [float(self.kp_arg)] * n if self.kp_arg is not None else [100.0] * n
        self.kd = [float(self.kd_arg)] * n if self.kd_arg is not None else [16.0] * n
        self.times = info["plan"]["t"]
        self.thetas = info["plan"]["q"]
        self.duration = info["plan"]["duration"]
        self.bisect = bisect.bisect_right

    def theta_d(self, t):
        times, thetas, n = self.times, self.thetas, self.n
        t = min(max(t, 0.0), self.duration)
        k = min(max(self.bisect(times, t) - 1, 0), len(times) - 2)
        t0, t1 = times[k], times[k + 1]
        w = 0.0 if t1 <= t0 else min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        a, b = thetas[k], thetas[k + 1]
        return [a[i] + (b[i] - a[i]) * w for i in range(n)]

    def step(self, t, q, qd):
        h, n, limits = self.h, self.n, self.limits
        # As the process gets them: Python floats (json.loads of the state line).
        q = [float(x) for x in q]
        qd = [float(x) for x in qd]
        th = self.theta_d(t)
        lo, hi = self.theta_d(t - h), self.theta_d(t + h)
        tau = []
        for i in range(n):
            v_d = (hi[i] - lo[i]) / (2.0 * h)
            u = self.kp[i] * (th[i] - q[i]) + self.kd[i] * (v_d - qd[i])
            tau.append(min(max(u, -limits[i]), limits[i]))
        return tau


def with_process_pd(text, kp=100.0, kd=16.0, name="python-pd"):
    """Scenario text with the process-port PD (scenarios/controllers/pd.py) added."""
    return (
        text
        + f'\n[controller.{name}]\nkind = "process"\ncommand = ["python3", {json.dumps(str(PD_PY))}]\n'
        + f"kp = {kp}\nkd = {kd}\n"
    )
