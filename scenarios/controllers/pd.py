#!/usr/bin/env python3
"""A joint-space PD controller for pathtrack's process port (standard library only).

Protocol (docs/controller-protocol.md): one JSON set-up line on stdin, then one line
{"t": .., "q": [..], "qd": [..]} per control period, answered by one line {"tau": [..]}.

The baseline: a saturated PD on the plan's joint path theta_d(t) = theta(s_n(t)),

    tau_i = clip(kp_i (theta_d,i - q_i) + kd_i (thetadot_d,i - qd_i), -limit_i, limit_i),

with thetadot_d by a central difference of theta_d(t). No model of the arm: it only uses the
plan (node times and joint positions) and the effort limits. Gains come from the scenario's
controller table: kp, kd (N·m/rad, N·m·s/rad), a number or one per joint.
"""

import bisect
import json
import sys


def main():
    setup = json.loads(sys.stdin.readline())
    n = len(setup["joints"])
    limits = setup["effort_limits"]
    cfg = setup.get("config", {})

    def per_joint(key, default):
        v = cfg.get(key, default)
        v = v if isinstance(v, list) else [v] * n
        if len(v) != n or not all(isinstance(x, (int, float)) and x >= 0 for x in v):
            raise SystemExit(f"pd.py: config {key} = {v!r} needs {n} numbers >= 0")
        return [float(x) for x in v]

    kp = per_joint("kp", [100.0] * n)
    kd = per_joint("kd", [16.0] * n)
    h = float(cfg.get("fd_step_s", 0.005))
    times = setup["plan"]["t"]
    thetas = setup["plan"]["q"]
    duration = setup["plan"]["duration"]

    def theta_d(t):
        """The plan's joint positions at time t (at rest before 0 and after the end)."""
        t = min(max(t, 0.0), duration)
        k = min(max(bisect.bisect_right(times, t) - 1, 0), len(times) - 2)
        t0, t1 = times[k], times[k + 1]
        w = 0.0 if t1 <= t0 else min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        a, b = thetas[k], thetas[k + 1]
        return [a[i] + (b[i] - a[i]) * w for i in range(n)]

    out = sys.stdout
    for line in sys.stdin:
        msg = json.loads(line)
        t, q, qd = msg["t"], msg["q"], msg["qd"]
        th = theta_d(t)
        lo, hi = theta_d(t - h), theta_d(t + h)
        tau = []
        for i in range(n):
            v_d = (hi[i] - lo[i]) / (2.0 * h)
            u = kp[i] * (th[i] - q[i]) + kd[i] * (v_d - qd[i])
            tau.append(min(max(u, -limits[i]), limits[i]))
        out.write(json.dumps({"tau": tau}) + "\n")
        out.flush()


if __name__ == "__main__":
    main()
