//! Writing result files so that nothing is ever half-written, and no NaN or ∞ is written at all.
//!
//! # Output folders: staged, then committed
//!
//! Every command that writes an `--out` folder opens it with [`OutDir::create`] before any
//! long computation. That checks the folder can take files and makes a hidden staging folder
//! next to it, `.NAME.staging-PID` (inside `--out` as `.pamkit-staging-PID` when only `--out`
//! itself is writable). The command writes every output into the staging folder
//! ([`OutDir::path`]); [`OutDir::commit`] then moves them into `--out`:
//!
//! - `--out` missing: the staging folder is renamed to it, one step.
//! - `--out` present: file by file, each replacing the old file of the same name only now, at
//!   the end; files of `--out` that this run did not write are left alone (so shards of one
//!   study may share a folder). Each replaced file is kept (hard link or copy) until every file
//!   is in place; if any move fails, the moves already made are undone, leaving `--out` as it was.
//!
//! An `OutDir` dropped without a commit (any error, `?` included) removes the staging folder and
//! every folder it created that is empty. Ctrl-C does the same before ending the program
//! ([`stop_on_ctrl_c`] lets a swarm finish its iteration instead). A `kill -9` leaves the
//! staging folder behind, hidden and named by the process id; nothing in `--out` is touched.
//!
//! Files written outside an output folder — swarm checkpoints (`--checkpoint`), which must
//! survive an interrupted run because `--resume` reads them — go through [`write_atomic`]: a
//! temporary file beside the target, renamed over it when complete, removed on failure.
//!
//! # No NaN or ∞
//!
//! [`Csv::write`], [`write_csv_text`] (CSV text built by the library) and [`write_json_text`]
//! (JSON text built by the library) refuse non-finite numbers with an error naming the file and
//! the row and column, or the key path. [`write_json`] takes a `serde_json::Value`, which cannot
//! hold them: `serde_json` turns a non-finite `f64` into `null` when the value is built.
//!
//! # Test hooks
//!
//! Two environment variables make the writers fail on purpose, for the tests of the above:
//! `PAMKIT_TEST_FAIL_WRITE_AFTER_BYTES=N` (the disk fills after N bytes of output files: the
//! write that crosses N stores only what fits, then fails like a full disk) and
//! `PAMKIT_TEST_FAIL_RENAME_AFTER=N` (the commit's moves after the first N fail).

use anyhow::{Context, Result, anyhow, bail};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Bytes written so far through [`write_file`], for the disk-full test hook.
static WRITTEN: AtomicU64 = AtomicU64::new(0);
/// Commit moves made so far, for the rename-failure test hook.
static MOVES: AtomicU64 = AtomicU64::new(0);
/// The staging folders alive: Ctrl-C removes them, messages name their files by the target.
static LIVE: Mutex<Vec<Live>> = Mutex::new(Vec::new());

/// One live staging folder, as [`LIVE`] keeps it.
struct Live {
    /// The staging folder.
    staging: PathBuf,
    /// The output folder it is for.
    target: PathBuf,
    /// The folders its `OutDir` created.
    created: Vec<PathBuf>,
}

/// `path` as messages show it: a staged file by its final place in the output folder.
fn shown(path: &Path) -> PathBuf {
    let live = LIVE.lock().ok();
    let found = live.as_ref().and_then(|l| {
        l.iter()
            .find_map(|x| path.strip_prefix(&x.staging).ok().map(|rel| x.target.join(rel)))
    });
    found.unwrap_or_else(|| path.to_path_buf())
}
/// Whether the running command stops by itself on Ctrl-C (a swarm finishing its iteration).
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// What the first Ctrl-C prints when [`GRACEFUL`] (see [`stop_on_ctrl_c_saying`]).
static STOP_NOTE: std::sync::OnceLock<&'static str> = std::sync::OnceLock::new();
/// Set by the first Ctrl-C when [`GRACEFUL`]: see [`stop_requested`].
static STOP: AtomicBool = AtomicBool::new(false);

/// A test hook's number, `None` when its environment variable is unset.
fn hook(name: &str) -> std::io::Result<Option<u64>> {
    match std::env::var(name) {
        Err(_) => Ok(None),
        Ok(v) => v.trim().parse().map(Some).map_err(|_| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{name}={v:?} is not a whole number of bytes"),
            )
        }),
    }
}

/// `std::fs::write`, but honouring `PAMKIT_TEST_FAIL_WRITE_AFTER_BYTES` (see the module docs).
fn write_file(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let Some(limit) = hook("PAMKIT_TEST_FAIL_WRITE_AFTER_BYTES")? else {
        return std::fs::write(path, contents);
    };
    let used = WRITTEN.fetch_add(contents.len() as u64, Ordering::SeqCst);
    let room = limit.saturating_sub(used);
    if contents.len() as u64 <= room {
        return std::fs::write(path, contents);
    }
    std::fs::write(path, &contents[..room as usize])?;
    Err(std::io::Error::new(
        std::io::ErrorKind::StorageFull,
        "no space left on device (simulated by PAMKIT_TEST_FAIL_WRITE_AFTER_BYTES)",
    ))
}

/// Write `contents` to `path` atomically: a temporary `.NAME.tmp-PID` beside it, renamed over
/// `path` when complete and removed if anything fails. Creates missing parent folders.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
    }
    let tmp = temp_beside(path);
    let done = write_file(&tmp, contents)
        .with_context(|| format!("cannot write {}", shown(path).display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path).with_context(|| format!("cannot rename {} into place", shown(path).display()))
        });
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// The temporary name `write_atomic` uses for `path`: `.NAME.tmp-PID` in the same folder.
fn temp_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Make sure a single output file (e.g. `--checkpoint`) can be written before any long
/// computation, without creating anything: not a folder, and the nearest existing folder on
/// its way takes a probe file. The error names the flag and the path.
pub fn ensure_writable_file(flag: &str, path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!("{flag}: {} is a folder, not a file", path.display());
    }
    let mut dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    while !dir.as_os_str().is_empty() && !dir.exists() {
        dir = dir.parent().map(Path::to_path_buf).unwrap_or_default();
    }
    let shown = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        &dir
    };
    if !shown.is_dir() {
        bail!("{flag}: {} is a file, not a folder", shown.display());
    }
    probe(shown).with_context(|| format!("{flag}: cannot write into {}", shown.display()))
}

/// Write and remove a probe file in `dir`.
fn probe(dir: &Path) -> std::io::Result<()> {
    let p = dir.join(format!(".pamkit-probe-{}", std::process::id()));
    std::fs::write(&p, b"")?;
    std::fs::remove_file(&p)
}

/// Pretty JSON of `value`, written atomically to `path`. A `Value` holds finite numbers only.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// JSON text made elsewhere (the library's part files), checked by [`check_json_text`] and
/// written atomically.
pub fn write_json_text(path: &Path, text: &str) -> Result<()> {
    check_json_text(text).map_err(|e| anyhow!("refusing to write {}: {e}", shown(path).display()))?;
    write_atomic(path, text.as_bytes())
}

/// CSV text made elsewhere (the library's tables), checked by [`check_csv_text`] and written
/// atomically.
pub fn write_csv_text(path: &Path, text: &str) -> Result<()> {
    check_csv_text(text).map_err(|e| anyhow!("refusing to write {}: {e}", shown(path).display()))?;
    write_atomic(path, text.as_bytes())
}

/// The first non-finite number of CSV text (header line, then rows), as "row R (line L),
/// column NAME: VALUE is not a finite number". Quoted cells are text and skipped.
pub fn check_csv_text(text: &str) -> std::result::Result<(), String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    for (r, line) in lines.enumerate() {
        for (c, cell) in csv_cells(line).into_iter().enumerate() {
            let Some(cell) = cell else { continue };
            if cell.trim().parse::<f64>().is_ok_and(|x| !x.is_finite()) {
                let column = header.get(c).map_or_else(|| format!("{}", c + 1), |h| h.to_string());
                return Err(format!(
                    "row {} (line {}), column {column}: {} is not a finite number",
                    r + 1,
                    r + 2,
                    cell.trim()
                ));
            }
        }
    }
    Ok(())
}

/// The cells of one CSV line; `None` for a quoted (text) cell.
fn csv_cells(line: &str) -> Vec<Option<&str>> {
    let mut cells = Vec::new();
    let (mut start, mut quoted, mut in_quotes) = (0, false, false);
    for (i, ch) in line.char_indices() {
        match ch {
            '"' => {
                in_quotes = !in_quotes;
                quoted = true;
            }
            ',' if !in_quotes => {
                cells.push((!quoted).then(|| &line[start..i]));
                (start, quoted) = (i + 1, false);
            }
            _ => {}
        }
    }
    cells.push((!quoted).then(|| &line[start..]));
    cells
}

/// Marks a bare non-finite token (`NaN`, `inf`, `Infinity`, …) found by [`check_json_text`].
const NON_FINITE_MARK: &str = "\u{0}non-finite:";

/// Whether JSON text is valid and free of non-finite numbers; the error names the key path
/// of a bare `NaN`/`inf`/`Infinity` (e.g. `best.jump_height_m`, `evaluations[3]`).
pub fn check_json_text(text: &str) -> std::result::Result<(), String> {
    // Quote every bare word that is a non-finite number, then find the quoted mark's path.
    let mut marked = String::with_capacity(text.len());
    let (mut in_string, mut escaped, mut found) = (false, false, false);
    let mut chars = text.char_indices().peekable();
    while let Some((i, ch)) = chars.next() {
        if in_string {
            marked.push(ch);
            match ch {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        let word_char = |c: char| c.is_ascii_alphanumeric() || "+-.".contains(c);
        if !word_char(ch) {
            in_string = ch == '"';
            marked.push(ch);
            continue;
        }
        let mut end = i + ch.len_utf8();
        while let Some(&(j, c)) = chars.peek().filter(|(_, c)| word_char(*c)) {
            end = j + c.len_utf8();
            chars.next();
        }
        let word = &text[i..end];
        if word.parse::<f64>().is_ok_and(|x| !x.is_finite()) {
            found = true;
            marked.push_str(&format!("\"\\u0000non-finite:{word}\""));
        } else {
            marked.push_str(word);
        }
    }
    let value: serde_json::Value = serde_json::from_str(&marked).map_err(|e| format!("not valid JSON: {e}"))?;
    if !found {
        return Ok(());
    }
    fn find(v: &serde_json::Value, path: &str) -> Option<(String, String)> {
        match v {
            serde_json::Value::String(s) => s
                .strip_prefix(NON_FINITE_MARK)
                .map(|w| (path.to_string(), w.to_string())),
            serde_json::Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| find(x, &format!("{path}[{i}]"))),
            serde_json::Value::Object(o) => o.iter().find_map(|(k, x)| {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                find(x, &p)
            }),
            _ => None,
        }
    }
    let (path, word) = find(&value, "").unwrap_or_default();
    let path = if path.is_empty() {
        "(top level)".to_string()
    } else {
        path
    };
    Err(format!("{path}: {word} is not a finite number"))
}

/// A CSV table: a header of snake_case names with unit suffixes, then rows of numbers.
pub struct Csv {
    /// Column names, e.g. `time_s`, `muscle_pressure_kPa`.
    pub header: Vec<String>,
    /// Rows, one value per column.
    pub rows: Vec<Vec<f64>>,
    /// Columns where NaN means "no value" and is written as an empty cell (see [`Csv::optional`]).
    pub optional: Vec<String>,
}

impl Csv {
    /// An empty table with these columns.
    pub fn new(header: &[&str]) -> Self {
        Self::with_header(header.iter().map(|s| s.to_string()).collect())
    }

    /// An empty table with these column names.
    pub fn with_header(header: Vec<String>) -> Self {
        Self {
            header,
            rows: Vec::new(),
            optional: Vec::new(),
        }
    }

    /// Let these columns have no value in some rows: NaN there is written as an empty cell
    /// (e.g. no encoder truth in a log). Anywhere else, and ±∞ anywhere, a non-finite number
    /// is refused by [`Csv::write`].
    pub fn optional(mut self, columns: &[&str]) -> Self {
        debug_assert!(
            columns.iter().all(|c| self.header.iter().any(|h| h == c)),
            "{columns:?}"
        );
        self.optional.extend(columns.iter().map(|c| c.to_string()));
        self
    }

    /// Append a row (must have one value per column).
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// Whether column `c` may hold NaN for "no value".
    fn is_optional(&self, c: usize) -> bool {
        self.header.get(c).is_some_and(|h| self.optional.contains(h))
    }

    /// The table as text; numbers in shortest round-trip form, NaN of an optional column empty.
    pub fn to_text(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(c, x)| {
                    if x.is_nan() && self.is_optional(c) {
                        String::new()
                    } else {
                        format!("{x}")
                    }
                })
                .collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// Write the table atomically; refuses a non-finite number, naming its row and column.
    pub fn write(&self, path: &Path) -> Result<()> {
        for (r, row) in self.rows.iter().enumerate() {
            let bad = row
                .iter()
                .enumerate()
                .position(|(c, x)| !(x.is_finite() || x.is_nan() && self.is_optional(c)));
            if let Some(c) = bad {
                bail!(
                    "refusing to write {}: row {} (line {}), column {}: {} is not a finite number",
                    shown(path).display(),
                    r + 1,
                    r + 2,
                    self.header.get(c).map_or("?", String::as_str),
                    row[c]
                );
            }
        }
        write_atomic(path, self.to_text().as_bytes())
    }
}

/// Install the process's Ctrl-C handler once: it removes the live staging folders and ends the
/// program (exit code 130), unless a command asked to stop by itself ([`stop_on_ctrl_c`]) and
/// this is the first Ctrl-C.
fn install_ctrl_c() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if GRACEFUL.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
                let note = STOP_NOTE.get().copied().unwrap_or("stopping after this iteration");
                eprintln!("\n{note} (Ctrl-C again to quit now)…");
                return;
            }
            if let Ok(live) = LIVE.lock() {
                for x in live.iter() {
                    remove_staging(&x.staging, &x.created);
                }
            }
            std::process::exit(130);
        });
    });
}

/// Ask for Ctrl-C to set [`stop_requested`] instead of ending the program (a second Ctrl-C
/// still ends it at once, removing the staging folders).
pub fn stop_on_ctrl_c() {
    GRACEFUL.store(true, Ordering::SeqCst);
    install_ctrl_c();
}

/// [`stop_on_ctrl_c`], with the first Ctrl-C printing `note` (what stopping means here).
pub fn stop_on_ctrl_c_saying(note: &'static str) {
    let _ = STOP_NOTE.set(note);
    stop_on_ctrl_c();
}

/// Whether Ctrl-C was pressed after [`stop_on_ctrl_c`].
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Remove a staging folder and then the `created` folders that are empty, deepest first.
fn remove_staging(staging: &Path, created: &[PathBuf]) {
    let _ = std::fs::remove_dir_all(staging);
    for d in created.iter().rev() {
        let _ = std::fs::remove_dir(d);
    }
}

/// An output folder being written: see the module docs. Write into [`OutDir::path`], then
/// [`OutDir::commit`]; dropped uncommitted, it leaves no trace.
pub struct OutDir {
    /// The folder the user asked for (`--out`).
    target: PathBuf,
    /// Where the files are written until the commit.
    staging: PathBuf,
    /// Folders this `OutDir` created (outermost first), removed again if empty on failure.
    created: Vec<PathBuf>,
    /// Whether the commit moved everything into place.
    committed: bool,
}

impl OutDir {
    /// Open the output folder `dir` given by `flag`: check it can take files (a folder or
    /// missing, with a writable parent) and make the staging folder. Creates missing parents.
    pub fn create(flag: &str, dir: &Path) -> Result<OutDir> {
        if dir.exists() && !dir.is_dir() {
            bail!("{flag}: {} is a file, not a folder", dir.display());
        }
        let named = if dir.exists() {
            dir.canonicalize()
                .with_context(|| format!("{flag}: cannot open folder {}", dir.display()))?
        } else {
            dir.to_path_buf()
        };
        let (Some(name), Some(parent)) = (named.file_name(), named.parent()) else {
            bail!("{flag}: {} cannot be an output folder (it has no name)", dir.display());
        };
        let parent = if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            parent
        };
        let mut out = OutDir {
            target: dir.to_path_buf(),
            staging: PathBuf::new(),
            created: Vec::new(),
            committed: false,
        };
        let mut missing: Vec<&Path> = parent
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
            .collect();
        missing.reverse();
        for m in missing.into_iter().filter(|m| !m.exists()) {
            std::fs::create_dir(m).with_context(|| format!("{flag}: cannot create folder {}", m.display()))?;
            out.created.push(m.to_path_buf());
        }
        let pid = std::process::id();
        let beside = parent.join(format!(".{}.staging-{pid}", name.to_string_lossy()));
        let _ = std::fs::remove_dir_all(&beside); // a dead run's of the same process id
        out.staging = match std::fs::create_dir(&beside) {
            Ok(()) => beside,
            Err(_) if dir.is_dir() => {
                // Only `--out` itself is writable: stage inside it.
                let inside = dir.join(format!(".pamkit-staging-{pid}"));
                let _ = std::fs::remove_dir_all(&inside);
                std::fs::create_dir(&inside).with_context(|| format!("{flag}: cannot write into {}", dir.display()))?;
                inside
            }
            Err(e) => {
                return Err(e)
                    .with_context(|| format!("{flag}: cannot create a staging folder in {}", parent.display()));
            }
        };
        if dir.is_dir() {
            probe(dir).with_context(|| format!("{flag}: cannot write into {}", dir.display()))?;
        }
        install_ctrl_c();
        if let Ok(mut live) = LIVE.lock() {
            live.push(Live {
                staging: out.staging.clone(),
                target: out.target.clone(),
                created: out.created.clone(),
            });
        }
        Ok(out)
    }

    /// Where to write the output `rel` (a file name or a relative path with subfolders).
    pub fn path(&self, rel: impl AsRef<Path>) -> PathBuf {
        self.staging.join(rel)
    }

    /// The staging folder itself, for code that writes several files into a folder it is given.
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Where the output `rel` will be after the commit (for messages).
    pub fn final_path(&self, rel: impl AsRef<Path>) -> PathBuf {
        self.target.join(rel)
    }

    /// The folder the outputs go to after the commit, as the user gave it (for messages).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Move every staged file into the output folder (see the module docs): all of them or,
    /// on failure, none, with the old files back in place.
    pub fn commit(mut self) -> Result<()> {
        let files = list_files(&self.staging, Path::new(""))
            .with_context(|| format!("cannot read the staging folder {}", self.staging.display()))?;
        let inside = self.staging.starts_with(&self.target);
        if !self.target.exists() && !inside && move_path(&self.staging, &self.target, true).is_ok() {
            self.finish();
            return Ok(());
        }
        let backups = self.staging.join(".pamkit-replaced");
        let mut undo: Vec<Undo> = Vec::new();
        let moved = files.iter().try_for_each(|rel| {
            let (src, dst) = (self.staging.join(rel), self.target.join(rel));
            let folder = dst.parent().unwrap_or(&self.target);
            let mut missing: Vec<&Path> = folder.ancestors().take_while(|a| !a.exists()).collect();
            missing.reverse();
            for m in missing {
                std::fs::create_dir(m).with_context(|| format!("cannot create folder {}", m.display()))?;
                undo.push(Undo::Created(m.to_path_buf()));
            }
            if dst.is_dir() {
                bail!("cannot replace the folder {} with a file", dst.display());
            }
            if dst.exists() {
                let backup = backups.join(rel);
                if let Some(b) = backup.parent() {
                    std::fs::create_dir_all(b).with_context(|| format!("cannot create folder {}", b.display()))?;
                }
                std::fs::hard_link(&dst, &backup)
                    .or_else(|_| std::fs::copy(&dst, &backup).map(|_| ()))
                    .with_context(|| format!("cannot keep the old {} aside", dst.display()))?;
                move_path(&src, &dst, true).with_context(|| format!("cannot move {} into place", dst.display()))?;
                undo.push(Undo::Replaced(dst, backup));
            } else {
                move_path(&src, &dst, true).with_context(|| format!("cannot move {} into place", dst.display()))?;
                undo.push(Undo::Added(dst));
            }
            Ok(())
        });
        if let Err(e) = moved {
            for u in undo.into_iter().rev() {
                match u {
                    Undo::Created(d) => drop(std::fs::remove_dir(d)),
                    Undo::Added(f) => drop(std::fs::remove_file(f)),
                    Undo::Replaced(f, backup) => drop(move_path(&backup, &f, false)),
                }
            }
            return Err(e.context(format!(
                "{} left as it was; the new outputs were not kept",
                self.target.display()
            )));
        }
        let _ = std::fs::remove_dir_all(&self.staging);
        self.finish();
        Ok(())
    }

    /// Mark the commit done and forget the staging folder for Ctrl-C.
    fn finish(&mut self) {
        self.committed = true;
        if let Ok(mut live) = LIVE.lock() {
            live.retain(|x| x.staging != self.staging);
        }
    }
}

impl Drop for OutDir {
    /// Uncommitted: remove the staging folder and the folders this `OutDir` created, if empty.
    fn drop(&mut self) {
        if !self.committed {
            remove_staging(&self.staging, &self.created);
            self.finish();
        }
    }
}

/// One step of a commit, to undo if a later one fails.
enum Undo {
    /// A folder made for the outputs.
    Created(PathBuf),
    /// A new file where there was none.
    Added(PathBuf),
    /// A file put over an old one, kept at the second path.
    Replaced(PathBuf, PathBuf),
}

/// The files under `root/rel`, as paths relative to `root`, sorted.
fn list_files(root: &Path, rel: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(root.join(rel))?.collect::<std::io::Result<_>>()?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let r = rel.join(e.file_name());
        if e.file_type()?.is_dir() {
            files.extend(list_files(root, &r)?);
        } else {
            files.push(r);
        }
    }
    Ok(files)
}

/// Rename `src` to `dst`, copying (through a temporary file beside `dst`) when they are on
/// different file systems. A `counted` move honours `PAMKIT_TEST_FAIL_RENAME_AFTER`.
fn move_path(src: &Path, dst: &Path, counted: bool) -> std::io::Result<()> {
    if counted
        && let Some(n) = hook("PAMKIT_TEST_FAIL_RENAME_AFTER")?
        && MOVES.fetch_add(1, Ordering::SeqCst) >= n
    {
        return Err(std::io::Error::other(
            "rename failed (simulated by PAMKIT_TEST_FAIL_RENAME_AFTER)",
        ));
    }
    match std::fs::rename(src, dst) {
        Err(e) if e.kind() == std::io::ErrorKind::CrossesDevices && src.is_file() => {
            let tmp = temp_beside(dst);
            let copied = std::fs::copy(src, &tmp).and_then(|_| std::fs::rename(&tmp, dst));
            if copied.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            copied
        }
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh empty folder under the system's temporary folder.
    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("pamkit-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Every entry under `dir`, relative, sorted (hidden ones included).
    fn tree(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = list_files(dir, Path::new(""))
            .unwrap()
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn csv_text_with_a_non_finite_cell_is_refused_by_row_and_column() {
        assert_eq!(check_csv_text("t_s,x_m\n0,1\n0.5,2.5e-3\n"), Ok(()));
        let e = check_csv_text("t_s,x_m,phase\n0,1,flight\n0.5,NaN,flight\n").unwrap_err();
        assert!(e.contains("row 2 (line 3), column x_m: NaN"), "{e}");
        let e = check_csv_text("a,b\n-inf,1\n").unwrap_err();
        assert!(e.contains("column a: -inf"), "{e}");
        // Quoted cells are labels, never numbers.
        assert_eq!(check_csv_text("design,t\n\"inf, really\",3\n"), Ok(()));
        let mut csv = Csv::new(&["t_s", "f_N"]);
        csv.push(vec![0.0, 1.0]);
        csv.push(vec![1.0, f64::INFINITY]);
        let dir = scratch("csv");
        let e = csv.write(&dir.join("f.csv")).unwrap_err().to_string();
        assert!(
            e.contains("f.csv") && e.contains("row 2") && e.contains("column f_N: inf"),
            "{e}"
        );
        assert!(tree(&dir).is_empty(), "nothing written: {:?}", tree(&dir));
        // NaN in a column declared optional is an empty cell; ∞ there is still refused.
        let mut csv = Csv::new(&["t_s", "truth_m"]).optional(&["truth_m"]);
        csv.push(vec![0.0, f64::NAN]);
        assert_eq!(csv.to_text(), "t_s,truth_m\n0,\n");
        csv.write(&dir.join("ok.csv")).unwrap();
        csv.push(vec![f64::NAN, 1.0]);
        assert!(
            csv.write(&dir.join("t.csv"))
                .unwrap_err()
                .to_string()
                .contains("column t_s")
        );
        csv.rows[1] = vec![1.0, f64::NEG_INFINITY];
        assert!(
            csv.write(&dir.join("t.csv"))
                .unwrap_err()
                .to_string()
                .contains("column truth_m: -inf")
        );
        assert_eq!(tree(&dir), ["ok.csv"]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn json_text_with_a_bare_non_finite_number_is_refused_by_key_path() {
        assert_eq!(
            check_json_text(r#"{"a": [1, -2.5e3, null, true], "s": "NaN inf"}"#),
            Ok(())
        );
        let e = check_json_text(r#"{"best": {"h": [0.1, NaN]}, "s": "x"}"#).unwrap_err();
        assert_eq!(e, "best.h[1]: NaN is not a finite number");
        let e = check_json_text("{\"a\": {\"b\\\"\": -Infinity}}").unwrap_err();
        assert!(e.contains("-Infinity"), "{e}");
        assert!(check_json_text("").unwrap_err().contains("not valid JSON"));
        let dir = scratch("json");
        let e = write_json_text(&dir.join("p.json"), "[inf]").unwrap_err().to_string();
        assert!(e.contains("p.json") && e.contains("[0]: inf"), "{e}");
        assert!(tree(&dir).is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_commit_replaces_files_one_by_one_and_keeps_the_others() {
        let root = scratch("commit");
        let target = root.join("a/b/out");
        // A new folder: the staging folder becomes it, with its subfolder.
        let out = OutDir::create("--out", &target).unwrap();
        write_atomic(&out.path("x.txt"), b"new x").unwrap();
        write_atomic(&out.path("sub/y.txt"), b"new y").unwrap();
        assert!(!target.exists(), "nothing in place before the commit");
        out.commit().unwrap();
        assert_eq!(tree(&target), ["sub/y.txt", "x.txt"]);
        // An existing folder: x replaced, z added, sub/y untouched.
        std::fs::write(target.join("keep.txt"), b"mine").unwrap();
        let out = OutDir::create("--out", &target).unwrap();
        write_atomic(&out.path("x.txt"), b"newer x").unwrap();
        write_atomic(&out.path("z.txt"), b"z").unwrap();
        assert_eq!(
            std::fs::read(target.join("x.txt")).unwrap(),
            b"new x",
            "old file kept until the end"
        );
        out.commit().unwrap();
        assert_eq!(std::fs::read(target.join("x.txt")).unwrap(), b"newer x");
        assert_eq!(std::fs::read(target.join("sub/y.txt")).unwrap(), b"new y");
        assert_eq!(tree(&target), ["keep.txt", "sub/y.txt", "x.txt", "z.txt"]);
        assert_eq!(
            std::fs::read_dir(root.join("a/b")).unwrap().count(),
            1,
            "no staging folder left beside the output"
        );
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn an_uncommitted_output_folder_leaves_nothing_not_even_the_folders_it_made() {
        let root = scratch("drop");
        let target = root.join("new/deeper/out");
        {
            let out = OutDir::create("--out", &target).unwrap();
            write_atomic(&out.path("half.csv"), b"t\n1\n").unwrap();
        }
        assert!(!root.join("new").exists(), "created parents removed");
        assert!(tree(&root).is_empty());
        std::fs::write(root.join("file"), b"").unwrap();
        let e = OutDir::create("--out", &root.join("file")).err().unwrap().to_string();
        assert!(e.contains("--out") && e.contains("is a file"), "{e}");
        let e = OutDir::create("--out", &root.join("file/under"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("--out"), "{e}");
        assert!(ensure_writable_file("--checkpoint", &root).is_err());
        assert!(ensure_writable_file("--checkpoint", &root.join("not/yet/ck.json")).is_ok());
        assert!(!root.join("not").exists(), "the check creates nothing");
        std::fs::remove_dir_all(&root).ok();
    }
}
