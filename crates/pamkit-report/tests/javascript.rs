//! The animation page's scripts checked as JavaScript: `node --check` parses each asset. Skipped
//! with a note when `node` is not on PATH (CI need not have it; the browser test in
//! `src/animation.rs` runs the scripts in Chromium either way).

use std::path::Path;
use std::process::Command;

#[test]
fn animation_scripts_parse_with_node_check() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    match Command::new("node").arg("--version").output() {
        Ok(out) if out.status.success() => {}
        _ => {
            eprintln!("note: node not found on PATH, skipping `node --check` of the animation scripts");
            return;
        }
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
