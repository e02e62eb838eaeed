//! Test support: loads a page in headless Chromium (`/usr/bin/chromium`, Debian package
//! `chromium`, installed by `.ci/install-chromium`) and reads the state the page writes on
//! `<body>` from the dumped DOM (see the hooks of [`animation_html`](crate::animation_html)).
//!
//! Compiled for this crate's tests and, with the `browser-test` feature, for other crates' tests
//! (the CLI's end-to-end test of a simulated jump enables it as a dev-dependency). Every function
//! panics on failure, as a test does: a missing or failing Chromium, a page with script errors.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Where the browser tests expect Chromium.
pub const CHROMIUM: &str = "/usr/bin/chromium";

/// Whether [`CHROMIUM`] exists. When it does not, a browser test is skipped with a note, except
/// under `CI` (the environment variable set), where this panics: CI installs it.
pub fn chromium_available() -> bool {
    if Path::new(CHROMIUM).exists() {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!("{CHROMIUM} is missing although CI is set: .ci/install-chromium should have installed it");
    }
    eprintln!("note: {CHROMIUM} not found, skipping the browser test (install it with .ci/install-chromium)");
    false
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
