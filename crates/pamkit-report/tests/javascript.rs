//! The animation page's scripts checked as JavaScript: `node --check` parses each asset. When
//! `node` is not on PATH the test fails under `PAMKIT_REQUIRE_BROWSER=1` (set by `.ci/run`; the
//! machine has Node.js, and `.ci/install-chromium` installs it where missing) and is otherwise
//! skipped with a visible `SKIPPED` line (the browser test in `src/animation.rs` runs the scripts
//! in Chromium either way). The same rule as `browser_test::proceed`, which an integration test
//! cannot reach without the `browser-test` feature.

use std::io::Write;
use std::path::Path;
use std::process::Command;

#[test]
fn animation_scripts_parse_with_node_check() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let present = matches!(Command::new("node").arg("--version").output(), Ok(out) if out.status.success());
    if !present {
        let required = std::env::var("PAMKIT_REQUIRE_BROWSER").is_ok_and(|v| !v.trim().is_empty() && v.trim() != "0");
        assert!(
            !required,
            "node not found on PATH, and PAMKIT_REQUIRE_BROWSER requires the browser tests (node --check of the animation scripts)"
        );
        // Straight to stderr: the harness captures eprintln! of a passing test, which would hide the skip.
        let _ = writeln!(
            std::io::stderr().lock(),
            "SKIPPED animation_scripts_parse_with_node_check: node not found on PATH (Debian package nodejs); set PAMKIT_REQUIRE_BROWSER=1 to make this a failure"
        );
        return;
    }
    // The check itself: a syntax error must fail it.
    let broken = std::env::temp_dir().join(format!("pamkit-node-check-{}.js", std::process::id()));
    std::fs::write(&broken, "(() => { const x = ; })();\n").expect("write the broken script");
    let out = Command::new("node")
        .arg("--check")
        .arg(&broken)
        .output()
        .expect("run node --check");
    let _ = std::fs::remove_file(&broken);
    assert!(!out.status.success(), "node --check accepted a syntax error");

    for name in ["animation-errors.js", "animation.js"] {
        let path = assets.join(name);
        assert!(path.is_file(), "{} is missing", path.display());
        let out = Command::new("node")
            .arg("--check")
            .arg(&path)
            .output()
            .expect("run node --check");
        assert!(
            out.status.success(),
            "node --check {} failed:\n{}{}",
            path.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
