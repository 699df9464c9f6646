//! The library's layering, checked over its source: every `crate::…` and `super::…` path in
//! every file (code, tests and doc links alike) must point down the layers
//!
//! `study → analysis → reliability → {propagation, optimize} → {mechanism, uncertainty} →
//! {se3, special, random, units, error, par}`,
//!
//! with `optimize` importing only `error`, `uncertainty` only `special`, `random` and `error`,
//! nothing but `study` naming `study`, and no cycle between the files of the crate (a file's
//! unit-test module obeys the layers but adds no dependency: tests are leaves).
//!
//! Reference: the rule above (docs/design.md, "Layers"); the test reads the files, so a new
//! upward import fails it with the file and the path named.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layer of a top-level module (higher may import lower).
fn level(top: &str) -> Option<u8> {
    Some(match top {
        "error" | "units" | "special" | "random" | "se3" | "par" | "jet" => 0,
        "mechanism" | "uncertainty" => 1,
        "propagation" | "optimize" => 2,
        "reliability" => 3,
        "analysis" => 4,
        "study" => 5,
        _ => return None,
    })
}

/// What a top-level module may import besides itself, where the rule is narrower than the
/// layers.
fn allowed_narrow(top: &str, target: &str) -> bool {
    match top {
        "optimize" => target == "error",
        "uncertainty" => matches!(target, "special" | "random" | "error"),
        // the two modules of a layer do not know each other
        "propagation" => target != "optimize",
        "mechanism" => target != "uncertainty",
        _ => true,
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file: `src/a/b.rs` and `src/a/b/mod.rs` are `["a", "b"]`.
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src()).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
        parts.pop();
    }
    parts
}

/// The file a module path names: the longest prefix of `path` that is a module file.
fn file_of(path: &[String], files: &BTreeMap<Vec<String>, PathBuf>) -> Option<Vec<String>> {
    (1..=path.len()).rev().map(|n| path[..n].to_vec()).find(|p| files.contains_key(p))
}

/// The identifier at `from` and where it ends.
fn ident(text: &str, from: usize) -> (String, usize) {
    let end = text[from..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).map_or(text.len(), |n| from + n);
    (text[from..end].to_owned(), end)
}

/// The segments of a path starting at `from` (after a `::`), appended to `base`.
fn walk(text: &str, from: usize, base: Vec<String>, out: &mut Vec<Vec<String>>) {
    let mut path = base;
    let mut j = from;
    loop {
        if text[j..].starts_with('{') {
            // a group: every member at depth 0, each a path of its own
            let (mut depth, mut start) = (0usize, j + 1);
            for (k, c) in text[j..].char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' | ',' if depth == 1 => {
                        let member = text[start..j + k].trim_start();
                        let offset = j + k - text[start..j + k].len() + (text[start..j + k].len() - member.len());
                        if !member.is_empty() {
                            walk(text, offset, path.clone(), out);
                        }
                        start = j + k + 1;
                        if c == '}' {
                            return;
                        }
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            return;
        }
        let (name, end) = ident(text, j);
        if name.is_empty() {
            break;
        }
        match name.as_str() {
            "super" => {
                path.pop();
            }
            "self" => {}
            _ => path.push(name),
        }
        if text[end..].starts_with("::") {
            j = end + 2;
        } else {
            break;
        }
    }
    out.push(path);
}

/// Every module path a file names (with where it is named), resolved against the file's own
/// module; a grouped path `crate::{a::X, b}` names each of its members.
fn referenced(text: &str, here: &[String]) -> Vec<(usize, Vec<String>)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    for (i, kw) in text.match_indices("crate::").chain(text.match_indices("super::")) {
        if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b'$') {
            continue; // `kinrel_crate::`, `$crate::`
        }
        let base = if kw == "crate::" { Vec::new() } else { here[..here.len().saturating_sub(1)].to_vec() };
        let mut paths = Vec::new();
        walk(text, i + kw.len(), base, &mut paths);
        out.extend(paths.into_iter().filter(|p| !p.is_empty()).map(|p| (i, p)));
    }
    out
}

/// Depth-first search from `m`, recording every back edge as a cycle.
fn visit(
    m: &Vec<String>,
    edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
    state: &mut BTreeMap<Vec<String>, u8>,
    stack: &mut Vec<Vec<String>>,
    problems: &mut Vec<String>,
) {
    state.insert(m.clone(), 1);
    stack.push(m.clone());
    for n in edges.get(m).into_iter().flatten() {
        match state.get(n).copied().unwrap_or(0) {
            0 => visit(n, edges, state, stack, problems),
            1 => {
                let start = stack.iter().position(|s| s == n).unwrap_or(0);
                let cycle: Vec<String> = stack[start..].iter().chain([n]).map(|s| s.join("::")).collect();
                problems.push(format!("import cycle: {}", cycle.join(" → ")));
            }
            _ => {}
        }
    }
    stack.pop();
    state.insert(m.clone(), 2);
}

#[test]
fn imports_run_down_the_layers_and_form_no_cycle() {
    let mut paths = Vec::new();
    rust_files(&src(), &mut paths);
    let files: BTreeMap<Vec<String>, PathBuf> = paths.iter().map(|p| (module_of(p), p.clone())).collect();
    let mut problems = Vec::new();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, file) in &files {
        let Some(top) = module.first() else { continue };
        let text = std::fs::read_to_string(file).unwrap();
        // A file's unit tests (its `#[cfg(test)]` module, at the end by convention) obey the
        // layers too, but are leaves: their references make no file depend on another.
        let code_end = text.find("#[cfg(test)]\nmod tests").unwrap_or(text.len());
        // `super::` in a file is relative to the module that holds the file's items.
        for (at, target) in referenced(&text, module) {
            let in_tests = at >= code_end;
            let Some(t) = target.first() else { continue };
            if t == top {
                if let Some(f) = file_of(&target, &files)
                    && f != *module
                    && !module.starts_with(&f)
                    && !in_tests
                {
                    edges.entry(module.clone()).or_default().insert(f);
                }
                continue;
            }
            let name = module.join("::");
            let (Some(from), Some(to)) = (level(top), level(t)) else { continue };
            if to > from {
                problems.push(format!("{name} names `{}`, a higher layer", target.join("::")));
            } else if !allowed_narrow(top, t) {
                problems.push(format!("{name} names `{}`, which `{top}` may not import", target.join("::")));
            }
            if let Some(f) = file_of(&target, &files)
                && !in_tests
            {
                edges.entry(module.clone()).or_default().insert(f);
            }
        }
    }
    // No cycle between files: depth-first search for a back edge.
    let mut state = BTreeMap::new();
    for m in files.keys() {
        if state.get(m).copied().unwrap_or(0) == 0 {
            visit(m, &edges, &mut state, &mut Vec::new(), &mut problems);
        }
    }
    problems.sort();
    problems.dedup();
    assert!(problems.is_empty(), "the layering is broken:\n{}", problems.join("\n"));
}

// The checker itself: a path that climbs a layer and one that stays are told apart, `super::`
// resolves against the file's module.
#[test]
fn references_resolve() {
    let here: Vec<String> = ["reliability", "fuzzy", "certified"].map(String::from).to_vec();
    let text = "use crate::propagation::linear::LinearModel; use super::mod_b::{X}; let x = $crate::y;\n\
                use crate::{study::Study, analysis::{scenario::Scenario, path}};";
    let got = referenced(text, &here);
    let paths: Vec<String> = got.iter().map(|(_, p)| p.join("::")).collect();
    assert_eq!(
        paths,
        [
            "propagation::linear::LinearModel",
            "study::Study",
            "analysis::scenario::Scenario",
            "analysis::path",
            "reliability::fuzzy::mod_b::X",
        ],
        "{got:?}"
    );
    assert_eq!(level("study"), Some(5));
    assert!(!allowed_narrow("optimize", "propagation"));
}
