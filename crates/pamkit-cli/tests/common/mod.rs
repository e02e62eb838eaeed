//! What the CLI's test files share: a fresh scratch folder, the built binary run with
//! arguments, and its printed text.

// Each test binary uses only some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty folder `name` of test file `suite`.
pub fn sandbox(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pamkit-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `pamkit` with `args` in the current folder.
pub fn pamkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(args)
        .output()
        .expect("run pamkit")
}

/// Run `pamkit` with `args` in `dir`.
pub fn pamkit_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run pamkit")
}

/// Standard output and standard error, together.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `p` as a command-line argument.
pub fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}
