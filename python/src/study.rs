//! Sweeps and Monte Carlo studies: the command line's `sweep` and `montecarlo` as calls, the
//! same study file (`Study.json()` is the text `--json` writes), and its runs as records.

use pyo3::exceptions::{PyImportError, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use pathtrack::study::{run_montecarlo, run_sweep, Axis, Design, StudyError, StudyFile, SweepGrid};

use crate::{bad_input, cli_message, json_loads, prepare_py, scenario_arg, to_json_py};

/// The most points one study runs (the command line's limit; larger ones run as shards).
const MAX_STUDY_POINTS: usize = 100_000;
/// The most worker threads.
const MAX_THREADS: usize = 256;

pub(crate) fn study_err(e: StudyError) -> PyErr {
    if e.is_bad_input() {
        bad_input(e)
    } else {
        PyRuntimeError::new_err(cli_message(e))
    }
}

fn check_threads(threads: Option<usize>) -> PyResult<()> {
    match threads {
        Some(0) => Err(bad_input("threads=0: needs at least one thread")),
        Some(t) if t > MAX_THREADS => Err(bad_input(format!(
            "threads={t}: more than the limit of {MAX_THREADS}"
        ))),
        _ => Ok(()),
    }
}

/// Runs `f` with the GIL released on `threads` worker threads (None: rayon's global pool,
/// one per core), watching for Ctrl-C: at a `KeyboardInterrupt` the runs in progress are asked
/// to stop ([`pathtrack::request_stop`]: each ends at its next control period, later ones at
/// once), and the exception is raised when they have.
pub(crate) fn on_threads<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    runs: usize,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let pool = match threads.map(|t| t.min(runs.max(1))) {
        None => None,
        Some(t) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
        ),
    };
    let mut interrupt: Option<PyErr> = None;
    let out = py.detach(|| {
        std::thread::scope(|scope| {
            let work = scope.spawn(|| match &pool {
                Some(p) => p.install(f),
                None => f(),
            });
            while !work.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(20));
                if interrupt.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        interrupt = Some(e);
                        pathtrack::request_stop();
                    }
                }
            }
            work.join()
        })
    });
    if interrupt.is_some() {
        pathtrack::clear_stop();
    }
    match (interrupt, out) {
        (Some(e), _) => Err(e),
        (None, Ok(v)) => Ok(v),
        (None, Err(panic)) => std::panic::resume_unwind(panic),
    }
}

/// A sweep or Monte Carlo study's results.
#[pyclass(module = "pathtrack", frozen, name = "Study")]
pub(crate) struct Study {
    file: StudyFile,
    json: String,
}

/// A swept value as the command line's `--set KEY=V1,V2` reads it: Rust's shortest
/// round-trip text of the f64, which parses back to the same bits.
fn value_text(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyString>() {
        return Err(bad_input(format!(
            "sweep: {key}: {} is not a number",
            v.repr()?
        )));
    }
    let x: f64 = v.extract().map_err(|_| {
        bad_input(format!(
            "sweep: {key}: {} is not a number",
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    if !x.is_finite() {
        return Err(bad_input(format!(
            "sweep: {key}: {x} is not a finite number"
        )));
    }
    Ok(format!("{x:?}").trim_end_matches(".0").to_string())
}

/// A sweep: the cartesian product of `axes` (`{dotted scenario key: values}`; a `*` stands for
/// every table at that level, `controller.*.omega`), every combination with every controller,
/// on `threads` worker threads (default: one per core) with the GIL released.
/// `pathtrack sweep --set KEY=V1,V2,.. --json FILE` as a call: `Study.json()` is the file's
/// text, whatever the thread count. Bad input raises `ScenarioError` naming the key.
#[pyfunction]
#[pyo3(signature = (scenario, axes, threads = None))]
pub(crate) fn sweep(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    axes: &Bound<'_, PyAny>,
    threads: Option<usize>,
) -> PyResult<Study> {
    let base = scenario_arg(py, scenario)?;
    let axes = axes
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("axes: expected a dict {scenario key: [values]}"))?;
    if axes.is_empty() {
        return Err(bad_input(
            "sweep: axes is empty: give {scenario key: [values]}",
        ));
    }
    let doc: toml::Table = toml::from_str(&base.text).map_err(bad_input)?;
    let mut parsed: Vec<Axis> = Vec::new();
    for (k, v) in axes.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("axes: the keys are dotted scenario keys (str)"))?;
        let values: Vec<Bound<'_, PyAny>> = if v.is_instance_of::<PyString>() {
            return Err(bad_input(format!(
                "sweep: {key}: {} is not a list of numbers",
                v.repr()?
            )));
        } else if let Ok(it) = v.try_iter() {
            it.collect::<PyResult<_>>()?
        } else {
            vec![v.clone()]
        };
        let texts = values
            .iter()
            .map(|x| value_text(&key, x))
            .collect::<PyResult<Vec<_>>>()?;
        let arg = format!("{key}={}", texts.join(","));
        let ax = Axis::parse(&arg, &doc).map_err(study_err)?;
        if let Some(other) = parsed
            .iter()
            .find(|o| o.keys.iter().any(|k| ax.keys.contains(k)))
        {
            return Err(bad_input(format!(
                "--set {}: sets a key that --set {} sets too",
                ax.key, other.key
            )));
        }
        parsed.push(ax);
    }
    let total = parsed
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|n| *n <= MAX_STUDY_POINTS)
        .ok_or_else(|| {
            bad_input(format!(
                "sweep: more than {MAX_STUDY_POINTS} combinations in one call"
            ))
        })?;
    check_threads(threads)?;
    let grid = SweepGrid { axes: parsed };
    let runs = total * base.controllers.len();
    let file = on_threads(py, threads, runs, || run_sweep(&base, &grid, None, &|| {}))?
        .map_err(study_err)?;
    Study::new(file)
}

/// A seeded Monte Carlo study over the scenario's `[montecarlo]` distributions (`runs`,
/// `seed`: default the table's; run i depends on (seed, i) only), on `threads` worker threads
/// with the GIL released. `pathtrack montecarlo --runs N --seed S --json FILE` as a call:
/// `Study.json()` is the file's text.
#[pyfunction]
#[pyo3(signature = (scenario, runs = None, seed = None, threads = None))]
pub(crate) fn montecarlo(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    runs: Option<usize>,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Study> {
    let s = scenario_arg(py, scenario)?;
    if runs == Some(0) {
        return Err(bad_input("runs=0: needs at least one run"));
    }
    let Some(spec) = &s.montecarlo else {
        return Err(bad_input(format!(
            "{}: montecarlo: the scenario has no [montecarlo] table of distributions",
            s.file.display()
        )));
    };
    let mut dist = spec.clone();
    if let Some(n) = runs {
        dist.runs = n;
    }
    if let Some(seed) = seed {
        if seed > i64::MAX as u64 {
            return Err(bad_input(format!("seed={seed}: must be < 2^63")));
        }
        dist.seed = seed;
    }
    dist.check(&s).map_err(|e| {
        bad_input(
            e.to_string()
                .replace("montecarlo.runs", "runs= / montecarlo.runs"),
        )
    })?;
    check_threads(threads)?;
    if dist.runs > MAX_STUDY_POINTS {
        return Err(bad_input(format!(
            "runs={}: more than the limit of {MAX_STUDY_POINTS} in one call",
            dist.runs
        )));
    }
    let prep = prepare_py(py, &s)?;
    let count = dist.runs * s.controllers.len();
    let file = on_threads(py, threads, count, || {
        run_montecarlo(&prep, &dist, None, &|| {})
    })?
    .map_err(study_err)?;
    Study::new(file)
}

impl Study {
    fn new(file: StudyFile) -> PyResult<Study> {
        let json = file.to_json().map_err(study_err)?;
        Ok(Study { file, json })
    }
}

#[pymethods]
impl Study {
    /// The study file's text, as `--json FILE` writes it.
    fn json(&self) -> String {
        self.json.clone()
    }

    /// `sweep` or `montecarlo`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.file.design {
            Design::Sweep { .. } => "sweep",
            Design::MonteCarlo { .. } => "montecarlo",
        }
    }

    #[getter]
    fn scenario(&self) -> &str {
        &self.file.scenario
    }

    /// `(name, kind)` of each controller.
    #[getter]
    fn controllers(&self) -> Vec<(String, String)> {
        self.file.controllers.clone()
    }

    /// Per controller: the statistics of each metric and the counts per status (the study
    /// file's `summary`).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_json_py(py, &self.file.summary)
    }

    /// The whole study file as a dict (`json.loads(study.json())`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.json)
    }

    /// One record per controller run: `index`, the point's values (sweep: each axis key;
    /// Monte Carlo: the drawn parameters), then every key of the run's metrics
    /// (`controller`, `kind`, `status`, `reason`, the figures).
    fn records<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        let keys: Vec<String> = match &self.file.design {
            Design::Sweep { grid } => grid.axes.iter().map(|a| a.key.clone()).collect(),
            Design::MonteCarlo { .. } => Vec::new(),
        };
        for p in &self.file.points {
            let point = PyDict::new(py);
            point.set_item("index", p.index)?;
            for (k, v) in keys.iter().zip(&p.values) {
                point.set_item(k, v)?;
            }
            if let Some(sample) = &p.sample {
                // The drawn parameters as the study file writes them.
                let drawn = to_json_py(py, sample)?;
                point.update(drawn.cast::<PyDict>()?.as_mapping())?;
            }
            for (k, v) in &p.mismatch {
                point.set_item(k, v)?;
            }
            for m in &p.runs {
                let rec = point.copy()?;
                let metrics = to_json_py(py, m)?;
                rec.update(metrics.cast::<PyDict>()?.as_mapping())?;
                out.append(rec)?;
            }
        }
        Ok(out)
    }

    /// The records as a pandas DataFrame (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py
            .import("pandas")
            .map_err(|_| PyImportError::new_err("to_pandas() needs pandas: pip install pandas"))?;
        pd.call_method1("DataFrame", (self.records(py)?,))
    }

    fn __len__(&self) -> usize {
        self.file.points.iter().map(|p| p.runs.len()).sum()
    }

    fn __repr__(&self) -> String {
        format!(
            "Study({}, {:?}, points={}, runs={})",
            self.kind(),
            self.file.scenario,
            self.file.points.len(),
            self.__len__()
        )
    }
}
