//! The golden figures (issue 39, "bounds are snapshots"): every shipped scenario's `run --json`,
//! byte for byte, against `tests/golden/<name>.json`. A scenario's `[expect]` bounds state what
//! the bench promises; this test catches any change in any figure, however small. After a
//! change that is meant to move figures, review the differences and bless the new figures:
//!
//! ```text
//! PATHTRACK_BLESS=1 cargo test --release --test suite golden_figures
//! git diff tests/golden/
//! ```

use std::process::Command;

use crate::common::repo;

#[test]
fn every_shipped_scenario_computes_its_golden_figures() {
    let bless = std::env::var_os("PATHTRACK_BLESS").is_some();
    let mut files: Vec<_> = std::fs::read_dir(repo("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "{files:?}");
    // Two at a time (the runs are single-threaded).
    let results: Vec<(String, Vec<u8>, String)> = std::thread::scope(|scope| {
        let chunks: Vec<Vec<std::path::PathBuf>> = files
            .chunks(files.len().div_ceil(2))
            .map(|c| c.to_vec())
            .collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|f| {
                            let rel = f.strip_prefix(repo("")).unwrap();
                            let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
                                .args(["run", rel.to_str().unwrap(), "--no-record", "--json"])
                                .current_dir(repo(""))
                                .output()
                                .unwrap();
                            assert!(
                                out.status.success(),
                                "{}: {}",
                                rel.display(),
                                String::from_utf8_lossy(&out.stderr)
                            );
                            let name = f.file_stem().unwrap().to_string_lossy().into_owned();
                            (
                                name,
                                out.stdout,
                                String::from_utf8_lossy(&out.stderr).into_owned(),
                            )
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    let mut changed = Vec::new();
    for (name, json, _) in &results {
        let golden = repo(&format!("tests/golden/{name}.json"));
        if bless {
            std::fs::write(&golden, json).unwrap();
            continue;
        }
        match std::fs::read(&golden) {
            Ok(g) if g == *json => {}
            Ok(_) => changed.push(format!("{name}: figures differ from {}", golden.display())),
            Err(_) => changed.push(format!("{name}: no golden file {}", golden.display())),
        }
    }
    assert!(
        changed.is_empty(),
        "{} of {} scenarios changed (review, then bless with PATHTRACK_BLESS=1):\n{}",
        changed.len(),
        results.len(),
        changed.join("\n")
    );
}
