//! The `--out` folder as verify's own: verify writes only into folders it
//! made or whose files it wrote, holds an exclusive lock on the folder for
//! the whole run, and swaps a case's new report in only once it is complete.
//!
//! An owned folder carries a marker file, [`MARKER`]. In the `--out` root it
//! says verify made the folder; in a case folder it also lists the report
//! files verify wrote there. Besides those, a case folder holds the runs'
//! state (`checkpoints/*.ckpt`, `vtu/*.pvd`, `vtu/<run>/*.vtu`) and, while a
//! report is being written, the folder [`STAGING`]. A case folder of an
//! earlier verify without a marker is recognised by its `report.md` and
//! `summary.csv`: the files its report names are verify's.
//!
//! Any other file is foreign: the case is refused, naming it, before
//! anything is deleted, unless `--force` lets verify write beside it (it is
//! then left alone). A symbolic link inside `--out` is always refused: it is
//! never followed, for writing or for deleting.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{ErrorKind, Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

use anyhow::{anyhow, bail, Context as _, Result};

/// Name of the marker file of an owned folder.
pub const MARKER: &str = ".verify";
/// Name of the lock file in the `--out` root.
const LOCK: &str = ".verify.lock";
/// Folder of a case folder where a new report is written before the swap.
pub const STAGING: &str = ".verify-new";
/// Name of the index in the `--out` root.
const INDEX: &str = "README.md";
/// How every index verify writes begins.
pub const INDEX_HEADING: &str = "# Verification reports\n\nIndex regenerated ";
/// Largest marker, report or index file verify reads back (bytes).
const READ_LIMIT: u64 = 16 << 20;

/// The locked `--out` root of a run.
pub struct OutRoot {
    dir: PathBuf,
    force: bool,
    /// Holds the lock until the run ends.
    _lock: File,
}

impl OutRoot {
    /// Creates `dir` (with its marker) or opens it, takes its lock, removes a
    /// half-written index and checks that its index, if any, is verify's.
    /// With `force`, folders and an index verify did not write are accepted.
    pub fn open(dir: &Path, force: bool) -> Result<Self> {
        match fs::metadata(dir) {
            Err(e) if e.kind() == ErrorKind::NotFound => {
                fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
                write_atomic(&dir.join(MARKER), marker_text(&[]).as_bytes())?;
            }
            Err(e) => return Err(e).with_context(|| format!("reading {}", dir.display())),
            Ok(meta) if !meta.is_dir() => bail!("--out {} is not a directory", dir.display()),
            Ok(_) => {}
        }
        let lock = lock(dir)?;
        remove_if_file(&tmp_of(&dir.join(INDEX)))?;
        let root = OutRoot {
            dir: dir.to_path_buf(),
            force,
            _lock: lock,
        };
        root.check_index()?;
        Ok(root)
    }

    /// Refuses an index that verify did not write, before anything runs.
    fn check_index(&self) -> Result<()> {
        let path = self.dir.join(INDEX);
        match fs::symlink_metadata(&path) {
            Err(e) if e.kind() == ErrorKind::NotFound => Ok(()),
            Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
            Ok(meta) if meta.file_type().is_symlink() => Err(link_error(&path)),
            Ok(_) if self.force || is_index(&path) => Ok(()),
            Ok(_) => bail!(
                "{} was not written by verify (it does not begin with verify's index heading); \
                 move it away, choose another --out, or pass --force to replace it",
                path.display()
            ),
        }
    }

    /// Writes the index `README.md` (through a temporary file and a rename).
    pub fn write_index(&self, markdown: &str) -> Result<()> {
        write_atomic(&self.dir.join(INDEX), markdown.as_bytes())
    }

    /// The folder of `case`, checked: refused when it is a link, not a
    /// folder, or holds a file verify did not write (unless `--force`).
    pub fn case_folder(&self, case: &str) -> Result<CaseFolder> {
        let dir = self.dir.join(case);
        let mut folder = CaseFolder {
            dir: dir.clone(),
            owned: BTreeSet::new(),
            foreign: BTreeSet::new(),
            started: SystemTime::now(),
        };
        match fs::symlink_metadata(&dir) {
            Err(e) if e.kind() == ErrorKind::NotFound => return Ok(folder),
            Err(e) => return Err(e).with_context(|| format!("reading {}", dir.display())),
            Ok(meta) if meta.file_type().is_symlink() => return Err(link_error(&dir)),
            Ok(meta) if !meta.is_dir() => bail!(
                "{} is not a folder, and verify writes the report of {case} there; move it away \
                 or choose another --out",
                dir.display()
            ),
            Ok(_) => {}
        }
        let reports = report_files(&dir, case)?;
        let mut foreign = Vec::new();
        for entry in sorted_entries(&dir)? {
            let name = entry.file_name().to_string_lossy().into_owned();
            let kind = entry_kind(&entry.path())?;
            match (name.as_str(), kind) {
                (MARKER | STAGING, _) => {}
                ("checkpoints", Kind::Dir) => {
                    find_foreign(&entry.path(), 0, &["ckpt"], &mut foreign)?
                }
                ("vtu", Kind::Dir) => {
                    find_foreign(&entry.path(), 1, &["pvd", "vtu"], &mut foreign)?
                }
                (_, Kind::File) if reports.contains(&name) => {
                    folder.owned.insert(name);
                }
                (_, Kind::File) => {
                    folder.foreign.insert(name);
                    foreign.push(entry.path());
                }
                _ => foreign.push(entry.path()),
            }
        }
        foreign.sort();
        match foreign.first() {
            Some(first) if !self.force => bail!(
                "{} holds {}, which verify did not write; move it away, choose another --out, or \
                 pass --force to write the report beside it",
                dir.display(),
                first.display()
            ),
            _ => Ok(folder),
        }
    }
}

/// A checked case folder (see [`OutRoot::case_folder`]).
pub struct CaseFolder {
    dir: PathBuf,
    /// Report files at the top of the folder that verify wrote earlier.
    owned: BTreeSet<String>,
    /// Files at the top of the folder that verify did not write (`--force`).
    foreign: BTreeSet<String>,
    /// When the check ran: report files older than this are the earlier run's.
    started: SystemTime,
}

impl CaseFolder {
    /// Makes the folder ready for a run: creates it, removes an unfinished
    /// report and stray temporary files and, unless `keep_run_state` (a run
    /// resumed in place), the earlier runs' checkpoints and ParaView files,
    /// and writes the marker, which [`claim_file`] then extends. Only files
    /// of verify's own names are removed.
    pub fn prepare(&self, keep_run_state: bool) -> Result<()> {
        fs::create_dir_all(&self.dir)
            .with_context(|| format!("creating {}", self.dir.display()))?;
        let staging = self.staging();
        if staging.exists() {
            fs::remove_dir_all(&staging)
                .with_context(|| format!("removing {}", staging.display()))?;
        }
        for (sub, depth, extensions) in [
            ("checkpoints", 0, &["ckpt"][..]),
            ("vtu", 1, &["pvd", "vtu"]),
        ] {
            let path = self.dir.join(sub);
            if path.is_dir() {
                clear_state(&path, depth, extensions, !keep_run_state)?;
            }
        }
        self.write_marker()
    }

    /// Whether the folder holds a report of an earlier run.
    pub fn has_report(&self) -> bool {
        self.dir.join("summary.csv").is_file()
    }

    /// Has `write` write a new report into an empty folder beside the old
    /// one, then swaps it in; when `write` fails,
    /// its files are removed and the old report stays as it was.
    pub fn replace_report(&self, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        let staging = self.staging();
        fs::create_dir_all(&staging).with_context(|| format!("creating {}", staging.display()))?;
        match write(&staging) {
            Ok(()) => self.publish(),
            Err(e) => {
                let _ = fs::remove_dir_all(&staging);
                Err(e)
            }
        }
    }

    fn staging(&self) -> PathBuf {
        self.dir.join(STAGING)
    }

    /// Swaps the staged report in: each new file is renamed over the old one,
    /// then the earlier report files the new report lacks (and that the run
    /// did not rewrite) are removed, and the marker is written.
    fn publish(&self) -> Result<()> {
        let staging = self.staging();
        let mut new = BTreeSet::new();
        for entry in sorted_entries(&staging)? {
            let name = entry.file_name().to_string_lossy().into_owned();
            let to = self.dir.join(&name);
            fs::rename(entry.path(), &to).with_context(|| format!("writing {}", to.display()))?;
            new.insert(name);
        }
        fs::remove_dir(&staging).with_context(|| format!("removing {}", staging.display()))?;
        for name in self.owned.difference(&new) {
            let path = self.dir.join(name);
            let rewritten = fs::metadata(&path)
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= self.started);
            if !rewritten {
                remove_if_file(&path)?;
            }
        }
        self.write_marker()
    }

    /// Writes the marker, listing every file at the top of the folder but
    /// the foreign ones: the report and what the run wrote beside it.
    pub fn write_marker(&self) -> Result<()> {
        let mut names = Vec::new();
        for entry in sorted_entries(&self.dir)? {
            let name = entry.file_name().to_string_lossy().into_owned();
            let ours = name != MARKER && !self.foreign.contains(&name);
            if ours && entry_kind(&entry.path())? == Kind::File {
                names.push(name);
            }
        }
        write_atomic(&self.dir.join(MARKER), marker_text(&names).as_bytes())
    }
}

/// Lists `name` in the marker of the case folder `dir` (creating both when
/// missing) before a run writes that file there while it runs: a run killed
/// before its report is written (SIGKILL, a lost machine) then leaves a
/// folder that verify recognises as its own and resumes into.
pub fn claim_file(dir: &Path, name: &str) -> Result<()> {
    static MARKERS: Mutex<()> = Mutex::new(());
    let _one_at_a_time = MARKERS.lock().unwrap_or_else(|e| e.into_inner());
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let marker = dir.join(MARKER);
    let mut text = match read_limited(&marker, READ_LIMIT, "marker") {
        Ok(text) => text,
        Err(_) if !marker.exists() => marker_text(&[]),
        Err(e) => return Err(e),
    };
    if text.lines().any(|line| line == name) {
        return Ok(());
    }
    if !text.is_empty() && !text.ends_with('\n') {
        text.push('\n');
    }
    text.push_str(name);
    text.push('\n');
    write_atomic(&marker, text.as_bytes())
}

/// What a path is, without following a link.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    File,
    Dir,
    Other,
}

/// The [`Kind`] of `path`; a symbolic link is an error.
fn entry_kind(path: &Path) -> Result<Kind> {
    let meta = fs::symlink_metadata(path).with_context(|| format!("reading {}", path.display()))?;
    let kind = meta.file_type();
    if kind.is_symlink() {
        Err(link_error(path))
    } else if kind.is_dir() {
        Ok(Kind::Dir)
    } else if kind.is_file() {
        Ok(Kind::File)
    } else {
        Ok(Kind::Other)
    }
}

fn link_error(path: &Path) -> anyhow::Error {
    anyhow!(
        "{} is a symbolic link; verify neither follows nor deletes links inside --out: remove \
         the link or choose another --out",
        path.display()
    )
}

/// The entries of `dir`, sorted by name.
fn sorted_entries(dir: &Path) -> Result<Vec<fs::DirEntry>> {
    let read = || format!("reading {}", dir.display());
    let mut entries = fs::read_dir(dir)
        .with_context(read)?
        .collect::<std::io::Result<Vec<_>>>()
        .with_context(read)?;
    entries.sort_by_key(|e| e.file_name());
    Ok(entries)
}

/// Whether `name` is one of verify's run-state files: `*.<ext>` or its
/// temporary `*.<ext>.tmp` for one of `extensions`.
fn is_state_file(name: &str, extensions: &[&str]) -> bool {
    let name = name.strip_suffix(".tmp").unwrap_or(name);
    extensions.iter().any(|ext| {
        name.strip_suffix(ext)
            .is_some_and(|stem| stem.ends_with('.'))
    })
}

/// Collects into `foreign` what under `dir` is not a run-state file of
/// `extensions` in folders at most `depth` levels below it.
fn find_foreign(
    dir: &Path,
    depth: usize,
    extensions: &[&str],
    foreign: &mut Vec<PathBuf>,
) -> Result<()> {
    for entry in sorted_entries(dir)? {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        match entry_kind(&path)? {
            Kind::Dir if depth > 0 => find_foreign(&path, depth - 1, extensions, foreign)?,
            Kind::File if is_state_file(&name, extensions) => {}
            _ => foreign.push(path),
        }
    }
    Ok(())
}

/// Removes under `dir` the temporary run-state files and, with `all`, every
/// run-state file; then the folders left empty. Other files stay.
fn clear_state(dir: &Path, depth: usize, extensions: &[&str], all: bool) -> Result<()> {
    for entry in sorted_entries(dir)? {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        match entry_kind(&path)? {
            Kind::Dir if depth > 0 => clear_state(&path, depth - 1, extensions, all)?,
            Kind::File if is_state_file(&name, extensions) && (all || name.ends_with(".tmp")) => {
                remove_if_file(&path)?
            }
            _ => {}
        }
    }
    if all {
        // Fails, harmlessly, when a file of another name is left in it.
        let _ = fs::remove_dir(dir);
    }
    Ok(())
}

/// The report files of an existing case folder: those its marker lists or,
/// in a folder of an earlier verify without one, `report.md`, `summary.csv`
/// and every file the report names.
fn report_files(dir: &Path, case: &str) -> Result<BTreeSet<String>> {
    match read_limited(&dir.join(MARKER), READ_LIMIT, "marker") {
        Ok(text) => Ok(text
            .lines()
            .filter(|line| !line.starts_with('#') && !line.trim().is_empty())
            .map(str::to_string)
            .collect()),
        Err(_) if !dir.join(MARKER).exists() => Ok(earlier_report_files(dir, case)),
        Err(e) => Err(e),
    }
}

/// See [`report_files`]; empty when `report.md` and `summary.csv` are not
/// verify's.
fn earlier_report_files(dir: &Path, case: &str) -> BTreeSet<String> {
    let report = read_limited(&dir.join("report.md"), READ_LIMIT, "report").unwrap_or_default();
    let summary = read_limited(&dir.join("summary.csv"), READ_LIMIT, "summary").unwrap_or_default();
    if !report.starts_with(&format!("# {case}: ")) || !summary.starts_with("case,size,gate,") {
        return BTreeSet::new();
    }
    let names = fs::read_dir(dir).into_iter().flatten().flatten();
    names
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| name == "report.md" || name == "summary.csv" || names_file(&report, name))
        .collect()
}

/// Whether `text` names the file `name`: as a whole word (a link target or
/// a file mentioned in the prose), or through a pattern with placeholders
/// such as `timeseries-<flux>-<N>.csv`.
fn names_file(text: &str, name: &str) -> bool {
    names_word(text, name)
        || text
            .split(|c: char| c.is_whitespace() || "`()[]".contains(c))
            .filter(|word| word.contains('<'))
            .any(|pattern| fits_pattern(pattern.trim_end_matches(['.', ',', ';']), name))
}

/// Whether `name` is `pattern` with each `<placeholder>` replaced by a
/// non-empty run of letters, digits, `-`, `_` or `.`.
fn fits_pattern(pattern: &str, name: &str) -> bool {
    let Some((literal, rest)) = pattern.split_once('<') else {
        return pattern == name;
    };
    let (Some((_, after)), Some(tail)) = (rest.split_once('>'), name.strip_prefix(literal)) else {
        return false;
    };
    let part = |c: char| c.is_alphanumeric() || "-_.".contains(c);
    let ends = tail.char_indices().skip(1).map(|(k, _)| k);
    !tail.is_empty()
        && ends
            .chain([tail.len()])
            .any(|k| tail[..k].chars().all(part) && fits_pattern(after, &tail[k..]))
}

/// Whether `text` names `name` as a whole word.
fn names_word(text: &str, name: &str) -> bool {
    let part_of_name = |c: char| c.is_alphanumeric() || "-_.".contains(c);
    text.match_indices(name).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let mut after = text[at + name.len()..].chars();
        let ends = match after.next() {
            None => true,
            // A full stop ends a sentence, not the name, unless more follows.
            Some('.') => !after.next().is_some_and(part_of_name),
            Some(c) => !part_of_name(c),
        };
        !before.is_some_and(part_of_name) && ends
    })
}

/// Whether the file at `path` begins as an index verify writes.
fn is_index(path: &Path) -> bool {
    read_limited(path, READ_LIMIT, "index").is_ok_and(|text| text.starts_with(INDEX_HEADING))
}

fn marker_text(names: &[String]) -> String {
    let mut text = String::from(
        "# This folder was made by verify, which may replace the files listed below (and its\n\
         # checkpoints/ and vtu/ files) on its next run. It refuses a folder without this file.\n",
    );
    for name in names {
        text.push_str(name);
        text.push('\n');
    }
    text
}

/// Reads the text file at `path`, refusing one larger than `limit` bytes;
/// errors name it as `what` (e.g. `config file`) and its path.
pub fn read_limited(path: &Path, limit: u64, what: &str) -> Result<String> {
    let shown = path.display();
    let file = File::open(path).with_context(|| format!("cannot read {what} {shown}"))?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        bail!("{what} {shown} is a directory");
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {what} {shown}"))?;
    if bytes.len() as u64 > limit {
        bail!("{what} {shown} is larger than {} KiB", limit >> 10);
    }
    String::from_utf8(bytes).map_err(|_| anyhow!("{what} {shown} is not UTF-8 text"))
}

/// `path` with `.tmp` appended.
fn tmp_of(path: &Path) -> PathBuf {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    PathBuf::from(tmp)
}

/// Writes `bytes` to `path` through `<path>.tmp` and a rename, so `path`
/// holds either its old or its new content, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_of(path);
    let written = fs::write(&tmp, bytes).and_then(|()| fs::rename(&tmp, path));
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written.with_context(|| format!("writing {}", path.display()))
}

fn remove_if_file(path: &Path) -> Result<()> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != ErrorKind::NotFound => {
            Err(e).with_context(|| format!("removing {}", path.display()))
        }
        _ => Ok(()),
    }
}

/// Takes the exclusive lock of `dir` (an advisory `flock` on its lock file,
/// released when the process ends, however it ends) and writes this
/// process's id into the file.
#[cfg(unix)]
fn lock(dir: &Path) -> Result<File> {
    use std::os::unix::io::AsRawFd;
    let path = dir.join(LOCK);
    if fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(link_error(&path));
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    // SAFETY: flock on a descriptor this function owns; no memory is shared.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
        let mut pid = String::new();
        let _ = file.read_to_string(&mut pid);
        let pid = pid.trim();
        bail!(
            "another verify run holds {} (pid {}); wait for it to end or choose another --out",
            dir.display(),
            if pid.is_empty() { "unknown" } else { pid }
        );
    }
    let written = file
        .set_len(0)
        .and_then(|()| writeln!(file, "{}", std::process::id()));
    written.with_context(|| format!("writing {}", path.display()))?;
    Ok(file)
}

/// Without `flock`, the lock file only records the process id.
#[cfg(not(unix))]
fn lock(dir: &Path) -> Result<File> {
    let path = dir.join(LOCK);
    let mut file = OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    writeln!(file, "{}", std::process::id())
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_files_and_named_files_are_recognised() {
        assert!(is_state_file("a-16.ckpt", &["ckpt"]));
        assert!(is_state_file("a-16.ckpt.tmp", &["ckpt"]));
        assert!(!is_state_file("ckpt", &["ckpt"]));
        assert!(!is_state_file("notes.txt", &["pvd", "vtu"]));
        let report = "Data: [errors.csv](errors.csv); last good state in last-good-a-32.csv.";
        assert!(names_file(report, "errors.csv"));
        assert!(names_file(report, "last-good-a-32.csv"));
        assert!(!names_file(report, "good-a-32.csv"));
        assert!(!names_file(report, "errors"));
        assert!(!names_file(report, "notes.txt"));
        let pattern = "Time series: `timeseries-<flux>-<N>.csv`.";
        assert!(names_file(pattern, "timeseries-rusanov-low-mach-16.csv"));
        assert!(!names_file(pattern, "timeseries-.csv"));
        assert!(!names_file(pattern, "notes.csv"));
    }

    #[test]
    fn a_file_claimed_by_a_killed_run_is_not_foreign() {
        let dir = std::env::temp_dir().join(format!("verify-claim-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let root = OutRoot::open(&dir, false).unwrap();
        let case = dir.join("tgv-3d");
        let series = "timeseries-a-16.csv";
        claim_file(&case, series).unwrap();
        fs::write(case.join(series), "t\n").unwrap();
        claim_file(&case, series).unwrap();
        let marker = fs::read_to_string(case.join(MARKER)).unwrap();
        assert_eq!(marker.lines().filter(|l| *l == series).count(), 1);
        assert!(root.case_folder("tgv-3d").is_ok());
        fs::write(case.join("notes.txt"), "mine").unwrap();
        let refused = root
            .case_folder("tgv-3d")
            .err()
            .expect("notes.txt is foreign");
        assert!(refused.to_string().contains("notes.txt"), "{refused}");
        drop(root);
        fs::remove_dir_all(&dir).unwrap();
    }
}
