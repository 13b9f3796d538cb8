//! The result of a study (or of one shard of it) as one JSON document: what was studied, the
//! points in index order, and their summary. Merging the shards of a study gives the same
//! document, byte for byte, as running it unsharded.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{Distributions, Sample, Shard, StudyError, Summary, SweepGrid};
use crate::plan::PlanSummary;
use crate::sim::{Metrics, ScenarioResult};

/// The format tag of study files (2: with `bench_version` and `scenario_hash`).
pub const FORMAT: &str = "pathtrack-study/2";

/// The version of the bench that writes (and alone may merge) study files.
pub const BENCH_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The hash a study file carries of its scenario text: FNV-1a, 64 bits, as
/// `fnv1a64:<16 hex digits>` (an identity check, not a cryptographic one).
pub fn scenario_hash(text: &str) -> String {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    h.write(text.as_bytes());
    format!("fnv1a64:{:016x}", h.finish())
}

/// The first key of `given` (a parsed file) that `known` (the same file as the bench writes
/// it) does not have, as a dotted path.
fn unknown_key(given: &serde_json::Value, known: &serde_json::Value, at: &str) -> Option<String> {
    use serde_json::Value as V;
    match (given, known) {
        (V::Object(g), V::Object(k)) => g.iter().find_map(|(key, v)| {
            let path = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            match k.get(key) {
                None => Some(path),
                Some(kv) => unknown_key(v, kv, &path),
            }
        }),
        (V::Array(g), V::Array(k)) => g
            .iter()
            .zip(k)
            .enumerate()
            .find_map(|(i, (a, b))| unknown_key(a, b, &format!("{at}[{i}]"))),
        _ => None,
    }
}

/// Refuses a JSON text with a key twice in one object: a parsed value keeps the last and drops
/// the other without a word (issue 39 item 10).
fn no_duplicate_keys(text: &str) -> Result<(), String> {
    use serde::de::{Deserializer, MapAccess, SeqAccess, Visitor};
    struct Check;
    impl<'de> Deserialize<'de> for Check {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            d.deserialize_any(CheckVisitor)
        }
    }
    struct CheckVisitor;
    impl<'de> Visitor<'de> for CheckVisitor {
        type Value = Check;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("JSON")
        }
        fn visit_bool<E>(self, _: bool) -> Result<Check, E> {
            Ok(Check)
        }
        fn visit_i64<E>(self, _: i64) -> Result<Check, E> {
            Ok(Check)
        }
        fn visit_u64<E>(self, _: u64) -> Result<Check, E> {
            Ok(Check)
        }
        fn visit_f64<E>(self, _: f64) -> Result<Check, E> {
            Ok(Check)
        }
        fn visit_str<E>(self, _: &str) -> Result<Check, E> {
            Ok(Check)
        }
        fn visit_unit<E>(self) -> Result<Check, E> {
            Ok(Check)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Check, A::Error> {
            while a.next_element::<Check>()?.is_some() {}
            Ok(Check)
        }
        fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Check, A::Error> {
            let mut seen = std::collections::HashSet::new();
            while let Some(k) = a.next_key::<String>()? {
                if !seen.insert(k.clone()) {
                    return Err(serde::de::Error::custom(format!(
                        "the key '{}' is given twice in one object (the file was edited)",
                        k.escape_debug()
                    )));
                }
                a.next_value::<Check>()?;
            }
            Ok(Check)
        }
    }
    serde_json::from_str::<Check>(text)
        .map(|_| ())
        .map_err(|e| format!("not a valid study file: {e}"))
}

/// What a study varies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Design {
    /// The cartesian product of scenario keys.
    Sweep { grid: SweepGrid },
    /// Seeded random draws from the `[montecarlo]` distributions.
    MonteCarlo { distributions: Distributions },
}

/// One point of a study (a sweep combination or a Monte Carlo run): one run per controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Index in the study, 0-based.
    pub index: usize,
    /// Sweep: the value of each axis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<f64>,
    /// Monte Carlo: the drawn parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample: Option<Sample>,
    /// One per controller, in scenario order.
    pub runs: Vec<Metrics>,
    /// Monte Carlo: the drawn `[montecarlo.mismatch]` values by scenario key
    /// (`plant.mismatch.mass_scale.link2`), in the ranges' order.
    #[serde(default, skip_serializing_if = "indexmap::IndexMap::is_empty")]
    pub mismatch: indexmap::IndexMap<String, f64>,
}

/// A study's results: the header that identifies the study, its points, their summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyFile {
    /// [`FORMAT`].
    pub format: String,
    /// The bench version that wrote the file ([`BENCH_VERSION`]).
    pub bench_version: String,
    /// [`scenario_hash`] of `scenario_text`.
    pub scenario_hash: String,
    /// The scenario name.
    pub scenario: String,
    /// The scenario file as given on the command line.
    pub scenario_file: String,
    /// Its TOML text (without the study's overrides).
    pub scenario_text: String,
    pub design: Design,
    /// Points in the whole study (all shards).
    pub total_points: usize,
    /// The slice this file holds (`None`: the whole study).
    pub shard: Option<Shard>,
    /// The plan, when the study has one plan (no plan key swept).
    pub plan: Option<PlanSummary>,
    /// `(name, kind)` of each controller, in scenario order.
    pub controllers: Vec<(String, String)>,
    pub summary: Summary,
    pub points: Vec<Point>,
}

impl StudyFile {
    /// Reads a study file.
    pub fn read(path: &Path) -> Result<StudyFile, StudyError> {
        let read = |message: String| StudyError::Read {
            path: path.to_path_buf(),
            message,
        };
        let text = crate::input::read_text(path, crate::input::MAX_STUDY_BYTES).map_err(read)?;
        Self::from_json(&text).map_err(read)
    }

    /// Parses and verifies a study file's text: its format and bench version are this
    /// bench's, it has no key the bench does not write, its scenario hash matches its
    /// scenario text, and its summary is the summary of its points.
    pub fn from_json(text: &str) -> Result<StudyFile, String> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("not a JSON study file: {e}"))?;
        let field = |k: &str| value.get(k).and_then(|v| v.as_str()).unwrap_or("(none)");
        if value.get("format").is_none() {
            return Err(format!(
                "not a pathtrack study file (it has no format, expected {FORMAT})"
            ));
        }
        if field("format") != FORMAT {
            return Err(format!(
                "format: '{}' is not {FORMAT} (a file of another pathtrack version?)",
                field("format")
            ));
        }
        if field("bench_version") != BENCH_VERSION {
            return Err(format!(
                "bench_version: '{}' is not this bench's {BENCH_VERSION}: results of another build do not merge",
                field("bench_version")
            ));
        }
        // From the parsed value itself, not a copy of it (a large file's value is most of the
        // memory a merge takes).
        let file = StudyFile::deserialize(&value)
            .map_err(|e| format!("not a pathtrack study file: {e}"))?;
        if let Some(s) = file.shard {
            // (A shard deserialised from JSON bypasses `--shard`'s parser.)
            if s.n == 0 || s.n > 1_000_000 || s.k == 0 || s.k > s.n {
                return Err(format!(
                    "shard: {{\"k\": {}, \"n\": {}}} is not a shard (1 ≤ k ≤ n ≤ 1000000)",
                    s.k, s.n
                ));
            }
        }
        let known = serde_json::to_value(&file).map_err(|e| e.to_string())?;
        if let Some(key) = unknown_key(&value, &known, "") {
            return Err(format!("{key}: unknown key"));
        }
        let hash = scenario_hash(&file.scenario_text);
        if file.scenario_hash != hash {
            return Err(format!(
                "scenario_hash: '{}' is not the hash of its scenario_text ({hash}): the file was edited",
                file.scenario_hash
            ));
        }
        no_duplicate_keys(text)?;
        file.verify_points()?;
        let summary = Summary::of(&file.controllers, &file.points);
        if serde_json::to_value(&summary).ok() != serde_json::to_value(&file.summary).ok() {
            return Err("summary: does not match the file's own runs (the file was edited)".into());
        }
        Ok(file)
    }

    /// Each point is what the study makes at its index (issue 39 item 10): a sweep point's
    /// values are the grid's at that index, a Monte Carlo point's draws are those of
    /// `(seed, index)` (its sample and its mismatch), and its runs are of the study's
    /// controllers in order; the scenario's name is its text's. A forged or edited point (a
    /// renamed link, another seed) is refused rather than merged into a worst case that cannot
    /// replay.
    fn verify_points(&self) -> Result<(), String> {
        let doc: toml::Table = toml::from_str(&self.scenario_text)
            .map_err(|e| format!("scenario_text: is not a scenario ({})", e.message()))?;
        let name = match doc.get("name") {
            Some(toml::Value::String(n)) => Some(n.as_str()),
            _ => None,
        };
        let stem = Path::new(&self.scenario_file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned());
        if name.map_or(stem.as_deref() != Some(self.scenario.as_str()), |n| {
            n != self.scenario
        }) {
            return Err(format!(
                "scenario: '{}' is not the name of its scenario_text ('{}'): the file was edited",
                self.scenario.escape_debug(),
                name.map(str::to_string)
                    .or(stem)
                    .unwrap_or_default()
                    .escape_debug()
            ));
        }
        for p in &self.points {
            let at = |what: &str| format!("points: point {} {what} (the file was edited)", p.index);
            if p.index >= self.total_points {
                return Err(format!(
                    "points: point {} is outside the study's {} points",
                    p.index, self.total_points
                ));
            }
            if let Some(sh) = self.shard {
                if p.index % sh.n != sh.k - 1 {
                    return Err(at(&format!("is not a point of shard {sh}")));
                }
            }
            let names: Vec<&str> = p.runs.iter().map(|m| m.controller.as_str()).collect();
            let want: Vec<&str> = self.controllers.iter().map(|(n, _)| n.as_str()).collect();
            if names != want {
                return Err(at(&format!(
                    "has runs of {names:?}, not of the study's controllers {want:?}"
                )));
            }
            match &self.design {
                Design::Sweep { grid } => {
                    if p.values != grid.values(p.index) || p.sample.is_some() {
                        return Err(at("does not hold the sweep grid's values at its index"));
                    }
                }
                Design::MonteCarlo { distributions: d } => {
                    if p.sample != Some(Sample::draw(d, p.index)) {
                        return Err(at(&format!(
                            "does not hold the draw of seed {} at its index",
                            d.seed
                        )));
                    }
                    if p.mismatch
                        != super::mismatch_sample::draw_mismatch(&d.mismatch, d.seed, p.index)
                        || !p.values.is_empty()
                    {
                        return Err(at(&format!(
                            "does not hold the mismatch draw of seed {} at its index",
                            d.seed
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// The JSON text (pretty, with a final newline).
    pub fn to_json(&self) -> Result<String, StudyError> {
        let mut s =
            serde_json::to_string_pretty(self).map_err(|e| StudyError::write("<json>", e))?;
        s.push('\n');
        Ok(s)
    }

    /// Writes the JSON text to `path`.
    pub fn write(&self, path: &Path) -> Result<(), StudyError> {
        std::fs::write(path, self.to_json()?).map_err(|e| StudyError::write(path, e))
    }

    /// The points as scenario results (for `[expect]` checks), one per point.
    pub fn results(&self, plan: &PlanSummary) -> Vec<ScenarioResult> {
        self.points
            .iter()
            .map(|p| ScenarioResult {
                scenario: self.scenario.clone(),
                plan: plan.clone(),
                runs: p.runs.clone(),
            })
            .collect()
    }

    /// Combines the shard files of one study into the whole study. The shards must share the
    /// header (scenario text, design, controllers, shard count) and together hold every point
    /// exactly once; the summary is recomputed from the merged points.
    pub fn merge(files: Vec<(String, StudyFile)>) -> Result<StudyFile, StudyError> {
        let single = files.len() == 1;
        let mut it = files.into_iter();
        let Some((first_name, first)) = it.next() else {
            return Err(StudyError::Merge {
                file: "-".into(),
                message: "no shard files given".into(),
            });
        };
        let mut points: BTreeMap<usize, (String, Point)> = BTreeMap::new();
        let mut shards_seen = Vec::new();
        let mut head = first.clone();
        head.points.clear();
        let mut add = |name: &str, f: StudyFile| -> Result<(), StudyError> {
            let err = |message: String| StudyError::Merge {
                file: name.to_string(),
                message,
            };
            let same = f.scenario_hash == first.scenario_hash
                && f.bench_version == first.bench_version
                && f.scenario_text == first.scenario_text
                && f.design == first.design
                && f.total_points == first.total_points
                && f.controllers == first.controllers
                && f.plan == first.plan;
            if !same {
                return Err(err(format!(
                    "is not a shard of the same study as {first_name} (scenario, design or controllers differ)"
                )));
            }
            match (f.shard, first.shard) {
                // One whole study: merging it gives itself.
                (None, None) if single => {}
                (None, None) => {
                    return Err(err(format!(
                        "is a whole study (unsharded), like {first_name}: only shards of one study merge"
                    )))
                }
                (Some(a), Some(b)) if a.n == b.n => {
                    if shards_seen.contains(&a.k) {
                        return Err(err(format!("shard {a} is given twice")));
                    }
                    shards_seen.push(a.k);
                }
                (a, b) => {
                    let show = |s: Option<Shard>| s.map_or("unsharded".into(), |s| s.to_string());
                    return Err(err(format!(
                        "shard {} does not fit with shard {} of {first_name}",
                        show(a),
                        show(b)
                    )));
                }
            }
            for p in f.points {
                if p.index >= f.total_points {
                    return Err(err(format!(
                        "point {} is outside the study's {} points",
                        p.index, f.total_points
                    )));
                }
                if let Some((other, _)) = points.get(&p.index) {
                    return Err(err(format!("point {} is also in {other}", p.index)));
                }
                points.insert(p.index, (name.to_string(), p));
            }
            Ok(())
        };
        add(&first_name, first.clone())?;
        for (name, f) in it {
            add(&name, f)?;
        }
        if let Some(missing) = (0..head.total_points).find(|i| !points.contains_key(i)) {
            let n = head.shard.map_or(1, |s| s.n);
            return Err(StudyError::Merge {
                file: first_name,
                message: format!(
                    "point {missing} is in none of the files (shard {}/{n} is missing)",
                    missing % n + 1
                ),
            });
        }
        head.shard = None;
        head.points = points.into_values().map(|(_, p)| p).collect();
        head.summary = Summary::of(&head.controllers, &head.points);
        Ok(head)
    }
}

#[cfg(test)]
mod tests {
    /// The digest is FNV-1a 64 (the published test vectors), as study files written before the
    /// `fnv` crate carried it.
    #[test]
    fn the_scenario_hash_is_fnv1a_64() {
        assert_eq!(super::scenario_hash(""), "fnv1a64:cbf29ce484222325");
        assert_eq!(super::scenario_hash("a"), "fnv1a64:af63dc4c8601ec8c");
        assert_eq!(super::scenario_hash("foobar"), "fnv1a64:85944171f73967e8");
    }
}
