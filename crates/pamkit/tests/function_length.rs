//! Every function of the simulator (`sim`) and the jump planner (`plan/jump`) fits in 80 lines,
//! so each named step of a run can be read on one screen.

use std::path::Path;

const LIMIT: usize = 80;

/// `(name, lines)` of every function in `text` whose body spans `LIMIT` lines or more: a
/// function runs from its `fn` line to the first `}` line at the same indentation.
fn long_functions(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut long = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let sig = ["pub(super) fn ", "pub(crate) fn ", "pub fn ", "fn "]
            .iter()
            .find_map(|p| trimmed.strip_prefix(p));
        let Some(rest) = sig else { continue };
        if line.trim_end().ends_with(';') {
            continue;
        }
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let close = format!("{indent}}}");
        let end = lines[i..]
            .iter()
            .position(|l| l.trim_end() == close)
            .map_or(lines.len() - i, |k| k + 1);
        if end >= LIMIT {
            long.push((name, end));
        }
    }
    long
}

#[test]
fn simulator_and_planner_functions_stay_under_80_lines() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    for dir in ["sim", "plan/jump"] {
        let mut files: Vec<_> = std::fs::read_dir(src.join(dir))
            .expect("source directory")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "rs"))
            .collect();
        files.sort();
        assert!(!files.is_empty(), "no sources under {dir}");
        for f in files {
            let text = std::fs::read_to_string(&f).expect("UTF-8 source");
            for (name, n) in long_functions(&text) {
                found.push(format!("{}: {name} ({n} lines)", f.display()));
            }
        }
    }
    assert!(found.is_empty(), "functions of {LIMIT} lines or more: {found:#?}");
}

#[test]
fn the_length_check_counts_a_long_function() {
    let body = "    let x = 1;\n".repeat(LIMIT);
    let text = format!("/// Doc.\npub fn long() {{\n{body}}}\n\nfn short() {{\n    call();\n}}\n");
    assert_eq!(long_functions(&text), vec![("long".to_string(), LIMIT + 2)]);
}
