//! The CI gate: `pathtrack check` over every shipped scenario holds all their `[expect]`
//! bounds (exit code 0).

use crate::common;

use std::process::Command;

#[test]
fn every_shipped_scenario_meets_its_bounds() {
    let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .arg("check")
        .current_dir(common::repo(""))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    assert_eq!(
        out.status.code(),
        Some(0),
        "pathtrack check failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("0 violated"), "{stdout}");
}
