//! `kind = "process"`: a controller in another process, in any language, over one JSON line
//! per control period on its stdin and stdout (the protocol: `docs/controller-protocol.md`).
//!
//! The bench starts `command` in the scenario file's folder, once per run, writes one set-up
//! line ([`Setup`]: joint names, effort limits, control period, the path as points, the plan
//! as samples, the arm without `<dynamics>`, the table's other keys as `config`), then per
//! period `{"t": .., "q": [..], "qd": [..]}` and reads `{"tau": [..]}` back. A reader thread
//! feeds a bounded channel, so a reply that does not come within `timeout_s` (default 1 s; the
//! first within `startup_timeout_s`, default 10 s) ends the run `fault`, as does a process that
//! exits, a reply that is not JSON, of the wrong length or not finite, a reply line longer than
//! [`MAX_LINE_BYTES`], a reply that was not asked for (a process that floods its output), or a
//! process that stops reading its input ([`MAX_QUEUED_LINES`] lines unread). The process runs
//! in a process group of its own; the whole group (a wrapper script's children, a daemonised
//! grandchild) is killed and the child reaped when the run ends, and at a signal that ends the
//! bench ([`crate::interrupt`]). A wait for a reply ends within 20 ms of SIGINT or SIGTERM.
//!
//! Unlike the built-in controllers this one allocates every period (a line out, a line in).

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;

use super::kind::{BuildError, ConfigError, ControllerKind, ControllerTable};
use super::{ControlError, Controller, ControllerContext, Internals};
use crate::model::{Chain, ModelData};
use crate::path::{PathDynamics, PathMap};
use crate::plan::Plan;

/// Default per-period timeout, s (`timeout_s`).
pub const DEFAULT_TIMEOUT_S: f64 = 1.0;
/// Default timeout of the first reply, s (`startup_timeout_s`): covers the interpreter's start.
pub const DEFAULT_STARTUP_TIMEOUT_S: f64 = 10.0;
/// Points of the path in the set-up line.
pub const PATH_POINTS: usize = 1000;
/// The protocol's name and version, the set-up line's `protocol`.
pub const PROTOCOL: &str = "pathtrack-controller/1";
/// Longest reply line, bytes (1 MiB): a longer one (an endless line) ends the run `fault`.
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// Most lines queued for a process that does not read its input, before the run ends `fault`.
pub const MAX_QUEUED_LINES: usize = 64;
/// Shortest `timeout_s` / `startup_timeout_s`, s.
pub const MIN_TIMEOUT_S: f64 = 1e-3;
/// How often a wait for a reply looks for SIGINT / SIGTERM.
const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Whether a config value can go to the process as JSON as it is: `Err((path within the value,
/// why))` for a NaN or infinite float or a TOML datetime, which JSON cannot hold.
fn json_safe(v: &toml::Value) -> Result<(), (String, String)> {
    match v {
        toml::Value::Float(f) if !f.is_finite() => Err((
            String::new(),
            format!("{f} cannot be sent to the process: JSON has no NaN or infinity (it would arrive as null)"),
        )),
        toml::Value::Datetime(d) => Err((
            String::new(),
            format!("the datetime {d} cannot be sent to the process: JSON has no datetime (give it as a string)"),
        )),
        toml::Value::Array(a) => a.iter().enumerate().try_for_each(|(i, x)| {
            json_safe(x).map_err(|(p, why)| (format!("[{i}]{p}"), why))
        }),
        toml::Value::Table(t) => t.iter().try_for_each(|(k, x)| {
            json_safe(x).map_err(|(p, why)| (format!(".{k}{p}"), why))
        }),
        _ => Ok(()),
    }
}

/// A process controller's table: `command`, `working_dir`, `timeout_s`, `startup_timeout_s`;
/// every other key goes to the process as `config` (its own gains: the process validates
/// them).
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessConfig {
    /// Program and arguments.
    pub command: Vec<String>,
    /// Working directory: `working_dir` (relative to the scenario file's folder), by default
    /// that folder.
    pub cwd: PathBuf,
    pub timeout: Duration,
    pub startup_timeout: Duration,
    /// The table's other keys, as JSON.
    pub config: serde_json::Value,
}

/// `kind = "process"`.
pub struct ProcessKind;

impl ControllerKind for ProcessKind {
    type Config = ProcessConfig;
    fn kind(&self) -> &'static str {
        "process"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<ProcessConfig, ConfigError> {
        let command = match t.strings("command")? {
            Some(c) if !c.is_empty() && !c[0].is_empty() => c,
            _ => {
                return Err(t.error(
                    "command",
                    "a process controller needs command = [\"program\", \"arg\", ..], e.g. \
                     [\"python3\", \"controllers/pd.py\"]",
                ))
            }
        };
        let secs = |t: &mut ControllerTable, key: &str, default: f64| {
            let v = t.positive(key)?.unwrap_or(default);
            if !(MIN_TIMEOUT_S..=3600.0).contains(&v) {
                return Err(t.error(
                    key,
                    format!("{v:e} s must be between {MIN_TIMEOUT_S} and 3600"),
                ));
            }
            Ok::<_, ConfigError>(Duration::from_secs_f64(v))
        };
        let timeout = secs(t, "timeout_s", DEFAULT_TIMEOUT_S)?;
        let startup_timeout = secs(t, "startup_timeout_s", DEFAULT_STARTUP_TIMEOUT_S)?;
        let base = match t.base_dir() {
            b if b.as_os_str().is_empty() => PathBuf::from("."),
            b => b.to_path_buf(),
        };
        let cwd = match t.string("working_dir")? {
            None => base,
            Some(d) if d.is_empty() => return Err(t.error("working_dir", "is empty")),
            Some(d) => base.join(d),
        };
        if !cwd.is_dir() {
            return Err(t.error(
                "working_dir",
                format!("{} is not a directory", cwd.display()),
            ));
        }
        // A program that cannot start is an input error before any run (of `run`, `check`,
        // `sweep` or `montecarlo`), not a fault of every run.
        startable(&command[0], &cwd).map_err(|why| {
            t.error(
                "command",
                format!("{command:?} does not start in {}: {why}", cwd.display()),
            )
        })?;
        // JSON has no NaN, no infinity and no datetime: serde_json would send `null` and a
        // `{"$__toml_private_datetime": …}` map without a word (issue 39 item 15).
        let unread = t.unread();
        for (k, v) in &unread {
            json_safe(v).map_err(|why| t.error(&format!("{k}{}", why.0), why.1))?;
        }
        let config = serde_json::to_value(unread)
            .map_err(|e| t.error("config", format!("cannot be sent as JSON: {e}")))?;
        Ok(ProcessConfig {
            command,
            cwd,
            timeout,
            startup_timeout,
            config,
        })
    }
    fn build(
        &self,
        name: &str,
        config: &ProcessConfig,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        Ok(Box::new(ProcessController::new(name, ctx, config.clone())?))
    }
}

/// Whether `program` names an executable file: a path with a `/` relative to `cwd` (the
/// child's working directory), else a file on `PATH` (as `execvp` looks for it).
fn startable(program: &str, cwd: &Path) -> Result<(), String> {
    use std::os::unix::fs::PermissionsExt;
    let executable = |p: &Path| {
        std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    if program.contains('/') {
        let p = cwd.join(program);
        return if executable(&p) {
            Ok(())
        } else if p.exists() {
            Err(format!("{} is not an executable file", p.display()))
        } else {
            Err(format!("{} does not exist", p.display()))
        };
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    if std::env::split_paths(&path).any(|d| executable(&cwd.join(d).join(program))) {
        Ok(())
    } else {
        Err(format!("'{program}' is not an executable file on PATH"))
    }
}

/// The set-up line: everything the process may know, nothing of the plant.
#[derive(Debug, Clone, Serialize)]
pub struct Setup {
    pub protocol: &'static str,
    /// The controller's name in the scenario.
    pub name: String,
    /// Movable joints, base to tip.
    pub joints: Vec<String>,
    /// `|τ_i| ≤ effort_limits[i]`, N·m (N for prismatic joints).
    pub effort_limits: Vec<f64>,
    /// s.
    pub control_period: f64,
    pub path: SetupPath,
    pub plan: SetupPlan,
    /// The arm's analytic parameters from the URDF, without `<dynamics>`.
    pub arm: SetupArm,
    /// The controller table's other keys.
    pub config: serde_json::Value,
}

#[derive(Debug, Clone, Serialize)]
pub struct SetupPath {
    pub description: String,
    /// Path coordinates: n − 1 normal ones, then s.
    pub dim: usize,
    /// `[s0, sf]`.
    pub s_range: [f64; 2],
    /// The normal coordinates of the desired path (x_d).
    pub x_d: Vec<f64>,
    /// Length, m.
    pub length: f64,
    /// Task-space points `[x, y, z]` along the desired path, m, uniform in s.
    pub points: Vec<[f64; 3]>,
}

/// The plan at its nodes.
#[derive(Debug, Clone, Serialize)]
pub struct SetupPlan {
    pub duration: f64,
    pub torque_margin: f64,
    /// s at the nodes.
    pub s: Vec<f64>,
    /// Nominal time at the nodes, s.
    pub t: Vec<f64>,
    /// ṡ_n(s) at the nodes.
    pub sdot: Vec<f64>,
    /// s̈_n(s) at the nodes.
    pub sddot: Vec<f64>,
    /// θ(s) at the nodes (n values each), rad or m.
    pub q: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SetupArm {
    pub name: String,
    pub root_link: String,
    pub joints: Vec<SetupJoint>,
    pub tip: SetupTip,
}

#[derive(Debug, Clone, Serialize)]
pub struct SetupJoint {
    pub name: String,
    /// `revolute`, `continuous` or `prismatic`.
    pub kind: String,
    /// Pose of the joint frame in the previous body's frame at zero position: translation (m)
    /// and unit quaternion `[x, y, z, w]`.
    pub origin_xyz: [f64; 3],
    pub origin_quat: [f64; 4],
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    pub effort: f64,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    /// The body the joint moves: kg, centre of mass (m) and inertia about it (kg·m², row
    /// major), in the body frame.
    pub mass: f64,
    pub com: [f64; 3],
    pub inertia: [[f64; 3]; 3],
}

#[derive(Debug, Clone, Serialize)]
pub struct SetupTip {
    pub link: String,
    /// Index of the joint whose body carries the tip (`null`: the base).
    pub body: Option<usize>,
    pub offset_xyz: [f64; 3],
    pub offset_quat: [f64; 4],
}

fn quat(q: &nalgebra::UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

impl Setup {
    /// The set-up of controller `name` in a context.
    pub fn new(
        name: &str,
        chain: &Chain,
        ctx: &ControllerContext,
        config: serde_json::Value,
    ) -> Self {
        let path: &dyn PathMap = ctx.path.as_ref();
        let plan: &Plan = &ctx.plan;
        let n = chain.dof();
        let (s0, sf) = path.s_range();
        let mut data = ModelData::new(chain);
        crate::model::kinematics::forward_kinematics(chain, &mut data, &plan.theta[0][..n]);
        let z = data.tip.z;
        let joints = chain
            .joints
            .iter()
            .zip(&chain.bodies)
            .map(|(j, b)| SetupJoint {
                name: j.name.clone(),
                kind: format!("{:?}", j.kind).to_lowercase(),
                origin_xyz: j.origin.translation.vector.into(),
                origin_quat: quat(&j.origin.rotation),
                axis: [j.axis.x, j.axis.y, j.axis.z],
                effort: j.effort,
                lower: j.lower,
                upper: j.upper,
                velocity: j.velocity,
                mass: b.mass,
                com: b.com.into(),
                inertia: b.inertia.transpose().into(),
            })
            .collect();
        Setup {
            protocol: PROTOCOL,
            name: name.to_string(),
            joints: chain.joints.iter().map(|j| j.name.clone()).collect(),
            effort_limits: chain.effort_limits(),
            control_period: ctx.control_period,
            path: SetupPath {
                description: path.describe(),
                dim: path.dim(),
                s_range: [s0, sf],
                x_d: path.x_d().to_vec(),
                length: path.length(),
                points: path.polyline(PATH_POINTS, z),
            },
            plan: SetupPlan {
                duration: plan.duration,
                torque_margin: plan.torque_margin,
                s: plan.s.clone(),
                t: plan.t.clone(),
                sdot: plan.s.iter().map(|&s| plan.sdot(s)).collect(),
                sddot: plan.s.iter().map(|&s| plan.sddot(s)).collect(),
                q: plan.theta.iter().map(|th| th[..n].to_vec()).collect(),
            },
            arm: SetupArm {
                name: chain.name.clone(),
                root_link: chain.root_link.clone(),
                joints,
                tip: SetupTip {
                    link: chain.tip.link.clone(),
                    body: chain.tip.body,
                    offset_xyz: chain.tip.offset.translation.vector.into(),
                    offset_quat: quat(&chain.tip.offset.rotation),
                },
            },
            config,
        }
    }
}

/// One line from the child, or why there is none.
type Line = Result<String, String>;

/// A started child: its stdin, a channel of its stdout lines, the tail of its stderr.
struct Running {
    child: Child,
    /// The child's process group (its pid), killed whole when the run ends.
    group: i32,
    /// Registers the group with the signal handler while the child runs.
    _registered: crate::interrupt::GroupGuard,
    /// Lines to write, by a writer thread: a child that does not read its stdin can fill the
    /// pipe, and the bench must not block on it (at most [`MAX_QUEUED_LINES`] wait).
    stdin: Option<SyncSender<String>>,
    lines: Receiver<Line>,
    stderr: Arc<Mutex<String>>,
}

/// One line of at most `max` bytes (its newline dropped); `Err` at the end of the output, for a
/// longer line, or for one that is not UTF-8.
fn read_bounded_line(r: &mut impl BufRead, max: usize) -> Line {
    let mut buf = Vec::new();
    match r.by_ref().take(max as u64 + 1).read_until(b'\n', &mut buf) {
        Ok(0) => Err("end of output".to_string()),
        Ok(_) if buf.last() != Some(&b'\n') && buf.len() > max => Err(format!(
            "a reply line longer than {max} bytes (no newline within them)"
        )),
        Ok(_) => String::from_utf8(buf).map_err(|_| "a reply line that is not UTF-8".to_string()),
        Err(e) => Err(format!("unreadable output: {e}")),
    }
}

impl Running {
    fn start(config: &ProcessConfig) -> std::io::Result<Self> {
        let mut child = Command::new(&config.command[0])
            .args(&config.command[1..])
            .current_dir(&config.cwd)
            .process_group(0)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()?;
        let group = child.id() as i32;
        let registered = crate::interrupt::GroupGuard::register(group);
        let stdout = child.stdout.take().expect("piped stdout");
        let mut stderr_pipe = child.stderr.take().expect("piped stderr");
        // Bounded: a process that floods its output blocks on its pipe instead of filling the
        // bench's memory.
        let (tx, lines) = mpsc::sync_channel(4);
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let msg = read_bounded_line(&mut r, MAX_LINE_BYTES);
                let end = msg.is_err();
                if tx.send(msg).is_err() || end {
                    break;
                }
            }
        });
        let stderr = Arc::new(Mutex::new(String::new()));
        let tail = stderr.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(k) = stderr_pipe.read(&mut buf) {
                if k == 0 {
                    break;
                }
                let mut t = tail.lock().unwrap_or_else(|e| e.into_inner());
                t.push_str(&String::from_utf8_lossy(&buf[..k]));
                if t.len() > 8192 {
                    let cut = t.len() - 4096;
                    let cut = (cut..t.len()).find(|&i| t.is_char_boundary(i)).unwrap_or(0);
                    t.drain(..cut);
                }
            }
        });
        let pipe = child.stdin.take().expect("piped stdin");
        let (stdin, to_write) = mpsc::sync_channel::<String>(MAX_QUEUED_LINES);
        std::thread::spawn(move || write_lines(pipe, to_write));
        Ok(Running {
            child,
            group,
            _registered: registered,
            stdin: Some(stdin),
            lines,
            stderr,
        })
    }

    /// Queues a line for the child's stdin (a newline is added). Fails once the writer has
    /// stopped (the child closed its stdin), or when [`MAX_QUEUED_LINES`] lines wait unread.
    fn write_line(&mut self, line: &str) -> std::io::Result<()> {
        self.stdin
            .as_ref()
            .ok_or_else(|| std::io::Error::other("stdin closed"))?
            .try_send(line.to_string())
            .map_err(|e| match e {
                TrySendError::Full(_) => std::io::Error::other(format!(
                    "it does not read its input ({MAX_QUEUED_LINES} lines unread)"
                )),
                TrySendError::Disconnected(_) => std::io::Error::other("its stdin is closed"),
            })
    }

    /// Kills the child's whole process group (its own children too).
    fn kill_group(&mut self) {
        // SAFETY: kill(2) on the group the child leads (created at spawn, process_group(0)).
        unsafe {
            libc::kill(-self.group, libc::SIGKILL);
        }
        let _ = self.child.kill();
    }

    /// How the child ended (waiting up to 0.5 s for it, then killing it), and its last stderr
    /// line.
    fn ended(&mut self) -> String {
        let deadline = Instant::now() + Duration::from_millis(500);
        let status = loop {
            match self.child.try_wait() {
                Ok(Some(s)) => break s.to_string(),
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(5))
                }
                _ => {
                    self.kill_group();
                    break match self.child.wait() {
                        Ok(s) => format!("killed after closing its output ({s})"),
                        Err(e) => format!("unknown status ({e})"),
                    };
                }
            }
        };
        // Give the stderr reader a moment to drain.
        std::thread::sleep(Duration::from_millis(20));
        let tail = self.stderr.lock().unwrap_or_else(|e| e.into_inner());
        match tail.lines().rev().find(|l| !l.trim().is_empty()) {
            Some(l) => {
                let l = l.trim();
                let mut shown: String = l.chars().take(200).flat_map(char::escape_debug).collect();
                if l.chars().count() > 200 {
                    shown.push('…');
                }
                format!("{status}; stderr: {shown}")
            }
            None => status,
        }
    }

    /// The next reply line within `timeout`, waking every [`SIGNAL_POLL`] to look for SIGINT /
    /// SIGTERM (the wait then ends at once, as the closed loop's does).
    fn recv(&self, timeout: Duration) -> Result<Line, Waited> {
        let deadline = Instant::now() + timeout;
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Err(Waited::Timeout);
            }
            match self.lines.recv_timeout((deadline - now).min(SIGNAL_POLL)) {
                Ok(line) => return Ok(line),
                Err(RecvTimeoutError::Disconnected) => return Err(Waited::Closed),
                Err(RecvTimeoutError::Timeout) => {
                    if let Some(sig) = crate::interrupt::requested() {
                        return Err(Waited::Interrupted(sig.name()));
                    }
                }
            }
        }
    }
}

/// Why no reply line came.
enum Waited {
    Timeout,
    Closed,
    Interrupted(&'static str),
}

/// The writer thread: each queued line to the child's stdin, until the queue closes (then
/// stdin closes) or the pipe breaks.
fn write_lines(mut pipe: ChildStdin, lines: Receiver<String>) {
    for line in lines {
        let ok = pipe
            .write_all(line.as_bytes())
            .and_then(|_| pipe.write_all(b"\n"))
            .and_then(|_| pipe.flush());
        if ok.is_err() {
            break;
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.stdin = None;
        self.kill_group();
        let _ = self.child.wait();
    }
}

/// A controller in another process (see the module docs).
pub struct ProcessController {
    name: String,
    config: ProcessConfig,
    setup: String,
    n: usize,
    running: Option<Running>,
    /// An error of the start, reported at the first step.
    pending: Option<String>,
    /// Replies read in this run (reply k answers the state of period k − 1).
    replies: usize,
    out: String,
    // The bench's own path-coordinate measurement, for the recordings' internals.
    chain: Chain,
    data: ModelData,
    dynm: PathDynamics,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    limits: Vec<f64>,
    s_prev: f64,
}

#[derive(Serialize)]
struct State<'a> {
    t: f64,
    q: &'a [f64],
    qd: &'a [f64],
}

impl ProcessController {
    /// Starts the process and writes the set-up line. A command that cannot be started is an
    /// error on `command`; a process that dies at once faults at the first period.
    pub fn new(
        name: &str,
        ctx: &ControllerContext,
        config: ProcessConfig,
    ) -> Result<Self, BuildError> {
        let chain = ctx.chain();
        let n = chain.dof();
        let setup = Setup::new(name, &chain, ctx, config.config.clone());
        let setup = serde_json::to_string(&setup)
            .map_err(|e| ConfigError::new("config", format!("cannot be sent as JSON: {e}")))?;
        let mut c = ProcessController {
            name: name.to_string(),
            setup,
            n,
            running: None,
            pending: None,
            replies: 0,
            out: String::new(),
            data: ModelData::new(&chain),
            limits: chain.effort_limits(),
            chain,
            dynm: PathDynamics::new(n),
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            s_prev: ctx.path.s_range().0,
            config,
        };
        c.start().map_err(|e| {
            ConfigError::new(
                "command",
                format!(
                    "{:?} does not start in {}: {e}",
                    c.config.command,
                    c.config.cwd.display()
                ),
            )
        })?;
        Ok(c)
    }

    fn start(&mut self) -> std::io::Result<()> {
        self.running = None;
        self.replies = 0;
        self.pending = None;
        let mut r = Running::start(&self.config)?;
        if let Err(e) = r.write_line(&self.setup) {
            self.pending = Some(format!(
                "the process did not take the set-up line ({e}): {}",
                r.ended()
            ));
        }
        self.running = Some(r);
        Ok(())
    }

    fn fail(&mut self, why: String) -> ControlError {
        // Stop the child now; the run ends here.
        self.running = None;
        ControlError::Process(format!("process {:?}: {why}", self.config.command))
    }

    /// The torque of one reply line (`line` numbers the replies from 1).
    fn parse_reply(&self, line: usize, text: &str, tau: &mut [f64]) -> Result<(), String> {
        let shown = || {
            let t = text.trim_end();
            let mut s: String = t.chars().take(80).collect();
            if t.chars().count() > 80 {
                s.push('…');
            }
            format!("{s:?}")
        };
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            let why = if ["NaN", "Infinity"].iter().any(|w| text.contains(w)) {
                "has a non-finite number (NaN and Infinity are not JSON)".to_string()
            } else {
                format!("is not JSON ({e})")
            };
            format!("reply line {line} {why}: {}", shown())
        })?;
        if let Some(e) = v.get("error") {
            return Err(format!(
                "reply line {line}: the controller reports an error: {}",
                e.as_str()
                    .map(String::from)
                    .unwrap_or_else(|| e.to_string())
            ));
        }
        let Some(arr) = v.get("tau").and_then(|t| t.as_array()) else {
            return Err(format!(
                "reply line {line} has no \"tau\" array: {}",
                shown()
            ));
        };
        if arr.len() != self.n {
            return Err(format!(
                "reply line {line}: \"tau\" has {} values, needs {} (one per joint): {}",
                arr.len(),
                self.n,
                shown()
            ));
        }
        for (i, x) in arr.iter().enumerate() {
            match x.as_f64() {
                Some(f) if f.is_finite() => tau[i] = f,
                _ => {
                    return Err(format!(
                        "reply line {line}: tau[{i}] = {x} is not a finite number: {}",
                        shown()
                    ))
                }
            }
        }
        Ok(())
    }
}

impl Controller for ProcessController {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "process"
    }
    /// Before the first period: nothing (the process was just started). After: the process
    /// is restarted (one process per run).
    fn reset(&mut self) {
        if self.replies > 0 || self.running.is_none() {
            if let Err(e) = self.start() {
                self.pending = Some(format!("does not restart: {e}"));
            }
        }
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
            return Err(self.fail(why));
        }
        let line = self.replies + 1;
        let timeout = if line == 1 {
            self.config.startup_timeout
        } else {
            self.config.timeout
        };
        self.out.clear();
        // Serialising three finite slices cannot fail.
        self.out = serde_json::to_string(&State { t, q, qd }).unwrap_or_default();
        let Some(r) = self.running.as_mut() else {
            return Err(self.fail("is not running".into()));
        };
        // One reply per state line: a line already waiting was not asked for (a process that
        // floods its output would otherwise run on stale replies).
        match r.lines.try_recv() {
            Err(TryRecvError::Empty) => {}
            Ok(Err(end)) => {
                let why = format!("{end} before reply line {line}: {}", r.ended());
                return Err(self.fail(why));
            }
            Ok(Ok(_)) => {
                let why = format!(
                    "wrote a line before state line {line} was sent (one reply per state line); killed"
                );
                return Err(self.fail(why));
            }
            Err(TryRecvError::Disconnected) => {}
        }
        if let Err(e) = r.write_line(&self.out) {
            let why = format!("cannot take line {line} ({e}): {}", r.ended());
            return Err(self.fail(why));
        }
        let text = match r.recv(timeout) {
            Ok(Ok(text)) => text,
            Ok(Err(end)) => {
                let why = format!("{end} before reply line {line}: {}", r.ended());
                return Err(self.fail(why));
            }
            Err(Waited::Closed) => {
                let end = "end of output";
                let why = format!("{end} before reply line {line}: {}", r.ended());
                return Err(self.fail(why));
            }
            Err(Waited::Interrupted(sig)) => {
                let why = format!("interrupted by {sig} while waiting for reply line {line}");
                return Err(self.fail(why));
            }
            Err(Waited::Timeout) => {
                let why = format!(
                    "no reply line {line} within {} s ({}); killed",
                    timeout.as_secs_f64(),
                    if line == 1 {
                        "startup_timeout_s"
                    } else {
                        "timeout_s"
                    }
                );
                return Err(self.fail(why));
            }
        };
        self.replies = line;
        if let Err(why) = self.parse_reply(line, &text, tau) {
            return Err(self.fail(why));
        }
        // The bench's own measurement of where the arm is on the path, for the recordings.
        self.data.update(&self.chain, q, qd);
        *internals = super::measure_on_path(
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
