//! The `verify` binary on bad command lines and its listings: a non-zero exit, exactly
//! one `error:` line on stderr, and no panic; `list`, `index`, `--size paper`
//! estimates and a closed pipe.

mod common;

use common::*;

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
        "n                 integer in [8, 1024]",
        "cfl               float in [0.01, 1], default 0.4",
        "t_end             float in [1e-9, 1000], default 5",
        "ale               one of eulerian, lagrangian, default eulerian",
        "re                float in [0.001, 1e6], default 100: Reynolds number",
        "output_every      float in [1e-9, inf), default 1",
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

#[test]
fn ten_bad_inputs_each_get_one_clear_line() {
    // 1. A typo in a key.
    fails(
        "bad-key",
        &["run", "vortex", "--set", "sigmma=1.5"],
        USAGE,
        &[
            "unknown parameter `sigmma`",
            "vortex accepts n, sigma, degree",
        ],
    );
    // 2. A string where a number goes, in a case file.
    let config = temp_file("bad-string", "case.toml", b"n = 16\nsigma = \"wide\"\n");
    fails(
        "bad-string",
        &["run", "vortex", "--config", config.to_str().unwrap()],
        USAGE,
        &["case.toml", "`sigma` must be float in [0.1, 4]", "string"],
    );
    // 3. Sigma 0.1: too few neighbours for the quadratic basis.
    fails(
        "bad-sigma",
        &["run", "vortex", "--set", "sigma=0.1"],
        USAGE,
        &[
            "vortex",
            "`sigma` = 0.1",
            "too few neighbours",
            "allowed: sigma >=",
        ],
    );
    // 4. A negative end time.
    fails(
        "bad-t-end",
        &["run", "tgv-2d", "--set", "t_end=-1"],
        USAGE,
        &["`-1`", "`t_end`", "[1e-9, 1000]"],
    );
    // 5. An unreadable config path.
    fails(
        "bad-config-path",
        &["run", "vortex", "--config", "/nonexistent/case.toml"],
        USAGE,
        &["cannot read config file /nonexistent/case.toml"],
    );
    // 6. A config file that is not TOML.
    let config = temp_file("bad-toml", "case.toml", b"n = = 3\n");
    fails(
        "bad-toml",
        &["run", "vortex", "--config", config.to_str().unwrap()],
        USAGE,
        &["case.toml", "not valid TOML"],
    );
    // 7. A negative viscosity, i.e. a negative Reynolds number.
    fails(
        "bad-re",
        &["run", "tgv-2d", "--set", "re=-100"],
        USAGE,
        &["`-100`", "`re`", "[0.001, 1e6]"],
    );
    // 8. A word not among the choices.
    fails(
        "bad-ale",
        &["run", "vortex", "--set", "ale=sideways"],
        USAGE,
        &["`sideways`", "`ale`", "one of eulerian, lagrangian"],
    );
    // 9. A resume folder that does not exist, and one without checkpoints.
    fails(
        "bad-resume",
        &["run", "vortex", "--resume", "/nonexistent/runs"],
        USAGE,
        &["resume directory /nonexistent/runs does not exist"],
    );
    let empty = fresh_out("empty-resume-dir");
    std::fs::create_dir_all(&empty).unwrap();
    fails(
        "empty-resume",
        &["run", "vortex", "--resume", empty.to_str().unwrap()],
        USAGE,
        &["holds no checkpoint", "vortex/checkpoints"],
    );
    // 10. Output asked of a case without a time loop, and a non-numeric interval.
    fails(
        "bad-output-case",
        &["run", "mls-1d", "--output-every", "1"],
        USAGE,
        &[
            "unknown parameter `output_every`",
            "mls-1d accepts sigma, degree",
        ],
    );
    fails(
        "bad-output-every",
        &["run", "vortex", "--output-every", "often"],
        USAGE,
        &["`often`", "`output_every`", "finite number"],
    );
    // 11. An integer parameter given a fraction in a case file.
    let config = temp_file("bad-int", "case.toml", b"n = 32.5\n");
    fails(
        "bad-int",
        &["run", "vortex", "--config", config.to_str().unwrap()],
        USAGE,
        &["`n` must be integer in [8, 1024]", "float"],
    );
    for tag in [
        "bad-string-file",
        "bad-toml-file",
        "bad-int-file",
        "empty-resume-dir",
    ] {
        let _ = std::fs::remove_dir_all(fresh_out(tag));
    }
}

/// `verify list | head -1`: the reader goes away before verify writes; it
/// ends quietly (no panic, nothing on stderr).
#[test]
fn printing_into_a_closed_pipe_ends_quietly() {
    for args in [&["list"][..], &["show", "tgv-3d"][..]] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("starting verify");
        // Close the read end of stdout before verify has parsed its arguments.
        drop(child.stdout.take());
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.is_empty(), "verify {args:?}: {stderr}");
        #[cfg(unix)]
        {
            use std::os::unix::process::ExitStatusExt;
            let by_sigpipe = output.status.signal() == Some(13);
            assert!(
                output.status.success() || by_sigpipe,
                "verify {args:?}: {:?}",
                output.status
            );
        }
    }
}

/// `--size paper` says up front how long each case will roughly take; the
/// run itself is killed once that line is read.
#[test]
fn paper_size_prints_an_estimate_for_every_case() {
    use std::io::{BufRead, BufReader};
    let out = fresh_out("paper-estimate");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args([
            "--out",
            out.to_str().unwrap(),
            "--size",
            "paper",
            "--threads",
            "2",
            "all",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("starting verify");
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(first.starts_with("note: --size paper"), "{first}");
    assert!(first.contains("with 2 thread(s)"), "{first}");
    for case in [
        "mls-1d",
        "mls-2d",
        "vortex",
        "tgv-2d",
        "walls",
        "tgv-3d",
        "hit",
        "cylinder-40",
        "cylinder-100",
        "cylinder-185",
    ] {
        assert!(
            first.contains(&format!("{case} ~")),
            "{case} missing: {first}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `verify index` rewrites the index of an output folder from what is in it:
/// the gates of its case folders and a link to each report set, running nothing.
#[test]
fn index_rewrites_the_readme_from_the_folders() {
    let out = fresh_out("index");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(["--size", "quick", "--quiet", "--out"])
        .arg(&out)
        .args(["run", "mls-1d"])
        .output()
        .expect("running the verify binary");
    assert!(run.status.success(), "{run:?}");
    std::fs::remove_file(out.join("README.md")).unwrap();
    std::fs::create_dir_all(out.join("a-set")).unwrap();
    std::fs::write(out.join("a-set/README.md"), "# another set\n").unwrap();
    let index = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .arg("--out")
        .arg(&out)
        .arg("index")
        .output()
        .expect("running the verify binary");
    assert!(index.status.success(), "{index:?}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("[a-set](a-set/README.md)"), "{readme}");
    assert!(
        readme.contains("| [mls-1d](mls-1d/report.md) | quick |"),
        "{readme}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
