//! Every `$ pamkit …` example in README.md, run against the built binary, must print what the
//! README shows (a README that cannot drift).
//!
//! The examples are the ```` ```console ```` blocks: a line `$ pamkit …` is a command (a line
//! ending in `\` continues it), an optional `? N` line after it the exit code it must end with
//! (default 0), and the lines up to the next `$` or the block's end its expected output, stdout
//! and stderr together. The matching is snapbox's, the same as trycmd's: `[..]` in a line matches
//! any text within that line, and a line `...` any number of whole lines. The README uses `[..]`
//! only where a number differs between runs or machines (timings); the physics is deterministic
//! and shown verbatim.
//!
//! Why not trycmd on README.md directly: trycmd runs a Markdown file's commands in `README.in/`
//! beside it (copied to a sandbox only when a `README.out/` exists too), so the repository root
//! would need two fixture folders holding a copy of `models/`; it splits command lines with shlex
//! instead of a shell, so the README's `bench/arm_*.csv` and `muscle{1,2,3,4}` (what a reader
//! types) would not expand; and it takes every untagged fence for a test. This harness runs each
//! command with bash, as a reader would, in one fresh folder per run holding a copy of `models/`
//! (so later examples read what earlier ones wrote, as in the README's order), with the built
//! `pamkit` first on PATH, and compares with snapbox.
//!
//! It also fails when a `$ pamkit` line stands outside a console block, or a `pamkit …` command
//! line in another code block (other than a script starting `#!`), so no example escapes the test.
//! `PAMKIT_README_ACTUAL=FILE` writes every example's actual output to FILE, to update the README.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// One `$ pamkit …` example.
#[derive(Debug, PartialEq)]
struct Example {
    /// The README line of its `$`.
    line: usize,
    command: String,
    status: i32,
    expected: String,
}

/// The examples of a Markdown text, or the reasons it has untested ones.
fn examples(markdown: &str) -> Result<Vec<Example>, Vec<String>> {
    let mut found = Vec::new();
    let mut problems = Vec::new();
    let lines: Vec<&str> = markdown.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let Some(info) = line.trim_start().strip_prefix("```") else {
            if line.trim_start().starts_with("$ pamkit") {
                problems.push(format!("README.md:{}: `$ pamkit` outside a console block", i + 1));
            }
            i += 1;
            continue;
        };
        let lang = info.trim().split([',', ' ']).next().unwrap_or("");
        let start = i + 1;
        let mut end = start;
        while end < lines.len() && !lines[end].trim_start().starts_with("```") {
            end += 1;
        }
        let body = &lines[start..end];
        if lang == "console" {
            parse_console(body, start, &mut found, &mut problems);
        } else if !body.first().is_some_and(|l| l.starts_with("#!")) {
            for (k, l) in body.iter().enumerate() {
                let t = l.trim_start();
                if t.starts_with("$ pamkit") || t.starts_with("pamkit ") {
                    problems.push(format!(
                        "README.md:{}: a pamkit command in a ```{lang} block: put it in a ```console block",
                        start + k + 1
                    ));
                }
            }
        }
        i = end + 1;
    }
    if problems.is_empty() { Ok(found) } else { Err(problems) }
}

/// Parses one console block whose first line is README line `first + 1`.
fn parse_console(body: &[&str], first: usize, found: &mut Vec<Example>, problems: &mut Vec<String>) {
    let mut k = 0;
    while k < body.len() {
        let Some(cmd) = body[k].strip_prefix("$ ") else {
            problems.push(format!(
                "README.md:{}: a console block's output without a `$ pamkit` command before it",
                first + k + 1
            ));
            k += 1;
            continue;
        };
        let line = first + k + 1;
        let mut command = cmd.to_string();
        while command.ends_with('\\') && k + 1 < body.len() {
            k += 1;
            command.push('\n');
            command.push_str(body[k]);
        }
        k += 1;
        if !command.starts_with("pamkit ") && command != "pamkit" {
            problems.push(format!(
                "README.md:{line}: a console block runs only pamkit, not `{command}`"
            ));
        }
        let mut status = 0;
        if let Some(code) = body.get(k).and_then(|l| l.strip_prefix("? ")) {
            match code.trim().parse() {
                Ok(c) => status = c,
                Err(_) => problems.push(format!("README.md:{}: bad exit code `{code}`", first + k + 1)),
            }
            k += 1;
        }
        let mut expected = String::new();
        while k < body.len() && !body[k].starts_with("$ ") {
            expected.push_str(body[k].trim_end());
            expected.push('\n');
            k += 1;
        }
        found.push(Example {
            line,
            command,
            status,
            expected,
        });
    }
}

/// Copies the folder `from` into `to`, recursively.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// A folder removed on drop unless the test failed (then kept, for a look).
struct Sandbox(PathBuf);

impl Drop for Sandbox {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// The longest an example may take before it counts as hung.
const TIMEOUT: Duration = Duration::from_secs(300);

/// Runs `command` with bash in `dir`, the built `pamkit` first on PATH; returns its exit code
/// and its stdout and stderr together, each line without trailing blanks.
fn run(dir: &Path, command: &str, log: &Path) -> (Option<i32>, String) {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_pamkit"));
    let path = std::env::join_paths(
        std::iter::once(bin.parent().unwrap().to_path_buf())
            .chain(std::env::var_os("PATH").iter().flat_map(std::env::split_paths)),
    )
    .unwrap();
    let out = std::fs::File::create(log).unwrap();
    let mut child = Command::new("bash")
        .args(["--noprofile", "--norc", "-c"])
        .arg(format!("exec 2>&1\n{command}"))
        .current_dir(dir)
        .env("PATH", path)
        .env_remove("PAMKIT_README_ACTUAL")
        .stdin(Stdio::null())
        .stdout(out)
        .spawn()
        .expect("run bash");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("`{command}` did not finish within {} s", TIMEOUT.as_secs());
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let text = String::from_utf8_lossy(&std::fs::read(log).unwrap()).into_owned();
    let mut tidy = String::new();
    for l in text.lines() {
        tidy.push_str(l.trim_end());
        tidy.push('\n');
    }
    (status.code(), tidy)
}

/// Whether `actual` matches `expected` with snapbox's `[..]` and `...`; the error shows a diff.
fn matches(actual: &str, expected: &str) -> Result<(), String> {
    snapbox::Assert::new()
        .try_eq(
            Some(&"actual"),
            snapbox::Data::text(actual.trim_end().to_string()),
            snapbox::Data::text(expected.trim_end().to_string()),
        )
        .map_err(|e| e.to_string())
}

#[test]
fn every_readme_example_prints_what_the_readme_shows() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).expect("read README.md");
    let examples = examples(&readme).unwrap_or_else(|p| panic!("untested README examples:\n{}", p.join("\n")));
    assert!(examples.len() >= 10, "only {} examples found", examples.len());

    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let sandbox = Sandbox(std::env::temp_dir().join(format!("pamkit-readme-{}-{nanos}", std::process::id())));
    let work = sandbox.0.join("repo");
    copy_dir(&root.join("models"), &work.join("models"));
    let log = sandbox.0.join("output.log");

    let started = Instant::now();
    let mut failures = Vec::new();
    let mut actual_all = String::new();
    for ex in &examples {
        let t = Instant::now();
        let (code, actual) = run(&work, &ex.command, &log);
        let secs = t.elapsed().as_secs_f64();
        writeln!(actual_all, "README.md:{}\n$ {}\n{actual}", ex.line, ex.command).unwrap();
        let mut why = Vec::new();
        if code != Some(ex.status) {
            why.push(format!("exit code {code:?}, the README expects {}", ex.status));
        }
        if let Err(diff) = matches(&actual, &ex.expected) {
            why.push(diff);
        }
        eprintln!("README.md:{} ({secs:.1} s) $ {}", ex.line, ex.command);
        if !why.is_empty() {
            failures.push(format!(
                "README.md:{}: $ {}\n{}\nactual output:\n{actual}",
                ex.line,
                ex.command,
                why.join("\n")
            ));
        }
    }
    eprintln!(
        "{} README examples in {:.1} s",
        examples.len(),
        started.elapsed().as_secs_f64()
    );
    if let Some(file) = std::env::var_os("PAMKIT_README_ACTUAL") {
        std::fs::write(&file, &actual_all).expect("write PAMKIT_README_ACTUAL");
    }
    assert!(
        failures.is_empty(),
        "{} of {} README examples differ from the README (sandbox kept: {}):\n\n{}",
        failures.len(),
        examples.len(),
        sandbox.0.display(),
        failures.join("\n\n")
    );
}

/// The parser itself: commands, continuation lines, exit codes, expected output, and examples
/// outside console blocks reported.
#[test]
fn the_parser_finds_examples_and_refuses_untested_ones() {
    let md = "intro\n```console\n$ pamkit flow \\\n  --json\n{ }\n$ pamkit bad\n? 2\nerror: …\n```\n\
              ```sh\n#!/bin/bash\npamkit design merge x\n```\n";
    let found = examples(md).unwrap();
    assert_eq!(
        found,
        vec![
            Example {
                line: 3,
                command: "pamkit flow \\\n  --json".into(),
                status: 0,
                expected: "{ }\n".into()
            },
            Example {
                line: 6,
                command: "pamkit bad".into(),
                status: 2,
                expected: "error: …\n".into()
            },
        ]
    );
    let bad = "```text\n$ pamkit simulate\n```\n```sh\npamkit demo\n```\n$ pamkit model show\n\
               ```console\n$ cargo run\n```\n";
    let problems = examples(bad).unwrap_err();
    assert_eq!(problems.len(), 4, "{problems:?}");
    assert!(problems[0].starts_with("README.md:2:"), "{problems:?}");
    assert!(problems[1].starts_with("README.md:5:"), "{problems:?}");
    assert!(problems[2].starts_with("README.md:7:"), "{problems:?}");
    assert!(problems[3].contains("not `cargo run`"), "{problems:?}");
}

/// The matcher: verbatim lines must match exactly; `[..]` and `...` are the only slack.
#[test]
fn the_matcher_masks_only_where_asked() {
    let out = "solver: 9 solves, 1208 ms\njump height 0.202 m\nwrote x\n";
    assert!(matches(out, "solver: 9 solves, [..] ms\njump height 0.202 m\nwrote x\n").is_ok());
    assert!(matches(out, "solver: 9 solves, [..] ms\n...\n").is_ok());
    assert!(matches(out, "solver: 9 solves, [..] ms\njump height 0.203 m\nwrote x\n").is_err());
    assert!(matches(out, "solver: 9 solves, 1207 ms\n...\n").is_err());
    assert!(matches(out, "jump height 0.202 m\n").is_err());
}
