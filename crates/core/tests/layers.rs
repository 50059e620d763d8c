//! The crate's layers, read from its source: each folder of `src/` is a layer, and a layer may
//! name only itself and the layers before it in [`LAYERS`]. Within a layer, the modules' imports
//! form no cycle.
//!
//! How: every non-comment line of every source file outside the unit-test modules is scanned for
//! `crate::a::b` paths (the only way the crate refers to itself: relative `super::` paths stay
//! inside one folder). `crate::a` must be a layer (the flat aliases in `lib.rs`, such as
//! `crate::body`, would hide which layer is meant), and not one after the file's own. The
//! modules of one layer, with an edge for each `crate::layer::module` or `super::module` path,
//! must form an acyclic graph. Unit-test modules (`#[cfg(test)]` to the end of the file) may
//! import anything: they are not part of the library.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers, lowest first.
const LAYERS: [&str; 9] = [
    "environment",
    "orbit",
    "forces",
    "integrators",
    "dynamics",
    "theory",
    "control",
    "simulation",
    "io",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The library part of a file: up to its unit tests, without comment lines.
fn library_lines(text: &str) -> Vec<&str> {
    text.lines()
        .take_while(|l| l.trim() != "#[cfg(test)]")
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect()
}

/// The identifier paths following `prefix` in `line`, e.g. `["environment", "body"]`.
fn paths_after<'a>(line: &'a str, prefix: &str) -> Vec<Vec<&'a str>> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let mut segs = Vec::new();
        let mut s = rest;
        loop {
            let end = s
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(s.len());
            if end == 0 {
                break;
            }
            segs.push(&s[..end]);
            s = &s[end..];
            match s.strip_prefix("::") {
                Some(t) => s = t,
                None => break,
            }
        }
        out.push(segs);
    }
    out
}

/// (layer, module) of a source file: `orbit/elements.rs` -> (orbit, elements),
/// `dynamics/mod.rs` -> (dynamics, mod).
fn module_of(src: &Path, file: &Path) -> (String, String) {
    let rel = file.strip_prefix(src).expect("file under src/");
    let parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match parts.as_slice() {
        [layer, module, ..] => (layer.clone(), module.clone()),
        [file] => (file.clone(), "mod".to_string()),
        [] => unreachable!("a file has a name"),
    }
}

fn has_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> bool {
        match state.get(node) {
            Some(1) => {
                stack.push(node.to_string());
                return true;
            }
            Some(2) => return false,
            _ => {}
        }
        state.insert(node.to_string(), 1);
        stack.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if visit(next, graph, state, stack) {
                return true;
            }
        }
        stack.pop();
        state.insert(node.to_string(), 2);
        false
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        let mut stack = Vec::new();
        if visit(node, graph, &mut state, &mut stack) {
            return Some(stack);
        }
    }
    None
}

#[test]
fn each_layer_imports_only_itself_and_the_layers_below_and_no_layer_has_a_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let rank = |layer: &str| LAYERS.iter().position(|l| *l == layer);
    let mut problems = Vec::new();
    let mut graphs: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    let mut checked_files = 0;
    for file in &files {
        let (layer, module) = module_of(&src, file);
        if layer == "lib" {
            continue;
        }
        let Some(own) = rank(&layer) else {
            problems.push(format!("{}: not in a layer folder", file.display()));
            continue;
        };
        if module == "tests" {
            continue; // a unit-test file (integrators/tests.rs)
        }
        checked_files += 1;
        let text = fs::read_to_string(file).expect("source is readable");
        let graph = graphs.entry(layer.clone()).or_default();
        graph.entry(module.clone()).or_default();
        for (n, line) in library_lines(&text).iter().enumerate() {
            if line.contains("crate::{") || line.contains("crate::*") {
                problems.push(format!(
                    "{}:{}: grouped crate import",
                    file.display(),
                    n + 1
                ));
            }
            for path in paths_after(line, "crate::") {
                let Some(target) = path.first() else { continue };
                match rank(target) {
                    None => problems.push(format!(
                        "{}:{}: `crate::{}` is not a layer",
                        file.display(),
                        n + 1,
                        target
                    )),
                    Some(r) if r > own => problems.push(format!(
                        "{}:{}: layer `{layer}` imports `{}` from the higher layer `{target}`",
                        file.display(),
                        n + 1,
                        path.join("::")
                    )),
                    Some(_) if *target == layer => {
                        if let Some(m) = path.get(1)
                            && *m != module
                            && src.join(&layer).join(format!("{m}.rs")).exists()
                        {
                            graph
                                .entry(module.clone())
                                .or_default()
                                .insert(m.to_string());
                        }
                    }
                    Some(_) => {}
                }
            }
            if module != "mod" {
                for path in paths_after(line, "super::") {
                    let target = match path.first() {
                        Some(m) if src.join(&layer).join(format!("{m}.rs")).exists() => *m,
                        _ => "mod",
                    };
                    if target != module {
                        graph
                            .entry(module.clone())
                            .or_default()
                            .insert(target.to_string());
                    }
                }
            }
        }
    }
    for (layer, graph) in &graphs {
        if let Some(cycle) = has_cycle(graph) {
            problems.push(format!(
                "layer `{layer}` has an import cycle: {}",
                cycle.join(" -> ")
            ));
        }
    }
    assert!(
        checked_files > 20,
        "only {checked_files} files found under {}",
        src.display()
    );
    assert!(
        problems.is_empty(),
        "layering problems:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_scanner_sees_an_upward_import_and_a_cycle() {
    // The checker's own parts on made-up input, so that a silent scanner cannot pass the test
    // above.
    let lines = library_lines(
        "use crate::io::scenario::Scenario;\n// use crate::io::sweep;\nlet x = crate::orbit::frames::osc_matrix(a);\n#[cfg(test)]\nuse crate::simulation;",
    );
    assert_eq!(lines.len(), 2);
    assert_eq!(
        paths_after(lines[0], "crate::")[0],
        ["io", "scenario", "Scenario"]
    );
    assert_eq!(
        paths_after(lines[1], "crate::")[0],
        ["orbit", "frames", "osc_matrix"]
    );
    assert!(paths_after("use other_crate::io;", "crate::").is_empty());
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert!(has_cycle(&g).is_none());
    g.entry("c".into()).or_default().insert("a".into());
    assert!(has_cycle(&g).is_some());
}
