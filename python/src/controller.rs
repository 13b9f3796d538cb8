//! A controller written in Python, in the loop, in-process; and the scenario's own controllers
//! wrapped so that Ctrl-C reaches them while they run with the GIL released.
//!
//! The Python controller is the process port's protocol as calls: `setup(info)` with the
//! process port's set-up line as a dict (the same [`Setup`]), then `step(t, q, qd) -> tau`
//! every control period. The floats are the same bits both ways (the process port's JSON
//! round-trips every f64), and the recorded internals are the bench's own measurement of where
//! the arm is on the path, as for a process: so a law gives the same metrics behind either.

use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;

use pathtrack::bench::Prepared;
use pathtrack::control::{measure_on_path, ControlError, Controller, Internals, Setup};
use pathtrack::model::{Chain, ModelData};
use pathtrack::path::{PathDynamics, PathMap};
use pathtrack::plan::Plan;

/// An exception that must end the whole call (Ctrl-C's `KeyboardInterrupt`, `SystemExit`),
/// raised once the recordings are finished.
pub(crate) type Stop = Arc<Mutex<Option<PyErr>>>;

const INTERRUPTED: &str = "interrupted by SIGINT (KeyboardInterrupt)";

fn set_stop(stop: &Stop, e: PyErr) {
    if let Ok(mut g) = stop.lock() {
        g.get_or_insert(e);
    }
}

/// The last line of the exception's traceback (`ValueError: bad gain`).
pub(crate) fn last_line(py: Python<'_>, e: &PyErr) -> String {
    let text = py
        .import("traceback")
        .and_then(|tb| tb.call_method1("format_exception_only", (e.get_type(py), e.value(py))))
        .and_then(|lines| lines.extract::<Vec<String>>());
    match text {
        Ok(lines) => lines
            .iter()
            .flat_map(|l| l.lines())
            .rfind(|l| !l.trim().is_empty())
            .unwrap_or("")
            .trim()
            .to_string(),
        Err(_) => e.to_string(),
    }
}

/// Checks that `obj` can be a controller: a callable `step`, and `setup` callable if present.
pub(crate) fn check_object(_py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<()> {
    let callable = |attr: &str| obj.getattr(attr).map(|a| a.is_callable()).ok();
    if callable("step") != Some(true) {
        return Err(PyTypeError::new_err(format!(
            "controllers: '{name}': {} has no step(t, q, qd) method (a controller is an object with step(t, q, qd) -> tau and optionally setup(info); None selects the scenario's own)",
            obj.get_type().name().map(|n| n.to_string()).unwrap_or_default()
        )));
    }
    if callable("setup") == Some(false) {
        return Err(PyTypeError::new_err(format!(
            "controllers: '{name}': its setup attribute is not callable"
        )));
    }
    Ok(())
}

/// Why a call of `step` gave no torque.
pub(crate) enum CallError {
    /// It raised.
    Raised(PyErr),
    /// It returned something else than n finite numbers.
    Returned(String),
}

/// One call of a controller's `step(t, q, qd)`: q and qd as new numpy arrays, the torque
/// (a numpy array, or any sequence of numbers) into `tau`.
pub(crate) fn call_step(
    py: Python<'_>,
    step: &Bound<'_, PyAny>,
    t: f64,
    q: &[f64],
    qd: &[f64],
    tau: &mut [f64],
) -> Result<(), CallError> {
    let qa = PyArray1::from_slice(py, q);
    let qda = PyArray1::from_slice(py, qd);
    let r = step.call1((t, qa, qda)).map_err(CallError::Raised)?;
    torque(&r, tau).map_err(CallError::Returned)
}

fn torque(r: &Bound<'_, PyAny>, tau: &mut [f64]) -> Result<(), String> {
    let n = tau.len();
    let wrong = |what: String| {
        format!(
            "step returned {what}: needs a sequence of {n} finite numbers (one torque per joint)"
        )
    };
    if let Ok(a) = r.cast::<PyArray1<f64>>() {
        if a.len() != n {
            return Err(wrong(format!("an array of {} values", a.len())));
        }
        let ro = a
            .try_readonly()
            .map_err(|e| wrong(format!("an array ({e})")))?;
        match ro.as_slice() {
            Ok(sl) => tau[..n].copy_from_slice(sl),
            Err(_) => {
                for (i, v) in ro.as_array().iter().enumerate() {
                    tau[i] = *v;
                }
            }
        }
    } else {
        let v: Vec<f64> = r.extract().map_err(|_| {
            wrong(
                r.repr()
                    .map(|s| {
                        let s = s.to_string();
                        s.chars().take(80).collect::<String>()
                    })
                    .unwrap_or_else(|_| "an object".into()),
            )
        })?;
        if v.len() != n {
            return Err(wrong(format!("{} values", v.len())));
        }
        tau[..n].copy_from_slice(&v);
    }
    for (i, x) in tau[..n].iter().enumerate() {
        if !x.is_finite() {
            return Err(format!("step returned tau[{i}] = {x}, not a finite number"));
        }
    }
    Ok(())
}

/// A Python object as a [`Controller`] (kind `python`).
pub(crate) struct PyController {
    name: String,
    obj: Py<PyAny>,
    step: Py<PyAny>,
    setup: String,
    n: usize,
    /// An error of `setup`, reported at the first step (as a process that fails to start).
    pending: Option<String>,
    stop: Stop,
    // The bench's own path-coordinate measurement, for the recordings' internals (as for a
    // process controller).
    chain: Chain,
    data: ModelData,
    dynm: PathDynamics,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    limits: Vec<f64>,
    s_prev: f64,
}

impl PyController {
    pub(crate) fn new(
        py: Python<'_>,
        name: &str,
        obj: Py<PyAny>,
        prep: &Prepared,
        stop: Stop,
    ) -> PyResult<Self> {
        let ctx = prep.context();
        let chain = ctx.chain();
        let n = chain.dof();
        let setup = Setup::new(
            name,
            &chain,
            &ctx,
            serde_json::Value::Object(Default::default()),
        );
        let setup = serde_json::to_string(&setup)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        let step = obj.bind(py).getattr("step")?.unbind();
        Ok(PyController {
            name: name.to_string(),
            obj,
            step,
            setup,
            n,
            pending: None,
            stop,
            data: ModelData::new(&chain),
            limits: chain.effort_limits(),
            chain,
            dynm: PathDynamics::new(n),
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            s_prev: ctx.path.s_range().0,
        })
    }

    /// A Python exception as the run's fault: the traceback's last line; a `KeyboardInterrupt`
    /// (or another exception that is not an `Exception`, such as `SystemExit`) also ends the
    /// call.
    fn exception(&self, py: Python<'_>, e: PyErr) -> ControlError {
        let line = last_line(py, &e);
        let fatal =
            e.is_instance_of::<PyKeyboardInterrupt>(py) || !e.is_instance_of::<PyException>(py);
        if fatal {
            set_stop(&self.stop, e);
            if line.starts_with("KeyboardInterrupt") {
                return ControlError::Other(INTERRUPTED.into());
            }
        }
        ControlError::Other(line)
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "python"
    }
    /// Calls `setup(info)` with the process port's set-up line as a dict.
    fn reset(&mut self) {
        self.s_prev = self.path.s_range().0;
        self.pending = Python::attach(|py| {
            let obj = self.obj.bind(py);
            if !obj.hasattr("setup").unwrap_or(false) {
                return None;
            }
            let r = crate::json_loads(py, &self.setup)
                .and_then(|info| obj.call_method1("setup", (info,)));
            match r {
                Ok(_) => None,
                Err(e) => {
                    let why = match self.exception(py, e) {
                        ControlError::Other(s) => s,
                        other => other.to_string(),
                    };
                    Some(format!("setup: {why}"))
                }
            }
        });
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        internals: &mut Internals,
    ) -> Result<(), ControlError> {
        if let Some(why) = self.pending.take() {
            return Err(ControlError::Other(why));
        }
        Python::attach(|py| {
            if let Err(e) = py.check_signals() {
                return Err(self.exception(py, e));
            }
            call_step(py, self.step.bind(py), t, q, qd, &mut tau[..self.n]).map_err(|e| match e {
                CallError::Raised(e) => self.exception(py, e),
                CallError::Returned(why) => ControlError::Other(why),
            })
        })?;
        // The bench's own measurement of where the arm is on the path, for the recordings.
        self.data.update(&self.chain, q, qd);
        *internals = measure_on_path(
            &mut self.dynm,
            self.path.as_ref(),
            &self.plan,
            &self.data,
            qd,
            &mut self.s_prev,
            &self.limits,
        )
        .unwrap_or_else(|_| Internals::unmeasured());
        Ok(())
    }
}

/// A scenario's own controller, running with the GIL released: every [`CHECK_EVERY`] periods
/// it looks for Ctrl-C (`PyErr_CheckSignals`), and ends the run there (status `fault`, reason
/// "interrupted by SIGINT") when Python has a `KeyboardInterrupt` to raise.
pub(crate) struct Interruptible {
    inner: Box<dyn Controller>,
    stop: Stop,
    count: u32,
}

/// Control periods between two looks for Ctrl-C (a look attaches to the interpreter: ~1 µs).
const CHECK_EVERY: u32 = 64;

impl Interruptible {
    pub(crate) fn new(inner: Box<dyn Controller>, stop: Stop) -> Self {
        Interruptible {
            inner,
            stop,
            count: 0,
        }
    }
}

impl Controller for Interruptible {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    fn reset(&mut self) {
        self.count = 0;
        self.inner.reset()
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        internals: &mut Internals,
    ) -> Result<(), ControlError> {
        self.count += 1;
        if self.count >= CHECK_EVERY {
            self.count = 0;
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                set_stop(&self.stop, e);
                return Err(ControlError::Other(INTERRUPTED.into()));
            }
        }
        self.inner.step(t, q, qd, tau, internals)
    }
}

/// Seconds per call of `obj.step(t, q, qd)` made as the loop makes it (new numpy arrays in,
/// the torque read back), over `calls` calls with `dof` joints: the overhead benchmark's
/// figure (`python/benchmarks/overhead.py`). Not part of the API.
#[pyfunction]
pub(crate) fn _step_call_seconds(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    dof: usize,
    calls: usize,
) -> PyResult<f64> {
    let step = obj.getattr("step")?;
    let q = vec![0.1; dof];
    let qd = vec![0.2; dof];
    let mut tau = vec![0.0; dof];
    let start = std::time::Instant::now();
    for k in 0..calls {
        call_step(py, &step, k as f64 * 1e-3, &q, &qd, &mut tau).map_err(|e| match e {
            CallError::Raised(e) => e,
            CallError::Returned(why) => PyTypeError::new_err(why),
        })?;
    }
    Ok(start.elapsed().as_secs_f64() / calls.max(1) as f64)
}
