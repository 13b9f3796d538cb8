//! Shared by the recording tests: record a scenario into a temporary directory, and read the
//! two files back with the crates that wrote them (mcap; rerun's own decoder).

#![allow(dead_code)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use pathtrack::bench::prepare;
use pathtrack::record::{FileRecorder, RecordOptions, Recorder, ScenarioInfo, StepRecord};
use pathtrack::scenario::Scenario;
use pathtrack::sim::Metrics;
use pathtrack::sim::ScenarioResult;
use serde_json::Value;

pub fn scenario_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"))
}

/// A scenario of `scenarios/` with dotted-key overrides (e.g. `sim.max_time`).
pub fn scenario(name: &str, overrides: &[(&str, toml::Value)]) -> Scenario {
    let file = scenario_file(name);
    let text = std::fs::read_to_string(&file).unwrap();
    let overrides: Vec<(String, toml::Value)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    Scenario::from_str(&text, &file, file.parent().unwrap(), &overrides).unwrap()
}

/// One step as the loop reported it (what the recording must hold).
#[derive(Debug, Clone)]
pub struct Step {
    pub t: f64,
    pub tau_cmd: Vec<f64>,
    pub tau_applied: Vec<f64>,
    pub normal_error: f64,
}

/// A recorder in front of the file recorder: keeps what it forwards, and can panic inside a
/// run (`panic_at` = (run index, step index)).
pub struct Tap<'a> {
    pub inner: &'a mut dyn Recorder,
    pub runs: Vec<(String, Vec<Step>)>,
    pub panic_at: Option<(usize, usize)>,
    pub panic_in_end_scenario: bool,
}

impl<'a> Tap<'a> {
    pub fn new(inner: &'a mut dyn Recorder) -> Self {
        Tap {
            inner,
            runs: Vec::new(),
            panic_at: None,
            panic_in_end_scenario: false,
        }
    }
}

impl Recorder for Tap<'_> {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        self.inner.begin_scenario(info)
    }
    fn end_scenario(&mut self, result: &ScenarioResult) {
        self.inner.end_scenario(result);
        if self.panic_in_end_scenario {
            panic!("injected panic after the last run");
        }
    }
    fn begin_run(&mut self, controller: &str, kind: &str) {
        self.runs.push((controller.to_string(), Vec::new()));
        self.inner.begin_run(controller, kind)
    }
    fn wants_steps(&self) -> bool {
        self.inner.wants_steps()
    }
    fn step(&mut self, r: &StepRecord) {
        let run = self.runs.len() - 1;
        let k = self.runs[run].1.len();
        if self.panic_at == Some((run, k)) {
            panic!("injected panic at step {k}");
        }
        self.runs[run].1.push(Step {
            t: r.t,
            tau_cmd: r.tau_cmd.to_vec(),
            tau_applied: r.tau_applied.to_vec(),
            normal_error: r.normal_error,
        });
        self.inner.step(r)
    }
    fn end_run(&mut self, metrics: &Metrics) {
        self.inner.end_run(metrics)
    }
}

/// A recording made in a temporary directory.
pub struct Recording {
    pub dir: tempfile::TempDir,
    pub mcap: PathBuf,
    pub rrd: PathBuf,
    pub result: ScenarioResult,
    pub steps: Vec<(String, Vec<Step>)>,
}

/// Runs `s` into a `FileRecorder` through a [`Tap`] configured by `setup`.
pub fn record(s: &Scenario, setup: impl FnOnce(&mut Tap)) -> Recording {
    let dir = tempfile::tempdir().unwrap();
    let prep = prepare(s).unwrap();
    let mut rec = FileRecorder::create(dir.path(), &s.name, RecordOptions::default()).unwrap();
    let (result, steps) = {
        let mut tap = Tap::new(&mut rec);
        setup(&mut tap);
        let result = prep.run_all(&mut tap).unwrap();
        (result, tap.runs)
    };
    rec.finish().unwrap();
    let (mcap, rrd) = FileRecorder::paths(dir.path(), &s.name);
    Recording {
        dir,
        mcap,
        rrd,
        result,
        steps,
    }
}

/// One message read back.
#[derive(Debug, Clone)]
pub struct Msg {
    pub topic: String,
    pub schema: String,
    pub log_time: u64,
    pub sequence: u32,
    pub json: Value,
}

/// An MCAP file read back.
#[derive(Debug)]
pub struct McapData {
    pub messages: Vec<Msg>,
    /// topic → (schema name, schema encoding, schema JSON, message encoding).
    pub channels: BTreeMap<String, (String, String, Value, String)>,
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    pub has_summary: bool,
}

impl McapData {
    pub fn on(&self, topic: &str) -> Vec<&Msg> {
        self.messages.iter().filter(|m| m.topic == topic).collect()
    }
    pub fn meta(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, m)| m)
    }
}

pub fn read_mcap(path: &Path) -> McapData {
    let bytes = std::fs::read(path).unwrap();
    let mut messages = Vec::new();
    let mut channels = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        channels.entry(m.channel.topic.clone()).or_insert_with(|| {
            (
                schema.name.clone(),
                schema.encoding.clone(),
                serde_json::from_slice(&schema.data).expect("the schema is JSON"),
                m.channel.message_encoding.clone(),
            )
        });
        messages.push(Msg {
            topic: m.channel.topic.clone(),
            schema: schema.name.clone(),
            log_time: m.log_time,
            sequence: m.sequence,
            json: serde_json::from_slice(&m.data).expect("the message is JSON"),
        });
    }
    let mut metadata = Vec::new();
    for r in mcap::read::LinearReader::new(&bytes).unwrap() {
        if let mcap::records::Record::Metadata(m) = r.unwrap() {
            metadata.push((m.name, m.metadata));
        }
    }
    let has_summary = mcap::Summary::read(&bytes).unwrap().is_some();
    McapData {
        messages,
        channels,
        metadata,
        has_summary,
    }
}

/// An .rrd file read back with rerun's decoder.
#[derive(Debug, Default)]
pub struct RrdData {
    /// Entity path → rows (over all chunks of the recording store).
    pub entities: BTreeMap<String, usize>,
    /// Entity path → component names.
    pub components: BTreeMap<String, BTreeSet<String>>,
    pub timelines: BTreeSet<String>,
    pub static_entities: BTreeSet<String>,
    /// Entities of the blueprint store.
    pub blueprint_entities: BTreeSet<String>,
    pub blueprint_activated: bool,
    /// Entity → every f64 scalar value, in row order.
    pub scalars: BTreeMap<String, Vec<f64>>,
    /// Entity → every text (TextLog / TextDocument).
    pub texts: BTreeMap<String, Vec<String>>,
}

pub fn read_rrd(path: &Path) -> RrdData {
    use re_log_encoding::DecoderApp;
    use rerun::log::{Chunk, LogMsg};
    use rerun::StoreKind;

    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut out = RrdData::default();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        match msg.unwrap() {
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                let entity = chunk.entity_path().to_string();
                let entity = entity.trim_start_matches('/').to_string();
                if store.kind() == StoreKind::Blueprint {
                    out.blueprint_entities.insert(entity);
                    continue;
                }
                *out.entities.entry(entity.clone()).or_default() += chunk.num_rows();
                for t in chunk.timelines().keys() {
                    out.timelines.insert(t.to_string());
                }
                if chunk.is_static() {
                    out.static_entities.insert(entity.clone());
                }
                for d in chunk.component_descriptors() {
                    out.components
                        .entry(entity.clone())
                        .or_default()
                        .insert(d.component.to_string());
                    if d.component.as_str() == "Scalars:scalars" {
                        let values = out.scalars.entry(entity.clone()).or_default();
                        for s in chunk.iter_slices::<f64>(d.component) {
                            values.extend_from_slice(s);
                        }
                    }
                    if d.component.as_str() == "TextLog:text"
                        || d.component.as_str() == "TextDocument:text"
                    {
                        let texts = out.texts.entry(entity.clone()).or_default();
                        for s in chunk.iter_slices::<String>(d.component) {
                            for t in s {
                                texts.push(t.as_str().to_string());
                            }
                        }
                    }
                }
            }
            LogMsg::BlueprintActivationCommand(_) => out.blueprint_activated = true,
            LogMsg::SetStoreInfo(_) => {}
        }
    }
    out
}

/// A small JSON-schema check (the subset the recordings use: type, properties, required,
/// items, oneOf of consts, enum, minimum): returns the first violation.
pub fn validate(schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    if let Some(alts) = schema.get("oneOf").and_then(Value::as_array) {
        if !alts.iter().any(|a| match a.get("const") {
            Some(c) => c == v,
            None => validate(a, v, at).is_ok(),
        }) {
            return Err(format!("{at}: {v} matches none of oneOf"));
        }
        return Ok(());
    }
    if let Some(values) = schema.get("enum").and_then(Value::as_array) {
        if !values.contains(v) {
            return Err(format!("{at}: {v} is not one of {values:?}"));
        }
    }
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "boolean" => v.is_boolean(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            "null" => v.is_null(),
            _ => false,
        });
        if !ok {
            return Err(format!("{at}: {v} is not of type {t}"));
        }
    }
    if let (Some(min), Some(x)) = (schema.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < min {
            return Err(format!("{at}: {x} < minimum {min}"));
        }
    }
    if let Some(obj) = v.as_object() {
        if let Some(req) = schema.get("required").and_then(Value::as_array) {
            for r in req.iter().filter_map(Value::as_str) {
                if !obj.contains_key(r) {
                    return Err(format!("{at}: required field '{r}' is missing"));
                }
            }
        }
        if let Some(props) = schema.get("properties").and_then(Value::as_object) {
            for (k, sub) in props {
                if let Some(x) = obj.get(k) {
                    validate(sub, x, &format!("{at}.{k}"))?;
                }
            }
            for k in obj.keys() {
                if !props.contains_key(k) {
                    return Err(format!("{at}: field '{k}' is not in the schema"));
                }
            }
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            validate(items, x, &format!("{at}[{i}]"))?;
        }
    }
    Ok(())
}
