//! The crate's layering (docs/architecture.md): no two modules of `src/` import each other.
//!
//! Reads every source file, resolves the `crate::…`, `super::…` and `self::…` paths of its
//! code (not its comments) to the module they name, and fails on any pair of modules with
//! paths in both directions. A file's `#[cfg(test)] mod tests` (at its end, by the
//! project's convention) is a module of its own, so unit tests may use what sits above the
//! code they test.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// Module path (`coupling::model::aeroelastic`) of a source file relative to `src/`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let file = parts.pop().expect("a file name");
    let stem = file.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

fn collect(dir: &Path, root: &Path, out: &mut Vec<(Vec<String>, String)>) {
    for entry in fs::read_dir(dir).expect("readable src") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            collect(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(root).expect("under src");
            out.push((module_of(rel), fs::read_to_string(&path).expect("utf-8")));
        }
    }
}

/// The code of a file without comments, split into the module's own code and its test
/// module's.
fn split_code(text: &str) -> (String, String) {
    let mut own = String::new();
    let mut tests = String::new();
    let mut in_tests = false;
    let mut previous_cfg_test = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if previous_cfg_test && trimmed.starts_with("mod tests") {
            in_tests = true;
        }
        previous_cfg_test = trimmed.starts_with("#[cfg(test)]");
        let code = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let target = if in_tests { &mut tests } else { &mut own };
        target.push_str(code);
        target.push('\n');
    }
    (own, tests)
}

/// The identifiers of each `::`-path in `code` that starts with `crate`, `super` or `self`,
/// with `use` groups (`a::{b, c::d}`) expanded to their first segment after the brace.
fn paths(code: &str) -> Vec<Vec<String>> {
    let bytes: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts_word = i == 0 || !(bytes[i - 1].is_alphanumeric() || bytes[i - 1] == '_');
        if starts_word && (bytes[i].is_alphabetic() || bytes[i] == '_') {
            let mut segments = Vec::new();
            let mut j = i;
            loop {
                let s = j;
                while j < bytes.len() && (bytes[j].is_alphanumeric() || bytes[j] == '_') {
                    j += 1;
                }
                segments.push(bytes[s..j].iter().collect::<String>());
                if j + 1 < bytes.len() && bytes[j] == ':' && bytes[j + 1] == ':' {
                    j += 2;
                    while j < bytes.len() && bytes[j].is_whitespace() {
                        j += 1;
                    }
                    if j < bytes.len() && bytes[j] == '{' {
                        // A group: each member is a path of its own below the prefix.
                        let mut depth = 0;
                        let start = j + 1;
                        let mut k = j;
                        while k < bytes.len() {
                            match bytes[k] {
                                '{' => depth += 1,
                                '}' => {
                                    depth -= 1;
                                    if depth == 0 {
                                        break;
                                    }
                                }
                                _ => {}
                            }
                            k += 1;
                        }
                        let inner: String = bytes[start..k.min(bytes.len())].iter().collect();
                        if matches!(segments[0].as_str(), "crate" | "super" | "self") {
                            for member in inner.split(',') {
                                let head: Vec<String> = member
                                    .split("::")
                                    .map(|s| s.trim().to_string())
                                    .take_while(|s| {
                                        !s.is_empty()
                                            && s.chars().all(|c| c.is_alphanumeric() || c == '_')
                                    })
                                    .collect();
                                let mut full = segments.clone();
                                full.extend(head);
                                out.push(full);
                            }
                        }
                        j = k;
                        break;
                    }
                    if j < bytes.len() && (bytes[j].is_alphabetic() || bytes[j] == '_') {
                        continue;
                    }
                }
                if matches!(segments[0].as_str(), "crate" | "super" | "self") {
                    out.push(segments.clone());
                }
                break;
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

/// The longest known module that `path`, seen from module `from`, names.
fn resolve(from: &[String], path: &[String], known: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut base: Vec<String> = Vec::new();
    let mut rest = path;
    match path.first().map(String::as_str) {
        Some("crate") => rest = &path[1..],
        Some("self") => {
            base = from.to_vec();
            rest = &path[1..];
        }
        Some("super") => {
            base = from.to_vec();
            while rest.first().map(String::as_str) == Some("super") {
                base.pop();
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    let mut best = None;
    let mut candidate = base.clone();
    if known.contains(&candidate) {
        best = Some(candidate.clone());
    }
    for segment in rest {
        candidate.push(segment.clone());
        if known.contains(&candidate) {
            best = Some(candidate.clone());
        } else {
            break;
        }
    }
    best
}

#[test]
fn no_two_modules_import_each_other() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    collect(&root, &root, &mut files);
    assert!(files.len() > 40, "found {} source files", files.len());
    let mut known: BTreeSet<Vec<String>> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut code = Vec::new();
    for (module, text) in &files {
        let (own, tests) = split_code(text);
        code.push((module.clone(), own));
        if !tests.trim().is_empty() {
            let mut t = module.clone();
            t.push("tests".to_string());
            known.insert(t.clone());
            code.push((t, tests));
        }
    }
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, text) in &code {
        for path in paths(text) {
            if let Some(target) = resolve(module, &path, &known) {
                if &target != module {
                    edges.entry(module.clone()).or_default().insert(target);
                }
            }
        }
    }
    let total: usize = edges.values().map(BTreeSet::len).sum();
    assert!(
        total > 100,
        "only {total} imports found: the scan is broken"
    );
    let mut cycles = Vec::new();
    for (a, targets) in &edges {
        for b in targets {
            if a < b && edges.get(b).is_some_and(|t| t.contains(a)) {
                cycles.push(format!("{} <-> {}", a.join("::"), b.join("::")));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "modules importing each other: {cycles:#?}"
    );
}
