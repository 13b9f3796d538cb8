//! The worst run of a Monte Carlo study as a scenario file of its own: the study's draws
//! written in as plain values, so `pathtrack run` replays exactly that run.

use std::path::{Path, PathBuf};

use super::{Design, StudyError, StudyFile};
use crate::scenario::{set_dotted, Scenario};

/// The replayable scenario of the worst run of `controller` (largest maximum normal error),
/// or `None` for a sweep or a controller without runs. The text is the study's scenario with
/// the run's friction, payload, offset, noise and noise seed written in, `[montecarlo]` and
/// `[expect]` removed (they describe the distribution, not this run), and the URDF path made
/// absolute so the file replays from any directory.
pub fn worst_case(study: &StudyFile, controller: &str) -> Option<Result<String, StudyError>> {
    let Design::MonteCarlo { distributions } = &study.design else {
        return None;
    };
    let c = study
        .summary
        .controllers
        .iter()
        .find(|c| c.controller == controller)?;
    let worst = c.worst.as_ref()?;
    let point = study.points.iter().find(|p| p.index == worst.index)?;
    let sample = point.sample?;
    Some((|| {
        let file = Path::new(&study.scenario_file);
        let base = Scenario::from_str(
            &study.scenario_text,
            file,
            file.parent().unwrap_or(Path::new(".")),
            &[],
        )?;
        let mut doc: toml::Table = toml::from_str(&study.scenario_text).map_err(|e| {
            crate::scenario::ScenarioError::from_toml(file, &study.scenario_text, &e)
        })?;
        let bad = |m: String| StudyError::Option {
            option: "worst case",
            message: m,
        };
        doc.remove("montecarlo");
        doc.remove("expect");
        // Within the scenario names' limit (the scenario's part cut, on a character boundary).
        let tail = format!("_worst_{controller}_run{}", worst.index);
        let mut head = study.scenario.as_str();
        while head.len() + tail.len() > crate::scenario::MAX_NAME_BYTES {
            let mut cut = head.len() - 1;
            while !head.is_char_boundary(cut) {
                cut -= 1;
            }
            head = &head[..cut];
        }
        let name = format!("{head}{tail}");
        doc.insert("name".into(), toml::Value::String(name.clone()));
        if let crate::scenario::UrdfInput::File(p) = &base.urdf {
            let abs = std::fs::canonicalize(p).unwrap_or_else(|_| PathBuf::from(p));
            set_dotted(
                &mut doc,
                "robot.urdf",
                toml::Value::String(abs.display().to_string()),
            )
            .map_err(bad)?;
        }
        // The points file and the process controllers' working directories resolved too, so
        // the replay finds them from the report folder (a relative `command` runs there).
        let dir = match file.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let absolute = |p: PathBuf| std::fs::canonicalize(&p).unwrap_or(p);
        let points_file = doc
            .get("path")
            .and_then(|p| p.get("points_file"))
            .and_then(|v| v.as_str())
            .map(|f| absolute(dir.join(f)));
        if let Some(f) = points_file {
            set_dotted(
                &mut doc,
                "path.points_file",
                toml::Value::String(f.display().to_string()),
            )
            .map_err(bad)?;
        }
        if let Some(toml::Value::Table(controllers)) = doc.get_mut("controller") {
            for (_, c) in controllers.iter_mut() {
                let toml::Value::Table(t) = c else { continue };
                if t.get("kind").and_then(|k| k.as_str()) != Some("process") {
                    continue;
                }
                let wd = match t.get("working_dir").and_then(|d| d.as_str()) {
                    Some(d) => dir.join(d),
                    None => dir.clone(),
                };
                t.insert(
                    "working_dir".into(),
                    toml::Value::String(absolute(wd).display().to_string()),
                );
            }
        }
        if !base.package_paths.is_empty() {
            // Resolved here, so the replay finds the meshes wherever it is written.
            let mut table = toml::Table::new();
            for (name, dir) in base.package_paths.iter().rev() {
                let abs = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
                table.insert(name.clone(), toml::Value::String(abs.display().to_string()));
            }
            set_dotted(&mut doc, "robot.package_paths", toml::Value::Table(table)).map_err(bad)?;
        }
        for (k, v) in sample.overrides(&base.normal_offset) {
            set_dotted(&mut doc, &k, v).map_err(bad)?;
        }
        for (k, v) in &point.mismatch {
            set_dotted(&mut doc, k, toml::Value::Float(*v)).map_err(bad)?;
        }
        let body = toml::to_string(&doc).map_err(|e| bad(e.to_string()))?;
        let err = worst
            .max_normal_error_m
            .map_or("no finite error".into(), |e| format!("{:.4} mm", e * 1e3));
        let header = format!(
            "# The worst run of `{controller}` in a Monte Carlo of {runs} runs of {file} \
             (seed {seed}): run {index}, max normal error {err}, {status} ({reason}).\n\
             # Replay: pathtrack run <this file>\n",
            runs = distributions.runs,
            file = study.scenario_file,
            seed = distributions.seed,
            index = worst.index,
            status = worst.status.as_str(),
            reason = worst.reason,
        );
        let text = format!("{header}{body}");
        // It must load as a scenario of its own.
        Scenario::from_str(
            &text,
            Path::new(&format!("{name}.toml")),
            Path::new("."),
            &[],
        )?;
        Ok(text)
    })())
}
