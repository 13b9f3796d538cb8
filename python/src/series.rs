//! The per-period series of each run: a [`Recorder`] (the closed loop's output port, which the
//! recordings use too) that keeps what the loop reports every control period, as numpy arrays.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pathtrack::record::{FileRecorder, Recorder, ScenarioInfo, StepRecord};
use pathtrack::sim::{Metrics, ScenarioResult};

/// One run's series, flat (row-major).
#[derive(Default)]
pub(crate) struct Series {
    n: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    tau_cmd: Vec<f64>,
    tip: Vec<f64>,
    normal_error: Vec<f64>,
    lambda: Vec<f64>,
    s: Vec<f64>,
    sdot: Vec<f64>,
    saturated: Vec<bool>,
}

impl Series {
    fn push(&mut self, r: &StepRecord) {
        self.n = r.q.len();
        self.t.push(r.t);
        self.q.extend_from_slice(r.q);
        self.qd.extend_from_slice(r.qd);
        self.tau.extend_from_slice(r.tau_applied);
        self.tau_cmd.extend_from_slice(r.tau_cmd);
        self.tip.extend_from_slice(&r.tip);
        self.normal_error.push(r.normal_error);
        self.lambda.push(r.lambda);
        self.s.push(r.internals.s);
        self.sdot.push(r.internals.sdot);
        self.saturated.extend_from_slice(r.saturated);
    }

    /// `{name: numpy array}`, one row per control period.
    pub(crate) fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let rows = self.t.len();
        let n = self.n;
        let d = PyDict::new(py);
        let mat = |v: Vec<f64>, cols: usize| -> PyResult<Bound<'_, PyAny>> {
            crate::rows(py, v, rows, cols)
        };
        d.set_item("t", PyArray1::from_vec(py, self.t))?;
        d.set_item("q", mat(self.q, n)?)?;
        d.set_item("qd", mat(self.qd, n)?)?;
        d.set_item("tau", mat(self.tau, n)?)?;
        d.set_item("tau_cmd", mat(self.tau_cmd, n)?)?;
        d.set_item("tip", mat(self.tip, 3)?)?;
        d.set_item("normal_error", PyArray1::from_vec(py, self.normal_error))?;
        d.set_item("lambda", PyArray1::from_vec(py, self.lambda))?;
        d.set_item("s", PyArray1::from_vec(py, self.s))?;
        d.set_item("sdot", PyArray1::from_vec(py, self.sdot))?;
        d.set_item(
            "saturated",
            PyArray1::from_vec(py, self.saturated).reshape([rows, n])?,
        )?;
        Ok(d)
    }
}

/// Keeps every run's series.
#[derive(Default)]
pub(crate) struct SeriesRecorder {
    current: Series,
    runs: Vec<Series>,
}

impl SeriesRecorder {
    pub(crate) fn into_runs(self) -> Vec<Series> {
        self.runs
    }
}

impl Recorder for SeriesRecorder {
    fn begin_run(&mut self, _controller: &str, _kind: &str) {
        self.current = Series::default();
    }
    fn step(&mut self, record: &StepRecord) {
        self.current.push(record);
    }
    fn end_run(&mut self, _metrics: &Metrics) {
        self.runs.push(std::mem::take(&mut self.current));
    }
}

/// The series, and the files when `record=` asks for them.
pub(crate) struct Tee<'a> {
    pub(crate) series: &'a mut SeriesRecorder,
    pub(crate) file: Option<&'a mut FileRecorder>,
}

impl Recorder for Tee<'_> {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        self.series.begin_scenario(info);
        if let Some(f) = self.file.as_mut() {
            f.begin_scenario(info);
        }
    }
    fn end_scenario(&mut self, result: &ScenarioResult) {
        self.series.end_scenario(result);
        if let Some(f) = self.file.as_mut() {
            f.end_scenario(result);
        }
    }
    fn begin_run(&mut self, controller: &str, kind: &str) {
        self.series.begin_run(controller, kind);
        if let Some(f) = self.file.as_mut() {
            f.begin_run(controller, kind);
        }
    }
    fn wants_steps(&self) -> bool {
        self.file.as_ref().is_some_and(|f| f.wants_steps())
    }
    fn step(&mut self, record: &StepRecord) {
        self.series.step(record);
        if let Some(f) = self.file.as_mut() {
            f.step(record);
        }
    }
    fn end_run(&mut self, metrics: &Metrics) {
        self.series.end_run(metrics);
        if let Some(f) = self.file.as_mut() {
            f.end_run(metrics);
        }
    }
    fn interrupted(&mut self, signal: &str) {
        if let Some(f) = self.file.as_mut() {
            f.interrupted(signal);
        }
    }
}
