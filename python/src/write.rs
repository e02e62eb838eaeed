//! Writing output files so each appears complete or not at all: a temporary name beside the
//! target, renamed over it when written.

use pamkit_outputs::{FileKind, OutputFile};
use std::path::{Path, PathBuf};

/// Write `files` into `dir` (created if missing); returns their paths.
pub fn write_files(dir: &Path, files: &[OutputFile]) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create folder {}: {e}", dir.display()))?;
    let mut written = Vec::with_capacity(files.len());
    for f in files {
        if f.kind == FileKind::Csv
            && let Some(bad) = f
                .text
                .split([',', '\n'])
                .find(|c| matches!(c.trim(), "NaN" | "inf" | "-inf"))
        {
            return Err(format!("{}: refusing to write a non-finite number ({bad})", f.name));
        }
        let path = dir.join(f.name);
        write_atomic(&path, f.text.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// Write `bytes` to `path` through a temporary file beside it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let done = std::fs::write(&tmp, bytes)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path).map_err(|e| format!("cannot rename {} into place: {e}", path.display()))
        });
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}
