"""Per-period cost of a controller written in Python: in-process against the process port.

    python python/benchmarks/overhead.py [repeats]

1. The call's own overhead: `step(t, q, qd)` of a controller that does nothing (returns a
   constant list), called from Rust as the loop calls it (two new numpy arrays in, the torque
   read back), per call.
2. The same PD law (scenarios/controllers/pd.py) behind the process port and in-process, in
   the same run of the paper's friction scenario: wall time per control period (the plant,
   the loop and the law included), and a built-in Rust controller for reference.
"""

import sys
import time
from pathlib import Path

import pathtrack
from pathtrack import _pathtrack

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python" / "tests"))
from conftest import PAPER, PD, SCENARIOS, with_process_pd  # noqa: E402


class Nothing:
    def __init__(self):
        self.tau = [0.0, 0.0]

    def step(self, t, q, qd):
        return self.tau


def per_period(scenario, controllers, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        r = pathtrack.run(scenario, controllers=controllers)
        wall = time.perf_counter() - start
        periods = sum(x.metrics["periods"] for x in r.runs)
        best = min(best, wall / periods)
    return best, r


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    calls = 200_000
    call = min(_pathtrack._step_call_seconds(Nothing(), 2, calls) for _ in range(repeats))
    print(f"call overhead (empty step, 2 joints, {calls} calls): {call * 1e6:.2f} us per call")

    s = pathtrack.Scenario.from_str(with_process_pd(PAPER.read_text()), SCENARIOS)
    # Planning is included in each wall time; it is the same for all three, and small against
    # the runs (about 1000-1300 periods each).
    ref, _ = per_period(s, {"computed-torque": None}, repeats)
    proc, rp = per_period(s, {"python-pd": None}, repeats)
    inproc, ri = per_period(s, {"inproc-pd": PD(kp=100.0, kd=16.0)}, repeats)
    same = {k: v for k, v in rp.runs[0].metrics.items() if k not in ("controller", "kind")} == {
        k: v for k, v in ri.runs[0].metrics.items() if k not in ("controller", "kind")
    }
    print(f"per control period, paper_friction ({rp.runs[0].metrics['periods']} periods):")
    print(f"  built-in computed-torque (Rust)  {ref * 1e6:8.2f} us")
    print(f"  PD law, process port (pd.py)     {proc * 1e6:8.2f} us")
    print(f"  PD law, in-process (Python)      {inproc * 1e6:8.2f} us")
    print(f"  process port - in-process        {(proc - inproc) * 1e6:8.2f} us per period saved")
    print(f"  metrics identical: {same}")


if __name__ == "__main__":
    main()
