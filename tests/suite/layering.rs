//! The house's one-way data flow: no top-level module of `src/` refers (`crate::…`) to a module
//! that refers back to it, directly or through others; and a controller's layer (`control`,
//! with `model`, `path`, `plan` below it) never names the plant, the loop or the writers.

use crate::common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module → the top-level modules its files name as `crate::<module>`.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let src = common::repo("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            let mut rest = code;
            while let Some(i) = rest.find("crate::") {
                rest = &rest[i + 7..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                    .collect();
                if !name.is_empty() && name != top {
                    g.entry(top.clone()).or_default().insert(name);
                }
            }
        }
        g.entry(top).or_default();
    }
    g
}

fn reaches(g: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(m) = stack.pop() {
        if m == to {
            return true;
        }
        if seen.insert(m.clone()) {
            stack.extend(g.get(&m).into_iter().flatten().cloned());
        }
    }
    false
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    let g = graph();
    for (m, deps) in &g {
        println!("{m} -> {deps:?}");
    }
    let mut cycles = Vec::new();
    for (a, deps) in &g {
        for b in deps {
            if reaches(&g, b, a) {
                cycles.push(format!("{a} -> {b} -> … -> {a}"));
            }
        }
    }
    assert!(cycles.is_empty(), "module cycles: {cycles:?}");
}

#[test]
fn the_controller_layer_never_names_the_plant_the_loop_or_the_writers() {
    let g = graph();
    for lower in ["model", "path", "plan", "control"] {
        for upper in [
            "plant", "sim", "record", "bench", "study", "cli", "scenario",
        ] {
            assert!(
                !reaches(&g, lower, upper),
                "{lower} reaches {upper}: {:?}",
                g[lower]
            );
        }
    }
}

/// The names a piece of code gives after `prefix` (`prefix name`, `prefix {a, b::c}`): the
/// first path segment of each.
fn names_after(code: &str, prefix: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        rest = &rest[i + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            out.extend(group[..end].split(',').map(ident));
        } else {
            out.push(ident(rest));
        }
    }
    out.retain(|n| !n.is_empty());
    out
}

/// Within each folder of `src/`, the files (sibling modules) that name each other, directly or
/// through other siblings (`super::x`, `crate::<folder>::x`): none may (issue 30: `registry` ↔
/// `builtin_kinds`/`process`, `drive_keys` ↔ `plant` were such circles). A file naming its
/// folder's `mod.rs` (its parent) is not an edge.
#[test]
fn no_file_imports_a_sibling_that_imports_it_back() {
    fn folders(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        out.push(dir.to_path_buf());
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                folders(&p, out);
            }
        }
    }
    let src = common::repo("src");
    let mut dirs = Vec::new();
    folders(&src, &mut dirs);
    let mut cycles = Vec::new();
    let mut edges_seen = 0;
    for dir in dirs {
        let rel = dir
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('/', "::");
        let mut siblings: BTreeMap<String, std::path::PathBuf> = BTreeMap::new();
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                if p.join("mod.rs").exists() {
                    siblings.insert(stem, p.join("mod.rs"));
                }
            } else if p.extension().is_some_and(|x| x == "rs")
                && !["mod", "lib", "main"].contains(&stem.as_str())
            {
                siblings.insert(stem, p);
            }
        }
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (name, file) in &siblings {
            let text = std::fs::read_to_string(file).unwrap();
            let code: String = text
                .lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .collect::<Vec<_>>()
                .join("\n");
            let mut named = names_after(&code, "super::");
            if !rel.is_empty() {
                named.extend(names_after(&code, &format!("crate::{rel}::")));
            }
            let deps = g.entry(name.clone()).or_default();
            for n in named {
                if n != *name && siblings.contains_key(&n) {
                    deps.insert(n);
                }
            }
            edges_seen += deps.len();
        }
        for (a, deps) in &g {
            for b in deps {
                if reaches(&g, b, a) {
                    cycles.push(format!(
                        "src/{}: {a} -> {b} -> … -> {a}",
                        rel.replace("::", "/")
                    ));
                }
            }
        }
    }
    // The scan sees the edges that exist (a parser that found none would pass vacuously).
    assert!(edges_seen > 20, "only {edges_seen} sibling imports found");
    assert!(cycles.is_empty(), "file-level import circles: {cycles:?}");
}
