//! Helpers of the command-line tests (`cli_*.rs`): running the `verify`
//! binary in temporary folders and checking its one-line errors.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Output;

/// A fresh, empty temporary output folder for one test.
pub fn fresh_out(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("verify-cli-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `verify --out <temp> <args>` and removes the folder afterwards.
pub fn verify(tag: &str, args: &[&str]) -> Output {
    let out = fresh_out(tag);
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .arg("--out")
        .arg(&out)
        .args(args)
        .output()
        .expect("running the verify binary");
    let _ = std::fs::remove_dir_all(&out);
    output
}

/// Asserts that `verify <args>` exits with `code` and one `error:` line on
/// stderr that contains every one of `expected`; returns that line.
pub fn fails(tag: &str, args: &[&str], code: i32, expected: &[&str]) -> String {
    one_error_line(&verify(tag, args), args, code, expected)
}

/// Exit code of a usage error (as clap's).
pub const USAGE: i32 = 2;

/// A file in a fresh temporary folder, with `text` in it.
pub fn temp_file(tag: &str, name: &str, text: &[u8]) -> PathBuf {
    let dir = fresh_out(&format!("{tag}-file"));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("writing a temp file");
    path
}

/// Runs `verify <args>` as given (no `--out` added).
pub fn verify_raw(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(args)
        .output()
        .expect("running the verify binary")
}

/// Asserts a failure of `verify <args>` (run as given) like [`fails`].
pub fn fails_raw(args: &[&str], code: i32, expected: &[&str]) -> String {
    one_error_line(&verify_raw(args), args, code, expected)
}

/// The one `error:` line on the stderr of `output` (of `verify <args>`),
/// asserted to contain every one of `expected`, with exit code `code`.
fn one_error_line(output: &Output, args: &[&str], code: i32, expected: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    let context = format!(
        "verify {}\nstatus: {:?}\nstderr:\n{stderr}\nstdout:\n{}",
        args.join(" "),
        output.status,
        String::from_utf8_lossy(&output.stdout)
    );
    assert_eq!(output.status.code(), Some(code), "{context}");
    assert!(!stderr.contains("panicked"), "{context}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "expected one line on stderr; {context}");
    assert!(lines[0].starts_with("error: "), "{context}");
    for word in expected {
        assert!(lines[0].contains(word), "missing `{word}`; {context}");
    }
    lines[0].to_string()
}

/// A small vortex run: the symmetric-area configurations at 16², five runs.
pub const SMALL_VORTEX: [&str; 10] = [
    "--size",
    "quick",
    "--threads",
    "1",
    "run",
    "vortex",
    "--set",
    "n=16",
    "--set",
    "area=symmetric",
];
