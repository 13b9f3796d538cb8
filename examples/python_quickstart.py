"""pathtrack from Python, notebook-free: load, plan, run, a controller in Python, a sweep.

    pip install ./python            # once, from the repository's root
    python examples/python_quickstart.py [out.png]

Plots the normal error of each controller with matplotlib where it is installed (into
out.png, default python_quickstart.png), and prints the figures otherwise.
"""

import sys
from pathlib import Path

import numpy as np

import pathtrack

REPO = Path(__file__).resolve().parents[1]


class JointPD:
    """A saturated joint-space PD on the plan's joint path θ(s_n(t)): the law of
    scenarios/controllers/pd.py (which runs it behind the process port), in-process."""

    def __init__(self, kp=100.0, kd=16.0, h=0.005):
        self.kp, self.kd, self.h = kp, kd, h

    def setup(self, info):
        # The process port's set-up line, as a dict: joints, limits, path, plan, arm.
        self.limits = np.array(info["effort_limits"])
        self.t_nodes = np.array(info["plan"]["t"])
        self.q_nodes = np.array(info["plan"]["q"])

    def theta_d(self, t):
        return np.array([np.interp(t, self.t_nodes, qi) for qi in self.q_nodes.T])

    def step(self, t, q, qd):
        v_d = (self.theta_d(t + self.h) - self.theta_d(t - self.h)) / (2 * self.h)
        u = self.kp * (self.theta_d(t) - q) + self.kd * (v_d - qd)
        return np.clip(u, -self.limits, self.limits)


def main():
    scenario = pathtrack.load(REPO / "scenarios" / "paper_friction.toml")
    plan = pathtrack.plan(scenario)
    print(f"plan: {plan.duration:.3f} s over {plan.nodes} nodes, "
          f"{len(plan.switching_points)} switching point(s)")

    # The scenario's own controllers, and one written here, in the same loop.
    own = {name: None for name in scenario.controllers}
    result = pathtrack.run(scenario, controllers={**own, "joint-pd": JointPD()})
    for run in result.runs:
        m = run.metrics
        print(f"{run.controller:16} {run.status:10} max normal error {m['max_normal_error_m'] * 1e3:8.3f} mm"
              f"  saturated {m['saturation_fraction']:.0%}")

    # A gain sweep of the proposed method (bit-identical to `pathtrack sweep ... --json`).
    study = pathtrack.sweep(scenario, {"controller.arai-tachi.omega": [30, 45, 60]})
    for rec in study.records():
        if rec["controller"] == "arai-tachi":
            print(f"omega {rec['controller.arai-tachi.omega']:5.1f}: "
                  f"{rec['max_normal_error_m'] * 1e3:.3f} mm, {rec['status']}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib is not installed: no plot)")
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    for run in result.runs:
        ser = run.series
        ax.semilogy(ser["t"], np.maximum(ser["normal_error"], 1e-9) * 1e3, label=run.controller)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("normal error (mm)")
    ax.set_title(scenario.name)
    ax.legend()
    out = sys.argv[1] if len(sys.argv) > 1 else "python_quickstart.png"
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
