"""pathtrack: path-tracking controllers under torque saturation against a Rapier plant.

The bench's library from Python (a PyO3 extension, ``pathtrack._pathtrack``):

>>> import pathtrack
>>> scenario = pathtrack.load("scenarios/paper_friction.toml")
>>> result = pathtrack.run(scenario)
>>> run = result["arai-tachi"]
>>> run.metrics["max_normal_error_m"] < 1e-3
True
>>> run.series["normal_error"].shape == run.series["t"].shape
True

- :func:`load`, :meth:`Scenario.from_str`: a scenario, validated; bad input raises
  :class:`ScenarioError` with the command line's one-line message.
- :func:`plan`: the time-optimal plan (numpy arrays at its nodes).
- :func:`run`: the controllers in the loop; metrics exactly as ``pathtrack run --json``,
  series as numpy arrays; ``controllers={"mine": obj}`` runs a Python object with
  ``setup(info)`` and ``step(t, q, qd) -> tau`` in-process.
- :func:`sweep`, :func:`montecarlo`: studies, bit-identical to the command line's ``--json``.
- :func:`check`: the scenarios' ``[expect]`` bounds.

See ``docs/python.md``.
"""

from ._pathtrack import (
    BENCH_VERSION,
    Outcome,
    Plan,
    Result,
    Run,
    Scenario,
    ScenarioError,
    Study,
    __version__,
    check,
    load,
    montecarlo,
    plan,
    run,
    sweep,
)

__all__ = [
    "BENCH_VERSION",
    "Outcome",
    "Plan",
    "Result",
    "Run",
    "Scenario",
    "ScenarioError",
    "Study",
    "__version__",
    "check",
    "load",
    "montecarlo",
    "plan",
    "run",
    "sweep",
]
