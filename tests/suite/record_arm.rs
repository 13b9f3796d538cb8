//! How the recordings draw the arm (issue 13): an arm whose URDF has no visual geometry as link
//! lines between the joint origins, in both formats; URDF mesh visuals as Rerun 3-D assets when
//! their package path is given, else link lines and a warning; the top view framed on what is
//! drawn.

use crate::record_support;

use record_support::{read_mcap, read_rrd, record, scenario};

fn strip_visuals(urdf: &str) -> String {
    let mut out = String::new();
    let mut rest = urdf;
    while let Some(i) = rest.find("<visual>") {
        out.push_str(&rest[..i]);
        let j = rest[i..].find("</visual>").expect("closed visual") + i + "</visual>".len();
        rest = &rest[j..];
    }
    out.push_str(rest);
    out
}

#[test]
fn an_arm_without_visuals_is_drawn_as_link_lines() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/scara.urdf"),
    )
    .unwrap();
    let bare = strip_visuals(&text);
    assert!(!bare.contains("<visual"));
    let urdf = dir.path().join("scara_bare.urdf");
    std::fs::write(&urdf, bare).unwrap();
    let s = scenario(
        "paper_nominal",
        &[
            (
                "robot.urdf",
                toml::Value::String(urdf.display().to_string()),
            ),
            ("sim.max_time", toml::Value::Float(0.3)),
        ],
    );
    let r = record(&s, |_| {});
    let d = read_rrd(&r.rrd);
    for run in &r.result.runs {
        let c = &run.controller;
        let links = format!("top/{c}/arm/links");
        assert!(
            d.entities.contains_key(&links),
            "{links}: {:?}",
            d.entities.keys()
        );
        assert!(d.entities.contains_key(&format!("top/{c}/arm/joints")));
        assert!(
            d.components[&links].contains("LineStrips2D:strips"),
            "{:?}",
            d.components[&links]
        );
        // ~30 frames of 10 ms.
        assert!(d.entities[&links] >= 25, "{}", d.entities[&links]);
        assert!(!d.entities.contains_key(&format!("top/{c}/arm")));
        assert!(!d.entities.keys().any(|e| e.starts_with("arm3d")));
    }
    // The top view is framed: its bounds are in the blueprint.
    assert!(
        d.blueprint_entities
            .iter()
            .any(|e| e.ends_with("VisualBounds2D")),
        "{:?}",
        d.blueprint_entities
    );
    // MCAP's scene carries the link lines, fixed to the link frames: joint2 from link1's
    // origin to (0.3, 0, 0), the tip joint from link2's origin to (0.3, 0, 0).
    let m = read_mcap(&r.mcap);
    let c = &r.result.runs[0].controller;
    let scene = m.on(&format!("/{c}/scene"));
    let entities = scene[0].json["entities"].as_array().unwrap();
    let link1 = entities
        .iter()
        .find(|e| e["frame_id"] == format!("{c}/link1"))
        .expect("link1 has its line");
    let line = &link1["lines"][0];
    assert_eq!(line["type"], 2);
    let pts = line["points"].as_array().unwrap();
    assert_eq!(pts.len(), 2);
    assert_eq!(pts[1]["x"], 0.3);
}

#[test]
fn mesh_visuals_are_logged_as_3d_assets_with_their_package_path() {
    let s = scenario(
        "scara4_locked",
        &[("sim.max_time", toml::Value::Float(0.2))],
    );
    let r = record(&s, |_| {});
    let d = read_rrd(&r.rrd);
    let c = &r.result.runs[0].controller;
    let asset = format!("arm3d/{c}/link1/mesh2");
    let meshes: Vec<&String> = d
        .entities
        .keys()
        .filter(|e| e.starts_with(&format!("arm3d/{c}/")) && e.contains("/mesh"))
        .collect();
    // One per link with a mesh: base_link, base_cover, link1, link1_cover, link2,
    // link2_cover, quill, wrist, gripper.
    assert_eq!(meshes.len(), 9, "{meshes:?}");
    assert!(d.static_entities.contains(&asset), "{asset}: {meshes:?}");
    let comps = &d.components[&asset];
    assert!(comps.contains("Asset3D:blob"), "{comps:?}");
    assert!(comps.contains("Asset3D:media_type"), "{comps:?}");
    // The link's pose over time, the mesh outlines in the top view; no link lines.
    assert!(d.entities[&format!("arm3d/{c}/link1")] >= 15);
    assert!(d.entities.contains_key(&format!("top/{c}/arm/meshes")));
    assert!(!d.entities.contains_key(&format!("top/{c}/arm/links")));
    assert!(!d.texts.contains_key("log/visuals"));
    // A 3-D view of the arm in the blueprint.
    assert!(d.blueprint_entities.iter().any(|e| e.contains("view")));
}

#[test]
fn a_mesh_that_cannot_be_found_is_a_warning_and_link_lines() {
    let s = scenario(
        "scara4_locked",
        &[
            ("sim.max_time", toml::Value::Float(0.2)),
            (
                "robot.package_paths",
                toml::Value::Table(toml::Table::new()),
            ),
        ],
    );
    let r = record(&s, |_| {});
    assert_eq!(r.result.runs.len(), 2, "the runs go on");
    let d = read_rrd(&r.rrd);
    let warnings = &d.texts["log/visuals"];
    assert_eq!(warnings.len(), 9, "{warnings:?}");
    assert!(
        warnings[0].contains("package 'scara4_description'"),
        "{warnings:?}"
    );
    assert!(warnings[0].contains("--package-path"), "{warnings:?}");
    let c = &r.result.runs[0].controller;
    assert!(d.entities.contains_key(&format!("top/{c}/arm/links")));
    assert!(!d.entities.keys().any(|e| e.starts_with("arm3d")));
}
