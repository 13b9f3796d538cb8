//! `pathtrack` for Python: the bench's library behind a PyO3 extension module
//! (`pathtrack._pathtrack`, re-exported by the `pathtrack` package).
//!
//! Every function calls the functions the command line calls (`run --json`, `sweep --json`,
//! `montecarlo --json`, `check`), so its figures are the command line's bit for bit: the
//! metrics and study files are the same serde values, handed to Python through `json.loads`
//! of the same text. What the command line does not expose, the per-period series, comes from
//! a [`Recorder`] (the closed loop's output port), like the recordings.

mod controller;
mod series;
mod study;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use pathtrack::bench::{prepare, Prepared};
use pathtrack::control::ControllerSpec;
use pathtrack::plan::PlanSummary;
use pathtrack::record::{FileRecorder, RecordOptions, Recorder};
use pathtrack::scenario::Scenario as RsScenario;
use pathtrack::sim::ScenarioResult;

use controller::{Interruptible, PyController, Stop};
use series::{SeriesRecorder, Tee};

pyo3::create_exception!(
    pathtrack,
    ScenarioError,
    PyValueError,
    "Bad input (a scenario file, a key, a value): the command line's one-line message, \
     naming the file and the key."
);

/// The command line's message for an error, without its `error: ` prefix: each line as the
/// command line prints it (control characters escaped, very long numbers shortened).
pub(crate) fn cli_message(e: impl std::fmt::Display) -> String {
    e.to_string()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(pathtrack::cli::tidy_message)
        .collect::<Vec<_>>()
        .join("\n")
}

pub(crate) fn bad_input(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(cli_message(e))
}

/// `json.loads(text)`: the values exactly as a Python user reading the command line's JSON
/// gets them (NaN is `null` there, so `None` here).
pub(crate) fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

pub(crate) fn to_json_py<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    json_loads(py, &text)
}

/// A scenario: a TOML file loaded and validated (every value checked once, errors naming the
/// key).
#[pyclass(module = "pathtrack", frozen, name = "Scenario")]
#[derive(Clone)]
pub(crate) struct Scenario {
    pub(crate) inner: RsScenario,
}

#[pymethods]
impl Scenario {
    /// Loads and validates a scenario file (relative paths inside it are relative to its
    /// folder). Raises `ScenarioError` naming the file and the key.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Scenario> {
        load_scenario(py, &path)
    }

    /// Parses scenario text: relative paths in it (the URDF, a process controller's command)
    /// are resolved against `base_dir`; `file` names it in messages (default
    /// `<base_dir>/<string>`).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = PathBuf::from("."), file = None))]
    #[pyo3(text_signature = "(text, base_dir='.', file=None)")]
    fn from_str(
        py: Python<'_>,
        text: &str,
        base_dir: PathBuf,
        file: Option<PathBuf>,
    ) -> PyResult<Scenario> {
        let file = file.unwrap_or_else(|| base_dir.join("<string>"));
        let text = text.to_string();
        py.detach(|| RsScenario::from_str(&text, &file, &base_dir, &[]))
            .map(|inner| Scenario { inner })
            .map_err(bad_input)
    }

    /// The scenario's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// The file it was read from (for messages).
    #[getter]
    fn file(&self) -> String {
        self.inner.file.display().to_string()
    }

    /// Its TOML text.
    #[getter]
    fn text(&self) -> &str {
        &self.inner.text
    }

    /// The names of its controllers, in file order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.inner
            .controllers
            .iter()
            .map(|(n, _)| n.clone())
            .collect()
    }

    /// `(name, kind)` of each of its controllers.
    #[getter]
    fn controller_kinds(&self) -> Vec<(String, String)> {
        self.inner
            .controllers
            .iter()
            .map(|(n, c)| (n.clone(), c.kind().to_string()))
            .collect()
    }

    /// The control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.sim.control_period
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, file={:?}, controllers={:?})",
            self.inner.name,
            self.inner.file.display().to_string(),
            self.controllers()
        )
    }
}

fn load_scenario(py: Python<'_>, path: &Path) -> PyResult<Scenario> {
    let path = path.to_path_buf();
    py.detach(|| RsScenario::load(&path))
        .map(|inner| Scenario { inner })
        .map_err(bad_input)
}

/// A scenario argument: a `Scenario`, or a path to load.
pub(crate) fn scenario_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<RsScenario> {
    if let Ok(s) = arg.cast::<Scenario>() {
        return Ok(s.get().inner.clone());
    }
    match arg.extract::<PathBuf>() {
        Ok(p) => Ok(load_scenario(py, &p)?.inner),
        Err(_) => Err(PyTypeError::new_err(format!(
            "scenario: expected a pathtrack.Scenario or a path, got {}",
            arg.get_type().name()?
        ))),
    }
}

/// Loads and validates a scenario file: `pathtrack.load("scenarios/paper_friction.toml")`.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<Scenario> {
    load_scenario(py, &path)
}

/// The offline time-optimal plan of a scenario's path, at its nodes.
#[pyclass(module = "pathtrack", frozen, name = "Plan")]
pub(crate) struct Plan {
    /// Nominal duration, s.
    #[pyo3(get)]
    duration: f64,
    /// Path coordinate s at the nodes.
    #[pyo3(get)]
    s: Py<PyArray1<f64>>,
    /// ṡ_n(s) at the nodes.
    #[pyo3(get)]
    sdot: Py<PyArray1<f64>>,
    /// s̈_n(s) at the nodes.
    #[pyo3(get)]
    sddot: Py<PyArray1<f64>>,
    /// Nominal time at the nodes, s.
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// θ(s) at the nodes: shape (nodes, joints), rad or m.
    #[pyo3(get)]
    q: Py<PyAny>,
    /// `(s, kind)` of each switching point.
    #[pyo3(get)]
    switching_points: Vec<(f64, String)>,
    /// `(s, joint)` of each zero-inertia (singular) point.
    #[pyo3(get)]
    zero_inertia_points: Vec<(f64, String)>,
    /// Planner intervals.
    #[pyo3(get)]
    resolution: usize,
    /// Nodes.
    #[pyo3(get)]
    nodes: usize,
    /// Fraction of each effort limit the plan uses.
    #[pyo3(get)]
    torque_margin: f64,
    /// Largest torque beyond its limit when the plan is replayed, relative.
    #[pyo3(get)]
    max_torque_excess: f64,
    summary: String,
}

#[pymethods]
impl Plan {
    /// The plan as `run --json` reports it (`duration_s`, `torque_margin`, `resolution`,
    /// `nodes`, `max_torque_excess`, `switching_points`, `singular_points`).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.summary)
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(duration={}, nodes={}, resolution={}, switching_points={})",
            self.duration,
            self.nodes,
            self.resolution,
            self.switching_points.len()
        )
    }
}

pub(crate) fn rows<'py>(
    py: Python<'py>,
    flat: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, flat)
        .reshape([rows, cols])?
        .into_any())
}

fn plan_of(py: Python<'_>, prep: &Prepared) -> PyResult<Plan> {
    let plan = &prep.plan;
    let n = prep.chain.dof();
    let summary = PlanSummary::of(plan);
    let arr = |v: Vec<f64>| PyArray1::from_vec(py, v).unbind();
    let q: Vec<f64> = plan.theta.iter().flat_map(|th| th[..n].to_vec()).collect();
    Ok(Plan {
        duration: plan.duration,
        s: arr(plan.s.clone()),
        sdot: arr(plan.s.iter().map(|&s| plan.sdot(s)).collect()),
        sddot: arr(plan.s.iter().map(|&s| plan.sddot(s)).collect()),
        t: arr(plan.t.clone()),
        q: rows(py, q, plan.theta.len(), n)?.unbind(),
        switching_points: summary.switching_points.clone(),
        zero_inertia_points: summary.singular_points.clone(),
        resolution: plan.resolution,
        nodes: plan.s.len(),
        torque_margin: plan.torque_margin,
        max_torque_excess: plan.max_torque_excess,
        summary: serde_json::to_string(&summary)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
    })
}

/// Prepares a scenario (URDF → model, path, plan) with the GIL released.
pub(crate) fn prepare_py(py: Python<'_>, s: &RsScenario) -> PyResult<Prepared> {
    py.detach(|| prepare(s)).map_err(bad_input)
}

/// Plans a scenario's path (`scenario`: a `Scenario` or a path) and returns the `Plan`: the
/// duration, numpy arrays of s, ṡ_n, s̈_n, t and θ at the nodes, the switching and
/// zero-inertia points, the resolution and the replay's torque excess.
#[pyfunction]
fn plan(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<Plan> {
    let s = scenario_arg(py, scenario)?;
    let prep = prepare_py(py, &s)?;
    plan_of(py, &prep)
}

/// One controller run: its metrics (the keys and values of `run --json`) and its series.
#[pyclass(module = "pathtrack", frozen, name = "Run")]
pub(crate) struct Run {
    #[pyo3(get)]
    controller: String,
    #[pyo3(get)]
    kind: String,
    /// `completed`, `stalled`, `diverged` or `fault`.
    #[pyo3(get)]
    status: String,
    #[pyo3(get)]
    reason: String,
    /// The run's metrics: exactly the keys and values of its entry in `run --json`.
    #[pyo3(get)]
    metrics: Py<PyAny>,
    /// One row per control period: `t`, `q`, `qd`, `tau` (applied), `tau_cmd`, `tip`,
    /// `normal_error`, `lambda`, `s`, `sdot`, `saturated` (numpy arrays).
    #[pyo3(get)]
    series: Py<PyDict>,
}

#[pymethods]
impl Run {
    fn __repr__(&self, py: Python<'_>) -> String {
        let periods = self
            .series
            .bind(py)
            .get_item("t")
            .ok()
            .flatten()
            .and_then(|t| t.len().ok())
            .unwrap_or(0);
        format!(
            "Run(controller={:?}, status={:?}, reason={:?}, periods={periods})",
            self.controller, self.status, self.reason
        )
    }
}

/// The result of `pathtrack.run`: the plan and one `Run` per controller.
#[pyclass(module = "pathtrack", frozen, name = "Result")]
pub(crate) struct RunResult {
    #[pyo3(get)]
    scenario: String,
    #[pyo3(get)]
    plan: Py<Plan>,
    #[pyo3(get)]
    runs: Vec<Py<Run>>,
    /// The recordings written (`record=`): the MCAP and the .rrd file.
    #[pyo3(get)]
    recordings: Vec<String>,
    json: String,
}

#[pymethods]
impl RunResult {
    /// The text `pathtrack run --json` prints for this scenario (pretty JSON).
    fn json(&self) -> String {
        self.json.clone()
    }

    /// The run of controller `name`.
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<Run>> {
        self.runs
            .iter()
            .find(|r| r.get().controller == name)
            .map(|r| r.clone_ref(py))
            .ok_or_else(|| {
                let names: Vec<&str> = self
                    .runs
                    .iter()
                    .map(|r| r.get().controller.as_str())
                    .collect();
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "no run of controller '{name}' (runs: {})",
                    names.join(", ")
                ))
            })
    }

    fn __repr__(&self) -> String {
        let runs: Vec<String> = self
            .runs
            .iter()
            .map(|r| format!("{}: {}", r.get().controller, r.get().status))
            .collect();
        format!("Result({:?}, runs=[{}])", self.scenario, runs.join(", "))
    }
}

/// What runs: one of the scenario's controllers, or a Python object.
enum Entry {
    Spec(String, ControllerSpec),
    Python(String, Py<PyAny>),
}

fn entries(
    py: Python<'_>,
    s: &RsScenario,
    controllers: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Entry>> {
    let Some(d) = controllers else {
        return Ok(s
            .controllers
            .iter()
            .map(|(n, c)| Entry::Spec(n.clone(), c.clone()))
            .collect());
    };
    let mut out = Vec::new();
    for (k, v) in d.iter() {
        let name: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "controllers: the keys are controller names (str), got {}",
                k.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        if name.is_empty() {
            return Err(bad_input("controllers: a controller name is empty"));
        }
        if v.is_none() {
            match s.controllers.iter().find(|(n, _)| *n == name) {
                Some((n, c)) => out.push(Entry::Spec(n.clone(), c.clone())),
                None => {
                    return Err(bad_input(format!(
                        "{}: controllers: '{name}' is not a controller of the scenario (None selects one of its own: {})",
                        s.file.display(),
                        s.controllers
                            .iter()
                            .map(|(n, _)| n.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                }
            }
        } else {
            controller::check_object(py, &name, &v)?;
            out.push(Entry::Python(name, v.unbind()));
        }
    }
    if out.is_empty() {
        return Err(bad_input(
            "controllers: the dict is empty (None: the scenario's own)",
        ));
    }
    Ok(out)
}

/// Runs a scenario's controllers through the closed loop, each on a fresh plant:
/// `pathtrack run --json` as a call.
///
/// `scenario`: a `Scenario` or a path. `controllers`: `None` for the scenario's own, or a
/// dict `{name: obj}` run in its order, where `obj` is a controller written in Python (an
/// object with `step(t, q, qd) -> tau` and optionally `setup(info)`) or `None` for the
/// scenario's controller of that name. `record`: a folder to write `<scenario>.mcap` and
/// `<scenario>.rrd` into, as `pathtrack run --out` does.
///
/// Returns a `Result`: `plan`, `runs` (each with `metrics`, exactly the entry of
/// `run --json`, and `series`, numpy arrays per control period) and `json()`. The scenario's
/// own controllers run with the GIL released; Ctrl-C ends the run in progress and raises
/// `KeyboardInterrupt` once the recordings are finished. Bad input raises `ScenarioError`.
#[pyfunction]
#[pyo3(signature = (scenario, controllers = None, record = None))]
fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    controllers: Option<&Bound<'_, PyAny>>,
    record: Option<PathBuf>,
) -> PyResult<RunResult> {
    let s = scenario_arg(py, scenario)?;
    let controllers = match controllers {
        None => None,
        Some(c) if c.is_none() => None,
        Some(c) => Some(c.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err(
                "controllers: expected a dict {name: controller object, or None for the scenario's own}",
            )
        })?),
    };
    let selected = entries(py, &s, controllers)?;
    let prep = prepare_py(py, &s)?;
    let mut series = SeriesRecorder::default();
    let mut file = match &record {
        None => None,
        Some(dir) => {
            let dir = if dir.as_os_str().is_empty() {
                PathBuf::from("out")
            } else {
                dir.clone()
            };
            Some(
                FileRecorder::create(&dir, &s.name, RecordOptions::default())
                    .map_err(|e| PyRuntimeError::new_err(cli_message(e)))?,
            )
        }
    };
    let stop: Stop = Arc::new(Mutex::new(None));
    let mut runs = Vec::new();
    let outcome: PyResult<()> = (|| {
        let mut rec = Tee {
            series: &mut series,
            file: file.as_mut(),
        };
        py.detach(|| prep.begin_scenario(&mut rec))
            .map_err(bad_input)?;
        for entry in &selected {
            let m = match entry {
                Entry::Spec(name, spec) => {
                    let built = prep.controller(name, spec).map_err(bad_input)?;
                    let c = Interruptible::new(built, stop.clone());
                    py.detach(|| prep.run_controller(Box::new(c), &mut rec))
                }
                // A Python controller runs with the GIL held: its calls attach at no cost.
                Entry::Python(name, obj) => {
                    let c = PyController::new(py, name, obj.clone_ref(py), &prep, stop.clone())?;
                    prep.run_controller(Box::new(c), &mut rec)
                }
            }
            .map_err(bad_input)?;
            runs.push(m);
            if stop.lock().map(|g| g.is_some()).unwrap_or(false) {
                rec.interrupted("SIGINT");
                break;
            }
        }
        let result = ScenarioResult {
            scenario: s.name.clone(),
            plan: PlanSummary::of(&prep.plan),
            runs: runs.clone(),
        };
        rec.end_scenario(&result);
        Ok(())
    })();
    let mut recordings = Vec::new();
    if let Some(f) = file.as_mut() {
        let finished = py.detach(|| f.finish());
        match finished {
            Ok(()) => recordings = f.files().iter().map(|p| p.display().to_string()).collect(),
            Err(e) if outcome.is_ok() => return Err(PyRuntimeError::new_err(cli_message(e))),
            Err(_) => {}
        }
    }
    outcome?;
    if let Some(e) = stop.lock().ok().and_then(|mut g| g.take()) {
        return Err(e);
    }
    let result = ScenarioResult {
        scenario: s.name.clone(),
        plan: PlanSummary::of(&prep.plan),
        runs,
    };
    let json = serde_json::to_string_pretty(&result)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let mut out_runs = Vec::new();
    for (m, ser) in result.runs.iter().zip(series.into_runs()) {
        let metrics = to_json_py(py, m)?.unbind();
        out_runs.push(Py::new(
            py,
            Run {
                controller: m.controller.clone(),
                kind: m.kind.clone(),
                status: m.status.as_str().to_string(),
                reason: m.reason.clone(),
                metrics,
                series: ser.into_dict(py)?.unbind(),
            },
        )?);
    }
    Ok(RunResult {
        scenario: s.name.clone(),
        plan: Py::new(py, plan_of(py, &prep)?)?,
        runs: out_runs,
        recordings,
        json,
    })
}

/// The outcome of one `[expect]` bound.
#[pyclass(module = "pathtrack", frozen, get_all, name = "Outcome")]
pub(crate) struct Outcome {
    scenario: String,
    controller: String,
    metric: String,
    /// The measured value, as `pathtrack check` prints it (text: it may be a status).
    measured: String,
    /// The bound, as text (`≤ 0.0005`, `= completed`, `in [1.05, 1.26]`).
    bound: String,
    passed: bool,
}

#[pymethods]
impl Outcome {
    /// The outcome as a dict (for `pandas.DataFrame`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("scenario", &self.scenario)?;
        d.set_item("controller", &self.controller)?;
        d.set_item("metric", &self.metric)?;
        d.set_item("measured", &self.measured)?;
        d.set_item("bound", &self.bound)?;
        d.set_item("passed", self.passed)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Outcome({} {} {} {}: {} (bound {}))",
            if self.passed { "ok" } else { "FAIL" },
            self.scenario,
            self.controller,
            self.metric,
            self.measured,
            self.bound
        )
    }
}

/// `pathtrack check`: runs each scenario (its Monte Carlo study where its bounds hold over
/// one) and checks its `[expect]` bounds. `paths`: a path, a Scenario, or a list of them.
#[pyfunction]
fn check(py: Python<'_>, paths: &Bound<'_, PyAny>) -> PyResult<Vec<Outcome>> {
    let items: Vec<Bound<'_, PyAny>> =
        if paths.is_instance_of::<PyString>() || paths.cast::<Scenario>().is_ok() {
            vec![paths.clone()]
        } else if let Ok(l) = paths.cast::<PyList>() {
            l.iter().collect()
        } else if paths.extract::<PathBuf>().is_ok() {
            vec![paths.clone()]
        } else {
            paths.try_iter()?.collect::<PyResult<_>>()?
        };
    if items.is_empty() {
        return Err(bad_input("check: no scenario given"));
    }
    let scenarios = items
        .iter()
        .map(|i| scenario_arg(py, i))
        .collect::<PyResult<Vec<_>>>()?;
    let mut out = Vec::new();
    for s in &scenarios {
        let prep = prepare_py(py, s)?;
        let runs = prep.scenario.controllers.len();
        let outcomes = study::on_threads(py, None, runs, || {
            pathtrack::study::check_prepared(&prep, None)
        })?
        .map_err(study::study_err)?;
        out.extend(outcomes.into_iter().map(|o| {
            let (measured, bound) = (o.value_text(), o.bound_text());
            Outcome {
                scenario: o.scenario,
                controller: o.controller,
                metric: o.metric,
                measured,
                bound,
                passed: o.pass,
            }
        }));
    }
    Ok(out)
}

#[pymodule]
fn _pathtrack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy's C API now, at import: its first use inside a run could otherwise meet a
    // pending Ctrl-C while importing numpy.
    numpy::PyArray1::<f64>::zeros(m.py(), 1, false);
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("BENCH_VERSION", pathtrack::study::BENCH_VERSION)?;
    m.add_class::<Scenario>()?;
    m.add_class::<Plan>()?;
    m.add_class::<Run>()?;
    m.add_class::<RunResult>()?;
    m.add_class::<Outcome>()?;
    m.add_class::<study::Study>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(study::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(study::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(controller::_step_call_seconds, m)?)?;
    Ok(())
}
