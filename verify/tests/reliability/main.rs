//! Nothing a user owns is ever lost (issue 27): the `verify` binary against
//! folders it did not make, links, a second run, refused resumes, a full
//! disk, resumes into another folder, blow-ups, bounds of its inputs, the
//! commit it names and kill -9 at random moments. Every test works in its
//! own temporary folders, at the quick size with small resolutions; the
//! helpers they share are here.

mod bounds;
#[path = "../common/mod.rs"]
mod common;
mod folders;
mod kills;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use verify::drive::payload::Payload;

/// A fresh, empty temporary folder for one test.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("verify-rel-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temporary folder");
    dir
}

/// The `verify` binary with `args`.
fn verify_cmd(args: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_verify"));
    cmd.args(args);
    cmd
}

fn verify(args: &[&str]) -> Output {
    verify_cmd(args).output().expect("running verify")
}

/// What a test prints when an assertion about `output` fails.
fn context(args: &[&str], output: &Output) -> String {
    format!(
        "verify {}\nstatus: {:?}\nstderr:\n{}\nstdout:\n{}",
        args.join(" "),
        output.status,
        String::from_utf8_lossy(&output.stderr),
        String::from_utf8_lossy(&output.stdout)
    )
}

/// Runs `verify <args>`, asserts that it succeeds.
fn succeeds(args: &[&str]) -> Output {
    let output = verify(args);
    assert!(output.status.success(), "{}", context(args, &output));
    output
}

/// Runs `verify <args>`, asserts a non-zero exit with one `error:` line on
/// stderr holding each of `expected`, and returns that line.
fn refused(args: &[&str], expected: &[&str]) -> String {
    let output = verify(args);
    let context = context(args, &output);
    assert!(!output.status.success(), "{context}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{context}");
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 1, "one error line; {context}");
    for word in expected {
        assert!(errors[0].contains(word), "missing `{word}`; {context}");
    }
    errors[0].to_string()
}

fn path_str(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 temporary path")
}

/// `--size quick -q --out <out> run <case> <extra>`.
fn quick_run<'a>(out: &'a Path, case: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["--size", "quick", "-q", "--out", path_str(out), "run", case];
    args.extend(extra);
    args
}

/// Every file under `dir` with its bytes, by path relative to `dir`.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).expect("readable folder") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let bytes = std::fs::read(&path).expect("readable file");
                files.push((path.strip_prefix(dir).unwrap().to_path_buf(), bytes));
            }
        }
    }
    files.sort();
    files
}

/// The `.vtu` files a `.pvd` lists, relative to its folder.
fn pvd_files(pvd: &Path) -> Vec<String> {
    let xml = std::fs::read_to_string(pvd).expect("readable .pvd");
    xml.split("file=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .map(str::to_string)
        .collect()
}

/// Every `.pvd` file under `dir`.
fn pvds(dir: &Path) -> Vec<PathBuf> {
    tree(dir)
        .into_iter()
        .map(|(path, _)| dir.join(path))
        .filter(|path| path.extension().is_some_and(|x| x == "pvd"))
        .collect()
}

/// Asserts that every `.pvd` under `dir` lists only files that exist.
fn assert_pvds_complete(dir: &Path) {
    let found = pvds(dir);
    assert!(!found.is_empty(), "no .pvd under {}", dir.display());
    for pvd in found {
        for file in pvd_files(&pvd) {
            let path = pvd.parent().unwrap().join(&file);
            assert!(path.is_file(), "{} lists missing {file}", pvd.display());
        }
    }
}

/// A quick vortex run of one configuration at 16², Eulerian: a second or
/// two (`--size quick --threads 1 run vortex --set ...`).
fn vortex() -> Vec<&'static str> {
    let mut args = common::SMALL_VORTEX.to_vec();
    args.extend(["--set", "ale=eulerian"]);
    args
}

/// `verify --out OUT -q <vortex()> <extra>`.
fn vortex_args<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["--out", path_str(out), "-q"];
    args.extend(vortex());
    args.extend(extra);
    args
}

/// The report files of a case folder (not its run state), with their bytes.
fn report_files(case_dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    tree(case_dir)
        .into_iter()
        .filter(|(path, _)| path.components().count() == 1)
        .collect()
}

/// Whether `path` is a temporary file a killed run may leave behind (the
/// next run removes it) or the lock file.
fn is_scratch(path: &Path) -> bool {
    let text = path.to_string_lossy();
    text.ends_with(".tmp") || text.contains(".verify-new") || text.ends_with(".verify.lock")
}

/// Asserts that no file under `dir` but scratch files is empty.
fn assert_no_empty_files(dir: &Path) {
    for (path, bytes) in tree(dir) {
        assert!(
            !bytes.is_empty() || is_scratch(&path),
            "{} is empty",
            path.display()
        );
    }
}
