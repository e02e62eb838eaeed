//! Test support: loads a page in headless Chromium (`/usr/bin/chromium`, Debian package
//! `chromium`, installed by `.ci/install-chromium`) and reads the state the page writes on
//! `<body>` from the dumped DOM (see the hooks of [`animation_html`](crate::animation_html)).
//!
//! Compiled for this crate's tests and, with the `browser-test` feature, for other crates' tests
//! (the CLI's end-to-end test of a simulated jump enables it as a dev-dependency). Every function
//! panics on failure, as a test does: a failing Chromium, a page with script errors, and a missing
//! Chromium when `PAMKIT_REQUIRE_BROWSER=1` (`.ci/run` sets it); without that variable a missing
//! Chromium skips the test with a `SKIPPED …` line in `cargo test`'s output.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Where the browser tests expect Chromium.
pub const CHROMIUM: &str = "/usr/bin/chromium";

/// The environment variable that makes a missing browser a test failure. `.ci/run` sets it to
/// `1`; unset, empty or `0`, a browser test without Chromium is skipped with a visible note.
pub const REQUIRE_BROWSER: &str = "PAMKIT_REQUIRE_BROWSER";

/// What a browser test does about its tool (Chromium, or `node` for the script check).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Availability {
    /// The tool is there: run the test.
    Run,
    /// The tool is missing and not required: skip, with a visible note.
    Skip,
    /// The tool is missing and [`REQUIRE_BROWSER`] requires it: fail.
    Fail,
}

/// Whether a value of [`REQUIRE_BROWSER`] requires the browser: set and neither empty nor `0`.
pub fn required_by(value: Option<&str>) -> bool {
    value.is_some_and(|v| !v.trim().is_empty() && v.trim() != "0")
}

/// The decision for a tool that is `present` or not, under `required`.
pub fn availability(present: bool, required: bool) -> Availability {
    match (present, required) {
        (true, _) => Availability::Run,
        (false, false) => Availability::Skip,
        (false, true) => Availability::Fail,
    }
}

/// Whether this process' environment requires the browser tests ([`REQUIRE_BROWSER`]).
pub fn browser_required() -> bool {
    required_by(std::env::var(REQUIRE_BROWSER).ok().as_deref())
}

/// Prints `SKIPPED <test>: <why>` straight to the process' standard error. The test harness
/// captures `eprintln!` and shows it only for failing tests, so a skip printed that way would
/// look like any passing test; a direct write is shown in `cargo test`'s output.
pub fn print_skip(test: &str, why: &str) {
    use std::io::Write;
    let mut err = std::io::stderr().lock();
    let _ = writeln!(
        err,
        "SKIPPED {test}: {why}; set {REQUIRE_BROWSER}=1 to make this a failure"
    );
}

/// Whether [`CHROMIUM`] exists, for the browser test `test`. When it does not, the test is
/// skipped with a visible note ([`print_skip`]), except under [`REQUIRE_BROWSER`], where this
/// panics: `.ci/run` installs Chromium and requires it.
pub fn chromium_available(test: &str) -> bool {
    proceed(
        test,
        CHROMIUM,
        "install it with .ci/install-chromium",
        Path::new(CHROMIUM).exists(),
        browser_required(),
    )
}

/// Whether the test `test` should go on, given whether its `tool` is `present` and whether it is
/// `required`: true when present; a visible skip note and false when missing and not required; a
/// panic naming the tool when missing and required. `hint` says how to get the tool.
pub fn proceed(test: &str, tool: &str, hint: &str, present: bool, required: bool) -> bool {
    match availability(present, required) {
        Availability::Run => true,
        Availability::Skip => {
            print_skip(test, &format!("{tool} not found ({hint})"));
            false
        }
        Availability::Fail => {
            panic!("{test}: {tool} not found, and {REQUIRE_BROWSER} requires the browser tests ({hint})")
        }
    }
}

/// Creates `path` for a child's output, or panics naming it.
fn create(path: &Path) -> std::fs::File {
    std::fs::File::create(path).unwrap_or_else(|e| panic!("cannot create {}: {e}", path.display()))
}

/// Runs headless Chromium with a fresh profile in `dir` on `url` plus `args` and returns its
/// stdout; `tag` names the run's files in `dir`. Panics if it fails or takes over 90 s.
pub fn chromium(dir: &Path, tag: &str, url: &str, args: &[String]) -> String {
    let profile = dir.join(format!("profile-{tag}"));
    let out_path = dir.join(format!("{tag}.stdout"));
    let err_path = dir.join(format!("{tag}.stderr"));
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--hide-scrollbars",
            "--virtual-time-budget=2000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(create(&out_path))
        .stderr(create(&err_path))
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start chromium: {e}"));
    let start = Instant::now();
    let status = loop {
        let done = child
            .try_wait()
            .unwrap_or_else(|e| panic!("cannot wait for chromium ({tag}): {e}"));
        if let Some(status) = done {
            break status;
        }
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium ({tag}) did not finish within 90 s; see {}",
                err_path.display()
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let _ = std::fs::remove_dir_all(&profile);
    let stdout =
        std::fs::read_to_string(&out_path).unwrap_or_else(|e| panic!("cannot read {}: {e}", out_path.display()));
    assert!(
        status.success(),
        "chromium ({tag}) failed with {status}:\n{}",
        std::fs::read_to_string(&err_path).unwrap_or_default()
    );
    stdout
}

/// The attributes of `<body>` in serialized HTML (values with `&quot;`, `&amp;`, `&lt;`,
/// `&gt;` decoded).
pub fn body_attributes(dom: &str) -> BTreeMap<String, String> {
    let start = dom
        .find("<body")
        .unwrap_or_else(|| panic!("no <body> in the dumped DOM:\n{dom}"))
        + 5;
    let mut attrs = BTreeMap::new();
    let mut rest = &dom[start..];
    loop {
        rest = rest.trim_start();
        if rest.is_empty() || rest.starts_with('>') {
            break;
        }
        let name_len = rest.find(['=', ' ', '>']).unwrap_or(rest.len());
        let name = rest[..name_len].to_string();
        rest = &rest[name_len..];
        let mut value = String::new();
        if let Some(r) = rest.strip_prefix("=\"") {
            let end = r
                .find('"')
                .unwrap_or_else(|| panic!("no closing quote for {name} in the dumped DOM:\n{dom}"));
            value = r[..end]
                .replace("&quot;", "\"")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&nbsp;", "\u{a0}")
                .replace("&amp;", "&");
            rest = &r[end + 1..];
        }
        attrs.insert(name, value);
    }
    attrs
}

/// The `file://` URL of `page` with `hash` (without the `#`) appended.
pub fn url(page: &Path, hash: &str) -> String {
    let path = page
        .display()
        .to_string()
        .replace('%', "%25")
        .replace(' ', "%20")
        .replace('#', "%23");
    format!("file://{path}#{hash}")
}

/// Loads `page#hash` and returns the attributes of `<body>`, after checking that the page got
/// ready without errors (and, for a non-empty hash, that the hash hooks ran).
pub fn load(dir: &Path, page: &Path, tag: &str, hash: &str) -> BTreeMap<String, String> {
    let dom = chromium(dir, tag, &url(page, hash), &["--dump-dom".to_string()]);
    let a = body_attributes(&dom);
    let get = |k: &str| a.get(k).map(String::as_str);
    assert_eq!(get("data-errors"), Some(""), "{tag}: script errors: {a:?}");
    assert_eq!(get("data-ready"), Some("1"), "{tag}: page not ready: {a:?}");
    if !hash.is_empty() {
        assert_eq!(get("data-hooks"), Some("done"), "{tag}: hash hooks did not run: {a:?}");
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_browser_fails_only_when_required() {
        assert_eq!(availability(true, false), Availability::Run);
        assert_eq!(availability(true, true), Availability::Run);
        assert_eq!(availability(false, false), Availability::Skip);
        assert_eq!(availability(false, true), Availability::Fail);
    }

    #[test]
    fn the_variable_requires_unless_unset_empty_or_zero() {
        assert!(required_by(Some("1")));
        assert!(required_by(Some("yes")));
        assert!(!required_by(None));
        assert!(!required_by(Some("")));
        assert!(!required_by(Some("0")));
    }

    #[test]
    fn a_present_tool_runs_even_when_required() {
        assert!(proceed("t", "/nonexistent/chromium", "", true, true));
        assert!(proceed("t", "/nonexistent/chromium", "", true, false));
    }

    #[test]
    #[should_panic(expected = "/nonexistent/chromium not found, and PAMKIT_REQUIRE_BROWSER requires")]
    fn a_missing_required_tool_fails_the_test() {
        proceed("t", "/nonexistent/chromium", "", false, true);
    }
}
