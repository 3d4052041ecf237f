//! The `verify` binary on bad command lines: a non-zero exit, exactly one
//! `error:` line on stderr, and no panic. Every run writes into its own
//! temporary folder, never into the repository's `reports/`.

use std::path::PathBuf;
use std::process::Output;

/// A fresh, empty temporary output folder for one test.
fn fresh_out(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("verify-cli-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `verify --out <temp> <args>` and removes the folder afterwards.
fn verify(tag: &str, args: &[&str]) -> Output {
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
fn fails(tag: &str, args: &[&str], code: i32, expected: &[&str]) -> String {
    let output = verify(tag, args);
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

/// Exit code of a usage error (as clap's).
const USAGE: i32 = 2;

#[test]
fn list_shows_every_case_and_its_parameters() {
    let output = verify("list", &["list"]);
    assert!(output.status.success(), "{output:?}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    for name in ["mls-1d", "mls-2d", "vortex"] {
        assert!(
            stdout.lines().any(|line| line.starts_with(name)),
            "{name} missing:\n{stdout}"
        );
    }
    for text in [
        "parameters (--set NAME=VALUE):",
        "sigma   float in [0.1, 4], default 1.5: run the convergence study at this sigma only",
        "degree  integer in [1, 3], default 2: basis degree of the convergence study",
        "n      integer in [8, 1024]",
        "cfl    float in [0.01, 1], default 0.4",
        "t_end  float in [1e-9, 1000], default 5",
    ] {
        assert!(stdout.contains(text), "`{text}` missing:\n{stdout}");
    }
}

#[test]
fn unknown_size_is_a_usage_error() {
    fails(
        "size",
        &["--size", "huge", "run", "mls-1d"],
        USAGE,
        &["huge", "quick, small, paper"],
    );
}

#[test]
fn unknown_case_lists_the_valid_names() {
    fails(
        "case",
        &["run", "nosuchcase"],
        USAGE,
        &["nosuchcase", "mls-1d, mls-2d, vortex"],
    );
}

#[test]
fn run_without_a_case_is_a_usage_error() {
    fails("nocase", &["run"], USAGE, &["<CASE>"]);
}

#[test]
fn zero_threads_is_a_usage_error() {
    fails(
        "threads",
        &["--threads", "0", "run", "mls-1d"],
        USAGE,
        &["--threads"],
    );
}

#[test]
fn missing_reference_dir_is_a_usage_error() {
    fails(
        "refdir",
        &["--reference-dir", "/nonexistent", "run", "mls-1d"],
        USAGE,
        &["/nonexistent", "does not exist"],
    );
}

#[test]
fn misspelt_parameter_names_the_key_and_the_accepted_ones() {
    fails(
        "typo",
        &["--set", "sigmaa=1.5", "run", "mls-1d"],
        USAGE,
        &["`sigmaa`", "mls-1d accepts sigma, degree"],
    );
}

#[test]
fn parameter_of_a_case_not_selected_is_unknown() {
    fails(
        "other",
        &["run", "mls-1d", "mls-2d", "--set", "n=32"],
        USAGE,
        &[
            "`n`",
            "mls-1d accepts sigma, degree; mls-2d accepts sigma, degree",
        ],
    );
}

#[test]
fn non_numeric_value_names_key_value_and_range() {
    fails(
        "abc",
        &["--set", "sigma=abc", "run", "mls-1d"],
        USAGE,
        &["`abc`", "`sigma`", "[0.1, 4]"],
    );
}

#[test]
fn value_out_of_range_names_key_value_and_range() {
    fails(
        "negative",
        &["--set", "sigma=-1", "run", "mls-1d"],
        USAGE,
        &["`-1`", "`sigma`", "[0.1, 4]"],
    );
    fails(
        "degree",
        &["--set", "degree=4", "run", "mls-2d"],
        USAGE,
        &["`4`", "`degree`", "[1, 3]"],
    );
    fails(
        "fraction",
        &["--set", "degree=2.5", "run", "mls-1d"],
        USAGE,
        &["`2.5`", "integer", "[1, 3]"],
    );
    fails(
        "n",
        &["--set", "n=4", "run", "vortex"],
        USAGE,
        &["`4`", "`n`", "[8, 1024]"],
    );
    fails(
        "t_end",
        &["--set", "t_end=0", "run", "vortex"],
        USAGE,
        &["`0`", "`t_end`", "[1e-9, 1000]"],
    );
    fails(
        "cfl",
        &["run", "vortex", "--set", "cfl=inf"],
        USAGE,
        &["`inf`", "`cfl`", "finite"],
    );
}

#[test]
fn set_needs_name_equals_value() {
    fails(
        "noequals",
        &["--set", "n32", "run", "vortex"],
        USAGE,
        &["n32", "NAME=VALUE"],
    );
    fails(
        "noname",
        &["--set", "=32", "run", "vortex"],
        USAGE,
        &["=32", "name"],
    );
    fails(
        "twice",
        &["--set", "n=32", "--set", "n=64", "run", "vortex"],
        USAGE,
        &["`n`", "more than once"],
    );
}

#[test]
fn sigma_too_small_fails_in_the_solver() {
    let line = fails(
        "singular",
        &["--set", "sigma=0.5", "run", "mls-1d", "--size", "quick"],
        1,
        &["mls-1d", "sigma = 0.5"],
    );
    assert!(
        line.contains("singular") && line.contains("particle"),
        "{line}"
    );
}
