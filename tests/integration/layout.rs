//! The source tree keeps the shape lib.rs describes: no module of `src/` reaches back
//! into a module that (directly or through others) imports it, and no file outgrows what a reader
//! takes in (vendored assets aside).
//!
//! A module's imports are the `crate::`, `super::` and `self::` paths in its file outside its
//! `#[cfg(test)]` part, resolved to the deepest module they name. A module and its own
//! descendants are not a circle: a parent declares its children and they use its items, as Rust
//! modules do.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Longest file of `src/`, lines.
const MAX_LINES: usize = 700;

type Module = Vec<String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n != "vendor") {
                rust_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `src/api/mod.rs` -> `[api]`, `src/solver/seed/cone.rs` -> `[solver, seed, cone]`.
fn module_of(path: &Path) -> Module {
    let rel = path.strip_prefix(Path::new(ROOT).join("src")).unwrap().with_extension("");
    let mut segments: Module = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    if matches!(segments.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        segments.pop();
    }
    segments
}

/// The `crate::`, `super::` and `self::` paths of `text`, each as its segments.
fn paths(text: &str) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    let bytes = text.as_bytes();
    for start in ["crate::", "super::", "self::"] {
        let mut at = 0;
        while let Some(i) = text[at..].find(start) {
            let begin = at + i;
            at = begin + start.len();
            if begin > 0 && (bytes[begin - 1].is_ascii_alphanumeric() || bytes[begin - 1] == b'_') {
                continue;
            }
            let mut end = begin;
            while end < bytes.len()
                && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_' || bytes[end] == b':')
            {
                end += 1;
            }
            found.push(text[begin..end].split("::").filter(|s| !s.is_empty()).map(str::to_owned).collect());
        }
    }
    found
}

/// The deepest module of `modules` that `path`, written in `from`, names.
fn resolve(from: &Module, path: &[String], modules: &BTreeSet<Module>) -> Option<Module> {
    let (mut base, mut rest): (Module, &[String]) = match path.first()?.as_str() {
        "crate" => (Vec::new(), &path[1..]),
        "self" => (from.clone(), &path[1..]),
        _ => (from.clone(), path),
    };
    while rest.first().is_some_and(|s| s == "super") {
        base.pop();
        rest = &rest[1..];
    }
    let mut best = None;
    for i in 0..=rest.len() {
        let mut candidate = base.clone();
        candidate.extend_from_slice(&rest[..i]);
        if modules.contains(&candidate) {
            best = Some(candidate);
        }
    }
    best
}

fn imports() -> BTreeMap<Module, BTreeSet<Module>> {
    let mut files = Vec::new();
    rust_files(&Path::new(ROOT).join("src"), &mut files);
    let modules: BTreeSet<Module> = files.iter().map(|p| module_of(p)).collect();
    let mut edges = BTreeMap::new();
    for file in &files {
        let from = module_of(file);
        let text = std::fs::read_to_string(file).unwrap();
        let text = text.split("#[cfg(test)]").next().unwrap();
        let code: String = text.lines().map(|l| l.split("//").next().unwrap()).collect::<Vec<_>>().join("\n");
        let mut to = BTreeSet::new();
        for path in paths(&code) {
            let Some(target) = resolve(&from, &path, &modules) else { continue };
            let related = target.starts_with(&from) || from.starts_with(&target);
            if !related {
                to.insert(target);
            }
        }
        edges.insert(from, to);
    }
    edges
}

/// Whether `to` is reachable from `from` over `edges`, and by which modules.
fn route(edges: &BTreeMap<Module, BTreeSet<Module>>, from: &Module, to: &Module) -> Option<Vec<Module>> {
    let mut seen = BTreeSet::new();
    let mut stack = vec![vec![from.clone()]];
    while let Some(trail) = stack.pop() {
        let last = trail.last().unwrap();
        if last == to && trail.len() > 1 {
            return Some(trail);
        }
        for next in edges.get(last).into_iter().flatten() {
            if next == to || seen.insert(next.clone()) {
                let mut longer = trail.clone();
                longer.push(next.clone());
                stack.push(longer);
            }
        }
    }
    None
}

#[test]
fn no_module_of_src_imports_one_that_imports_it() {
    let edges = imports();
    assert!(edges.len() > 30, "only {} modules found", edges.len());
    let name = |m: &Module| if m.is_empty() { "crate".to_owned() } else { m.join("::") };
    let mut circles = Vec::new();
    for (from, targets) in &edges {
        for to in targets {
            if let Some(back) = route(&edges, to, from) {
                circles.push(format!(
                    "{} -> {}",
                    name(from),
                    back.iter().map(name).collect::<Vec<_>>().join(" -> ")
                ));
            }
        }
    }
    assert!(circles.is_empty(), "import circles:\n{}", circles.join("\n"));
    // The checker sees what it must: the server's and the handlers' shared room below both.
    let server = edges.get(&vec!["server".to_owned()]).unwrap();
    assert!(server.contains(&vec!["lifecycle".to_owned()]), "server's imports: {server:?}");
}

#[test]
fn no_file_of_src_is_over_700_lines() {
    let mut files = Vec::new();
    rust_files(&Path::new(ROOT).join("src"), &mut files);
    let long: Vec<String> = files
        .iter()
        .map(|f| (f, std::fs::read_to_string(f).unwrap().lines().count()))
        .filter(|(_, n)| *n > MAX_LINES)
        .map(|(f, n)| format!("{}: {n} lines", f.display()))
        .collect();
    assert!(long.is_empty(), "files over {MAX_LINES} lines:\n{}", long.join("\n"));
}
