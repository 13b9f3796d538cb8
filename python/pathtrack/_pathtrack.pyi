"""Type stubs of the extension module pathtrack._pathtrack (re-exported by pathtrack)."""

from __future__ import annotations

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Protocol, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
BENCH_VERSION: str

_Path = Union[str, "os.PathLike[str]"]
_ScenarioLike = Union["Scenario", _Path]

class ScenarioError(ValueError):
    """Bad input: the command line's one-line message, naming the file and the key."""

class Controller(Protocol):
    """What ``run(controllers={name: obj})`` calls (for type checkers only: not a runtime
    class). ``setup`` is optional."""

    def setup(self, info: Dict[str, Any]) -> None:
        """Before each run, with the process port's set-up line as a dict (joints,
        effort_limits, control_period, path, plan, arm, config)."""
    def step(
        self, t: float, q: npt.NDArray[np.float64], qd: npt.NDArray[np.float64]
    ) -> Union[Sequence[float], npt.NDArray[np.float64]]:
        """One control period: the joint torques (N·m or N), one per joint, before any clamp."""

@final
class Scenario:
    """A scenario file, loaded and validated."""

    @staticmethod
    def load(path: _Path) -> Scenario: ...
    @staticmethod
    def from_str(text: str, base_dir: _Path = ".", file: Optional[_Path] = None) -> Scenario:
        """Parses scenario text; relative paths in it are resolved against ``base_dir``."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def controllers(self) -> List[str]:
        """The names of its controllers, in file order."""
    @property
    def controller_kinds(self) -> List[Tuple[str, str]]: ...
    @property
    def control_period(self) -> float: ...

@final
class Plan:
    """The offline time-optimal plan, at its nodes."""

    @property
    def duration(self) -> float: ...
    @property
    def s(self) -> npt.NDArray[np.float64]: ...
    @property
    def sdot(self) -> npt.NDArray[np.float64]: ...
    @property
    def sddot(self) -> npt.NDArray[np.float64]: ...
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def q(self) -> npt.NDArray[np.float64]:
        """θ(s) at the nodes, shape (nodes, joints)."""
    @property
    def switching_points(self) -> List[Tuple[float, str]]: ...
    @property
    def zero_inertia_points(self) -> List[Tuple[float, str]]: ...
    @property
    def resolution(self) -> int: ...
    @property
    def nodes(self) -> int: ...
    @property
    def torque_margin(self) -> float: ...
    @property
    def max_torque_excess(self) -> float: ...
    @property
    def summary(self) -> Dict[str, Any]:
        """The plan as ``run --json`` reports it."""

@final
class Run:
    """One controller run."""

    @property
    def controller(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def status(self) -> str:
        """``completed``, ``stalled``, ``diverged`` or ``fault``."""
    @property
    def reason(self) -> str: ...
    @property
    def metrics(self) -> Dict[str, Any]:
        """Exactly the keys and values of the run's entry in ``run --json`` (NaN is None)."""
    @property
    def series(self) -> Dict[str, npt.NDArray[Any]]:
        """One row per control period: t, q, qd, tau, tau_cmd, tip, normal_error, lambda, s,
        sdot, saturated."""

@final
class Result:
    """The result of :func:`run`."""

    @property
    def scenario(self) -> str: ...
    @property
    def plan(self) -> Plan: ...
    @property
    def runs(self) -> List[Run]: ...
    @property
    def recordings(self) -> List[str]: ...
    def json(self) -> str:
        """The text ``pathtrack run --json`` prints for this scenario."""
    def __getitem__(self, controller: str, /) -> Run: ...

@final
class Outcome:
    """One ``[expect]`` bound, checked."""

    scenario: str
    controller: str
    metric: str
    measured: str
    bound: str
    passed: bool
    def to_dict(self) -> Dict[str, Any]: ...

@final
class Study:
    """A sweep's or a Monte Carlo study's results."""

    @property
    def kind(self) -> str: ...
    @property
    def scenario(self) -> str: ...
    @property
    def controllers(self) -> List[Tuple[str, str]]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    def json(self) -> str:
        """The study file, as ``--json FILE`` writes it."""
    def to_dict(self) -> Dict[str, Any]: ...
    def records(self) -> List[Dict[str, Any]]:
        """One record per controller run: index, the point's values, every metric."""
    def to_pandas(self) -> Any:
        """The records as a pandas DataFrame (needs pandas)."""
    def __len__(self) -> int: ...

def load(path: _Path) -> Scenario: ...
def plan(scenario: _ScenarioLike) -> Plan: ...
def run(
    scenario: _ScenarioLike,
    controllers: Optional[Mapping[str, Optional[Controller]]] = None,
    record: Optional[_Path] = None,
) -> Result: ...
def sweep(
    scenario: _ScenarioLike,
    axes: Mapping[str, Union[float, Iterable[float]]],
    threads: Optional[int] = None,
) -> Study: ...
def montecarlo(
    scenario: _ScenarioLike,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
) -> Study: ...
def check(paths: Union[_ScenarioLike, Sequence[_ScenarioLike]]) -> List[Outcome]: ...

def _step_call_seconds(obj: Controller, dof: int, calls: int) -> float:
    """Seconds per call of ``obj.step`` made as the loop makes it (the overhead benchmark)."""
