//! The library's layers point one way: a module may name (`crate::x`) only modules listed
//! before it in [`LAYERS`], the order `ARCHITECTURE.md` documents. Comments are skipped, so a
//! doc link may still point anywhere.

use std::path::{Path, PathBuf};

/// The top-level modules of `pamkit`, lowest first (`spatial` is the `pamkit-spatial` crate,
/// re-exported; `plan::graph` is `pamkit-graph`, which depends only on `pamkit-spatial`).
const LAYERS: &[&str] = &[
    "keys",
    "plausibility",
    "units",
    "spatial",
    "linalg",
    "golden",
    "bisect",
    "multibody",
    "pneumatics",
    "muscle",
    "transmission",
    "actuation",
    "description",
    "robots",
    "model",
    "sim",
    "plan",
    "design",
    "calib",
    "compare",
    "identify",
];

/// One `crate::` path that names a module at or above the importing one.
#[derive(Debug, PartialEq)]
struct Upward {
    file: String,
    line: usize,
    from: String,
    to: String,
}

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|m| *m == module)
}

/// The code of a line, without a `//` comment (string literals holding `//` are rare enough in
/// this crate that the test would only report too little, never too much).
fn code(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// The leading identifier of `s` (after whitespace).
fn ident(s: &str) -> &str {
    let s = s.trim_start();
    let end = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    &s[..end]
}

/// The head of the group item `group[from..to]`, at its byte offset in the file.
fn item(group: &str, from: usize, to: usize, base: usize) -> (usize, &str) {
    let text = &group[from..to];
    let skip = text.len() - text.trim_start().len();
    (base + 1 + from + skip, ident(text))
}

/// The top-level modules a `crate::` path at the start of `after` names, with their byte
/// offsets: one for `crate::a::b`, one per item for a group `crate::{a::x, b::{y, z}}`.
fn heads(after: &str, base: usize) -> Vec<(usize, &str)> {
    let Some(group) = after.strip_prefix('{') else {
        return vec![(base, ident(after))];
    };
    let (mut depth, mut item_start, mut out) = (0usize, 0usize, Vec::new());
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                out.push(item(group, item_start, i, base));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(item(group, item_start, i, base));
                item_start = i + 1;
            }
            _ => {}
        }
    }
    out.retain(|(_, name)| !name.is_empty());
    out
}

/// Every upward `crate::` path in `text`, the source of a file of module `from`.
fn upward_paths(file: &str, from: &str, text: &str) -> Vec<Upward> {
    let Some(own) = rank(from) else {
        return vec![Upward {
            file: file.into(),
            line: 0,
            from: from.into(),
            to: "(module missing from LAYERS)".into(),
        }];
    };
    let stripped: String = text.lines().map(|l| format!("{}\n", code(l))).collect();
    let mut found = Vec::new();
    for (i, _) in stripped.match_indices("crate::") {
        let at = i + "crate::".len();
        for (offset, name) in heads(&stripped[at..], at) {
            if name != from && name != "self" && rank(name).is_none_or(|r| r >= own) {
                found.push(Upward {
                    file: file.into(),
                    line: stripped[..offset].matches('\n').count() + 1,
                    from: from.into(),
                    to: name.to_string(),
                });
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src is readable") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_module_imports_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut upward = Vec::new();
    for path in &files {
        let rel = path.strip_prefix(&src).expect("under src");
        let first = rel.components().next().expect("non-empty path");
        let module = first.as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        if module == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(path).expect("source is UTF-8");
        upward.extend(upward_paths(&rel.display().to_string(), &module, &text));
    }
    assert!(upward.is_empty(), "upward imports: {upward:#?}");
    assert!(
        files.len() > 50,
        "only {} source files found under {}",
        files.len(),
        src.display()
    );
}

#[test]
fn every_module_of_the_library_has_a_layer() {
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).expect("lib.rs");
    let declared: Vec<&str> = lib
        .lines()
        .filter_map(|l| {
            let l = l.trim().trim_end_matches(';');
            // A module, or a workspace crate re-exported as one (`pub use pamkit_spatial as spatial`).
            l.strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("pub use pamkit_").and_then(|r| r.split(" as ").nth(1)))
        })
        .collect();
    let mut sorted_layers: Vec<&str> = LAYERS.to_vec();
    sorted_layers.sort_unstable();
    let mut sorted_declared = declared.clone();
    sorted_declared.sort_unstable();
    assert_eq!(sorted_declared, sorted_layers, "lib.rs modules against LAYERS");
}

#[test]
fn the_check_catches_an_upward_import_and_allows_a_downward_one() {
    let bad = "use crate::units::Dimension;\nuse crate::sim::Scenario;\n";
    let found = upward_paths("muscle/x.rs", "muscle", bad);
    assert_eq!(
        found,
        vec![Upward {
            file: "muscle/x.rs".into(),
            line: 2,
            from: "muscle".into(),
            to: "sim".into(),
        }]
    );
    // A grouped import, over lines and nested, hides the upward module behind the first one.
    let group = "use crate::{\n    pneumatics::{Gas, Tube},\n    plan::Plan,\n};\n";
    let found = upward_paths("muscle/y.rs", "muscle", group);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!((found[0].line, found[0].to.as_str()), (3, "plan"));
    // Inline paths count; comments and the module's own paths do not.
    let inline = "let x = crate::model::Robot::new(); // crate::calib in a comment\n";
    assert_eq!(upward_paths("sim/z.rs", "sim", inline), vec![]);
    assert_eq!(upward_paths("robots/z.rs", "robots", inline).len(), 1);
    assert_eq!(
        upward_paths("sim/w.rs", "sim", "use crate::sim::run;\n//! [`crate::plan`]\n"),
        vec![]
    );
}
