//! The `verify` binary on bad command lines: a non-zero exit, exactly one
//! `error:` line on stderr, and no panic. Every run writes into its own
//! temporary folder, never into the repository's `reports/`.

use std::path::{Path, PathBuf};
use std::process::Output;
use verify::drive::payload::Payload;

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

// ---- Case files, output, checkpoints and resume (issue 7) ----

/// A file in a fresh temporary folder, with `text` in it.
fn temp_file(tag: &str, name: &str, text: &[u8]) -> PathBuf {
    let dir = fresh_out(&format!("{tag}-file"));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("writing a temp file");
    path
}

/// Runs `verify <args>` as given (no `--out` added).
fn verify_raw(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(args)
        .output()
        .expect("running the verify binary")
}

/// Asserts a failure of `verify <args>` (run as given) like [`fails`].
fn fails_raw(args: &[&str], code: i32, expected: &[&str]) -> String {
    let output = verify_raw(args);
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
const SMALL_VORTEX: [&str; 10] = [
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

#[test]
fn show_prints_a_case_file_that_reads_back() {
    let output = verify_raw(&["show", "vortex", "--set", "n=24", "--set", "cfl=0.3"]);
    assert!(output.status.success(), "{output:?}");
    let shown = String::from_utf8_lossy(&output.stdout).to_string();
    for line in [
        "n = 24",
        "cfl = 0.3",
        "sigma = 1.5",
        "degree = 2",
        "reconstruction = \"conservative\"",
        "t_end = 5.0",
        "# ale = \"eulerian\"",
        "# not set: both",
        "# output_every = 1.0",
    ] {
        assert!(
            shown.lines().any(|l| l == line),
            "`{line}` missing:\n{shown}"
        );
    }
    let file = temp_file("show", "vortex.toml", shown.as_bytes());
    let again = verify_raw(&["show", "vortex", "--config", file.to_str().unwrap()]);
    assert!(again.status.success(), "{again:?}");
    assert_eq!(String::from_utf8_lossy(&again.stdout), shown);
    // --set wins over the file.
    let over = verify_raw(&[
        "show",
        "vortex",
        "--config",
        file.to_str().unwrap(),
        "--set",
        "n=40",
    ]);
    assert!(String::from_utf8_lossy(&over.stdout)
        .lines()
        .any(|l| l == "n = 40"));
    let tgv = verify_raw(&["show", "tgv-2d"]);
    let tgv = String::from_utf8_lossy(&tgv.stdout).to_string();
    for key in [
        "re = 100.0",
        "mach = 0.1",
        "shift = 0.2",
        "# n = 50",
        "cfl = 0.4",
        "# reading = \"jump-damping\"",
    ] {
        assert!(tgv.lines().any(|l| l == key), "`{key}` missing:\n{tgv}");
    }
    let _ = std::fs::remove_dir_all(fresh_out("show-file"));
}

#[test]
fn output_every_writes_vtu_files_and_a_pvd_index() {
    let out = fresh_out("vtu");
    let mut args = vec!["--out", out.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend([
        "--set",
        "t_end=0.1",
        "--set",
        "ale=eulerian",
        "--output-every",
        "0.05",
    ]);
    let output = verify_raw(&args);
    assert!(output.status.success(), "{output:?}");
    let vtu = out.join("vortex/vtu");
    let pvd = std::fs::read_to_string(vtu.join("convected-eulerian-symmetric-16.pvd"))
        .expect("pvd index");
    let files: Vec<&str> = pvd
        .lines()
        .filter_map(|l| l.split("file=\"").nth(1)?.split('"').next())
        .collect();
    // t = 0, the first step past 0.05 and t = 0.1, the end (dt is about 0.067).
    assert_eq!(files.len(), 3, "{pvd}");
    for file in &files {
        let bytes = std::fs::read(vtu.join(file)).expect("vtu file");
        assert!(bytes.starts_with(b"<?xml"), "{file}");
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("NumberOfPoints=\"256\""), "{file}");
        assert!(text.contains("Name=\"vorticity\""), "{file}");
    }
    assert!(pvd.contains("timestep=\"0e0\""), "{pvd}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The final checkpoint of every run under `out`, by file name.
/// A checkpoint's bytes with the run's wall time so far (which the harness's
/// payload records) set to zero: all that a straight and a resumed run must
/// share bit for bit.
fn without_wall_time(bytes: &[u8]) -> Vec<u8> {
    fn zeroed<const D: usize>(bytes: &[u8]) -> Option<Vec<u8>> {
        let mut c = sphmls::checkpoint::Checkpoint::<D>::from_bytes(bytes).ok()?;
        let mut payload = Payload::decode(&c.extra, Path::new("checkpoint")).ok()?;
        payload.wall_seconds = 0.0;
        c.extra = payload.encode();
        Some(c.to_bytes())
    }
    zeroed::<2>(bytes)
        .or_else(|| zeroed::<3>(bytes))
        .expect("a readable checkpoint with the driver's data")
}

fn final_states(out: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let dir = out.join("vortex/checkpoints");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ckpt"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            (name, without_wall_time(&std::fs::read(p).unwrap()))
        })
        .collect()
}

#[test]
fn ctrl_c_then_resume_ends_in_the_state_of_an_uninterrupted_run() {
    use std::io::{BufRead, BufReader};
    let straight = fresh_out("straight");
    let mut args = vec!["--out", straight.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--checkpoint-every", "0.04"]);
    let output = verify_raw(&args);
    assert!(output.status.success(), "{output:?}");
    let expected = final_states(&straight);
    assert_eq!(expected.len(), 5, "five configurations run");

    // The same run, stopped with SIGINT during its third simulation.
    let stopped = fresh_out("stopped");
    let mut args = vec!["--out", stopped.to_str().unwrap(), "-v"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--checkpoint-every", "0.04"]);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starting verify");
    // Read to the end: a closed pipe would fail the child's printing.
    let stdout = child.stdout.take().unwrap();
    let mut sent = false;
    for line in BufReader::new(stdout).lines() {
        let line = line.unwrap();
        if !sent && line.contains("convected-eulerian-symmetric-16 step 2 ") {
            let status = std::process::Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status()
                .expect("kill");
            assert!(status.success());
            sent = true;
        }
    }
    assert!(sent, "the run never reached the step to interrupt");
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let partial = final_states(&stopped);
    assert!(partial.len() < 5 && !partial.is_empty(), "{partial:?}");

    let mut args = vec!["--out", stopped.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--checkpoint-every", "0.04"]);
    args.extend(["--resume", stopped.to_str().unwrap()]);
    let output = verify_raw(&args);
    assert!(output.status.success(), "{output:?}");
    let resumed = final_states(&stopped);
    assert_eq!(resumed.len(), expected.len());
    for ((name, a), (other, b)) in expected.iter().zip(&resumed) {
        assert_eq!(name, other);
        assert!(a == b, "{name}: the resumed run ends in another state");
    }

    // A truncated checkpoint is named, and the run exits non-zero.
    let (name, bytes) = &resumed[0];
    let path = stopped.join("vortex/checkpoints").join(name);
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let mut args = vec!["--out", stopped.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--checkpoint-every", "0.04"]);
    args.extend(["--resume", stopped.to_str().unwrap()]);
    fails_raw(&args, 1, &[name.as_str(), "truncated"]);
    // Other parameters than the checkpoint's are refused.
    let mut args = vec!["--out", straight.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--set", "cfl=0.3"]);
    args.extend(["--resume", straight.to_str().unwrap()]);
    fails_raw(&args, 1, &["belongs to", "cfl=0.4", "not to this run"]);
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&stopped);
}

// ---- walls, tgv-3d and hit through the same time loop (issue 7) ----

/// The raw bytes of the array `name` of a `.vtu` file, with its type.
fn vtu_array<'a>(file: &'a [u8], name: &str) -> (&'a str, &'a [u8]) {
    sphmls::vtu::read_array(file, name).unwrap_or_else(|| panic!("no array {name}"))
}

/// The Float64 array `name` of a `.vtu` file.
fn vtu_f64(file: &[u8], name: &str) -> Vec<f64> {
    let (ty, data) = vtu_array(file, name);
    assert_eq!(ty, "Float64", "{name}");
    data.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Runs `verify --out OUT -q ARGS --output-every EVERY` and returns the
/// `.vtu` files of run `stem`, in time order, as listed by its `.pvd`.
fn vtu_outputs(out: &std::path::Path, args: &[&str], every: &str, stem: &str) -> Vec<Vec<u8>> {
    let mut all = vec!["--out", out.to_str().unwrap(), "-q", "--threads", "1"];
    all.extend(args);
    all.extend(["--output-every", every]);
    let output = verify_raw(&all);
    assert!(output.status.success(), "{output:?}");
    let case = args[args.iter().position(|a| *a == "run").unwrap() + 1];
    let vtu = out.join(case).join("vtu");
    let pvd = std::fs::read_to_string(vtu.join(format!("{stem}.pvd"))).expect("pvd index");
    pvd.lines()
        .filter_map(|l| l.split("file=\"").nth(1)?.split('"').next())
        .map(|file| std::fs::read(vtu.join(file)).expect("vtu file"))
        .collect()
}

/// The walls write only their fluid particles, whose state at t = 0 is the
/// start-up state: at rest, rho = 1, p = 1 / (gamma M²).
#[test]
fn walls_output_every_writes_fluid_particles_that_read_back() {
    let out = fresh_out("walls-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "walls",
        "--set",
        "n=8",
        "--set",
        "mach=0.1",
        "--set",
        "riemann=rusanov",
    ];
    let files = vtu_outputs(&out, &args, "0.25", "couette-rusanov-8");
    // t = 0, the first steps past 0.25 and t = 0.5, the end.
    assert_eq!(files.len(), 3);
    let first = &files[0];
    let points = vtu_f64(first, "Points");
    assert_eq!(points.len(), 3 * 8 * 8, "8 columns of 8 fluid particles");
    assert!(points.chunks(3).all(|p| (0.0..=1.0).contains(&p[1])));
    assert!(vtu_f64(first, "density").iter().all(|&r| r == 1.0));
    assert!(vtu_f64(first, "velocity").iter().all(|&u| u == 0.0));
    let p = 1.0 / (1.4 * 0.1 * 0.1);
    assert!(vtu_f64(first, "pressure")
        .iter()
        .all(|&v| (v - p).abs() < 1e-9 * p));
    // At the end the top wall has dragged the fluid along: u grows with y.
    let last = &files[2];
    let (y, u): (Vec<f64>, Vec<f64>) = vtu_f64(last, "Points")
        .chunks(3)
        .zip(vtu_f64(last, "velocity").chunks(3))
        .map(|(x, v)| (x[1], v[0]))
        .unzip();
    let top = (0..y.len()).max_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
    let bottom = (0..y.len()).min_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
    assert!(u[top] > 0.5 && u[bottom] < 0.1, "{} {}", u[top], u[bottom]);
    let _ = std::fs::remove_dir_all(&out);
}

/// The 3D Taylor-Green vortex writes 3D points, 3-component velocity and
/// vorticity; at t = 0 the velocity is that of eq. (32).
#[test]
fn tgv_3d_output_every_writes_3d_fields_that_read_back() {
    let out = fresh_out("tgv-3d-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "tgv-3d",
        "--set",
        "n=8",
        "--set",
        "degree=2",
        "--set",
        "reading=paper",
        "--set",
        "t_end=0.05",
    ];
    let files = vtu_outputs(&out, &args, "0.05", "inviscid-k2-paper-8");
    assert_eq!(files.len(), 2, "t = 0 and t = 0.05");
    let first = &files[0];
    let points = vtu_f64(first, "Points");
    let velocity = vtu_f64(first, "velocity");
    assert_eq!((points.len(), velocity.len()), (3 * 512, 3 * 512));
    for (x, u) in points.chunks(3).zip(velocity.chunks(3)) {
        let exact = [
            x[0].sin() * x[1].cos() * x[2].cos(),
            -x[0].cos() * x[1].sin() * x[2].cos(),
            0.0,
        ];
        for d in 0..3 {
            assert!((u[d] - exact[d]).abs() < 1e-12, "{u:?} at {x:?}");
        }
    }
    assert!(vtu_f64(first, "density").iter().all(|&r| r == 1.0));
    let vorticity = vtu_f64(first, "vorticity");
    assert_eq!(vorticity.len(), 3 * 512);
    assert!(vorticity.iter().any(|w| w.abs() > 0.5));
    let text = String::from_utf8_lossy(&files[1]);
    let time: f64 = text
        .split("Name=\"TimeValue\"")
        .nth(1)
        .and_then(|t| t.split('>').nth(1)?.split('<').next()?.parse().ok())
        .expect("a TimeValue");
    assert!((time - 0.05).abs() < 1e-12, "{time}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Decaying turbulence, run in fixed steps, writes its particles too.
#[test]
fn hit_output_every_writes_files_that_read_back() {
    let out = fresh_out("hit-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "hit",
        "--set",
        "degree=2",
        "--set",
        "reading=paper",
    ];
    let files = vtu_outputs(&out, &args, "1e-9", "k2-paper-16");
    assert_eq!(files.len(), 5, "t = 0 and each of the four steps");
    for file in &files {
        let rho = vtu_f64(file, "density");
        assert_eq!(rho.len(), 4096);
        let mean = rho.iter().sum::<f64>() / 4096.0;
        assert!(
            (mean - 1.0).abs() < 0.05 && rho.iter().all(|&r| r > 0.0),
            "{mean}"
        );
        assert_eq!(vtu_f64(file, "vorticity").len(), 3 * 4096);
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The cylinder writes its fluid particles only, none of the ghosts inside
/// the body or beyond the far field; at t = 0 they hold the free stream of
/// the impulsive start, after a few local steps the wall has slowed the
/// flow next to it.
#[test]
fn cylinder_output_every_writes_fluid_particles_that_read_back() {
    let out = fresh_out("cylinder-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "cylinder-40",
        "--set",
        "riemann=rusanov",
        "--set",
        "steps=4",
    ];
    let files = vtu_outputs(&out, &args, "1e-9", "rusanov-40");
    assert_eq!(files.len(), 5, "t = 0 and each of the four steps");
    for file in &files {
        let points = vtu_f64(file, "Points");
        assert_eq!(points.len(), 3 * 40 * 18, "40 around, 18 rings");
        assert!(points
            .chunks(3)
            .all(|x| (0.5..8.0).contains(&x[0].hypot(x[1]))));
    }
    let first = &files[0];
    assert!(vtu_f64(first, "density").iter().all(|&r| r == 1.0));
    let velocity = vtu_f64(first, "velocity");
    assert!(velocity.chunks(3).all(|u| u == [1.0, 0.0, 0.0]));
    let last = &files[4];
    let near_wall: Vec<f64> = vtu_f64(last, "Points")
        .chunks(3)
        .zip(vtu_f64(last, "velocity").chunks(3))
        .filter(|(x, _)| x[0].hypot(x[1]) < 0.6)
        .map(|(_, u)| u[0].hypot(u[1]))
        .collect();
    assert_eq!(near_wall.len(), 40, "the first ring");
    assert!(near_wall.iter().all(|&s| s < 0.9), "{near_wall:?}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The final checkpoint of every run of `case` under `out`, by file name.
fn case_checkpoints(out: &std::path::Path, case: &str) -> Vec<(String, Vec<u8>)> {
    let dir = out.join(case).join("checkpoints");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ckpt"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            (name, without_wall_time(&std::fs::read(p).unwrap()))
        })
        .collect()
}

/// Runs `case` with `args` straight, then again stopped by SIGINT once `-v`
/// prints the line of step `step` of run `stem`, then resumed: the resumed
/// runs end in the bytes of the straight ones, and so do the report's CSV
/// files `csvs`.
fn interrupt_and_resume(
    tag: &str,
    case: &str,
    args: &[&str],
    stem: &str,
    step: usize,
    csvs: &[&str],
) {
    use std::io::{BufRead, BufReader};
    let with = |out: &std::path::Path, extra: &[&str]| {
        let mut all: Vec<String> = vec!["--out".into(), out.to_str().unwrap().into()];
        all.extend(["--threads", "1", "run", case].map(String::from));
        all.extend(args.iter().map(|a| a.to_string()));
        all.extend(extra.iter().map(|a| a.to_string()));
        all
    };
    let straight = fresh_out(&format!("{tag}-straight"));
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(with(&straight, &["-q"]))
        .output()
        .unwrap();
    assert!(output.status.success(), "{output:?}");
    let expected = case_checkpoints(&straight, case);
    assert!(!expected.is_empty());

    let stopped = fresh_out(&format!("{tag}-stopped"));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(with(&stopped, &["-v"]))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starting verify");
    let mut sent = false;
    let marker = format!(" {stem} step {step} ");
    for line in BufReader::new(child.stdout.take().unwrap()).lines() {
        if !sent && line.unwrap().contains(&marker) {
            let status = std::process::Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status()
                .expect("kill");
            assert!(status.success());
            sent = true;
        }
    }
    assert!(sent, "the run never printed `{marker}`");
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let partial = case_checkpoints(&stopped, case);
    assert!(
        !partial.is_empty() && partial != expected,
        "{tag}: not interrupted"
    );

    let resume = ["-q", "--resume", stopped.to_str().unwrap()];
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(with(&stopped, &resume))
        .output()
        .unwrap();
    assert!(output.status.success(), "{output:?}");
    let resumed = case_checkpoints(&stopped, case);
    assert_eq!(resumed.len(), expected.len(), "{tag}");
    for ((name, a), (other, b)) in expected.iter().zip(&resumed) {
        assert_eq!(name, other);
        assert!(
            a == b,
            "{tag} {name}: the resumed run ends in another state"
        );
    }
    let header = |out: &std::path::Path| {
        let path = out.join(case).join("report.md");
        let md =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        md.lines()
            .find(|l| l.contains("**wall time:**"))
            .unwrap_or_default()
            .to_string()
    };
    assert!(
        header(&stopped).contains("of it in earlier processes, resumed from their checkpoints"),
        "{tag}: the resumed report does not count the interrupted process: {}",
        header(&stopped)
    );
    assert!(!header(&straight).contains("earlier processes"), "{tag}");
    for csv in csvs {
        let read = |out: &std::path::Path| {
            let path = out.join(case).join(csv);
            std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        };
        assert!(
            read(&straight) == read(&stopped),
            "{tag} {csv}: the resumed run reports other numbers"
        );
    }
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&stopped);
}

#[test]
fn walls_resume_after_ctrl_c_is_bit_for_bit() {
    let args = [
        "--size",
        "quick",
        "--set",
        "n=8",
        "--set",
        "mach=0.1",
        "--set",
        "riemann=rusanov",
        "--checkpoint-every",
        "0.1",
    ];
    // Stopped in the Poiseuille start-up, the second of five runs.
    interrupt_and_resume(
        "walls-resume",
        "walls",
        &args,
        "poiseuille-rusanov-8",
        50,
        &[],
    );
}

#[test]
fn tgv_3d_resume_after_ctrl_c_is_bit_for_bit() {
    let args = [
        "--size",
        "quick",
        "--set",
        "n=8",
        "--set",
        "degree=2",
        "--set",
        "reading=paper",
        "--checkpoint-every",
        "0.03",
    ];
    // Stopped in the Re = 1600 run, the second of two.
    interrupt_and_resume(
        "tgv-3d-resume",
        "tgv-3d",
        &args,
        "re1600-k2-paper-8",
        2,
        &[],
    );
}

#[test]
fn hit_resume_after_ctrl_c_is_bit_for_bit() {
    // t/tau = 0.1 is 13 fixed steps at 16³; samples at every fifth.
    let args = [
        "--size",
        "quick",
        "--set",
        "degree=2",
        "--set",
        "reading=paper",
        "--set",
        "t_end=0.1",
        "--checkpoint-every",
        "0.2",
    ];
    interrupt_and_resume("hit-resume", "hit", &args, "k2-paper-16", 6, &[]);
}

/// The steady cylinder stopped in its second run (the low-Mach flux) and
/// resumed: the first run is loaded from its final checkpoint, the second
/// continues its local steps, and both report the residual and drag
/// histories of the straight runs.
#[test]
fn cylinder_40_resume_after_ctrl_c_is_bit_for_bit() {
    let args = [
        "--size",
        "quick",
        "--set",
        "steps=40",
        "--checkpoint-every",
        "0.02",
    ];
    let csvs = [
        "residual.csv",
        "drag-history.csv",
        "table1.csv",
        "fig16-cp.csv",
    ];
    interrupt_and_resume(
        "cylinder-40-resume",
        "cylinder-40",
        &args,
        "rusanov-low-mach-40",
        10,
        &csvs,
    );
}

/// The shedding cylinder, run to a time, keeps its C_D and C_L histories
/// across a stop and a resume.
#[test]
fn cylinder_100_resume_after_ctrl_c_is_bit_for_bit() {
    let args = [
        "--size",
        "quick",
        "--set",
        "t_end=0.3",
        "--checkpoint-every",
        "0.05",
    ];
    let csvs = ["fig17-cd.csv", "fig17-cl.csv", "table2.csv"];
    interrupt_and_resume(
        "cylinder-100-resume",
        "cylinder-100",
        &args,
        "rusanov-low-mach-40",
        10,
        &csvs,
    );
}

#[test]
fn walls_parameters_are_shown_and_checked() {
    let shown = verify_raw(&["show", "walls", "--set", "re=20"]);
    assert!(shown.status.success(), "{shown:?}");
    let shown = String::from_utf8_lossy(&shown.stdout).to_string();
    for line in [
        "# n = 16",
        "sigma = 1.5",
        "degree = 2",
        "reconstruction = \"conservative\"",
        "area = \"symmetric\"",
        "re = 20.0",
        "mach = 0.025",
        "t_end = 0.05",
        "cfl = 0.4",
        "# riemann = \"rusanov\"",
        "wall_ghosts = \"taylor\"",
        "face_gradient = \"corrected\"",
        "jump_damping = 0.0",
        "# output_every = 1.0",
    ] {
        assert!(
            shown.lines().any(|l| l == line),
            "`{line}` missing:\n{shown}"
        );
    }
    fails(
        "walls-re",
        &["run", "walls", "--set", "re=-10"],
        USAGE,
        &["`-10`", "`re`", "of walls", "[0.001, 1e6]"],
    );
    fails(
        "walls-mach",
        &["run", "walls", "--set", "mach=1.5"],
        USAGE,
        &["`1.5`", "`mach`", "[0.001, 0.9]"],
    );
    fails(
        "walls-n",
        &["run", "walls", "--set", "n=4"],
        USAGE,
        &["`4`", "`n`", "[8, 1024]"],
    );
    fails(
        "walls-sigma",
        &["run", "walls", "--set", "sigma=0.6"],
        USAGE,
        &[
            "walls",
            "`sigma` = 0.6",
            "too few neighbours",
            "allowed: sigma >=",
        ],
    );
    fails(
        "walls-area",
        &["run", "walls", "--set", "area=round"],
        USAGE,
        &["`round`", "`area`", "one of symmetric, strong"],
    );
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
