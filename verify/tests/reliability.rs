//! Nothing a user owns is ever lost (issue 27): the `verify` binary against
//! folders it did not make, links, a second run, refused resumes, a full
//! disk, resumes into another folder, blow-ups, bounds of its inputs, the
//! commit it names and kill -9 at random moments. Every test works in its
//! own temporary folders, at the quick size with small resolutions.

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

/// A quick vortex run of one configuration at 16²: a second or two.
const VORTEX: [&str; 12] = [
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
    "--set",
    "ale=eulerian",
];

/// `verify --out OUT -q <VORTEX> <extra>`.
fn vortex_args<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["--out", path_str(out), "-q"];
    args.extend(VORTEX);
    args.extend(extra);
    args
}

// 1. Folders and files verify did not write.

#[test]
fn a_folder_holding_a_users_file_is_refused_and_kept() {
    let dir = scratch("foreign");
    let out = dir.join("proj");
    std::fs::create_dir_all(out.join("mls-1d")).unwrap();
    std::fs::write(out.join("mls-1d/notes.txt"), "mine").unwrap();
    let args = quick_run(&out, "mls-1d", &[]);
    let line = refused(
        &args,
        &["notes.txt", "which verify did not write", "--force"],
    );
    assert!(!line.contains("README"), "{line}");
    assert_eq!(
        std::fs::read(out.join("mls-1d/notes.txt")).unwrap(),
        b"mine"
    );

    // With --force the report is written beside the file, which stays.
    let mut forced = args.to_vec();
    forced.push("--force");
    succeeds(&forced);
    assert_eq!(
        std::fs::read(out.join("mls-1d/notes.txt")).unwrap(),
        b"mine"
    );
    assert!(out.join("mls-1d/report.md").is_file());
    // And the next run, without --force, still refuses the folder.
    refused(&args, &["notes.txt"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_index_verify_did_not_write_is_refused_and_kept() {
    let dir = scratch("readme");
    let out = dir.join("proj");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("README.md"), "# My project\n").unwrap();
    let args = quick_run(&out, "mls-1d", &[]);
    refused(&args, &["README.md", "was not written by verify"]);
    refused(&["--out", path_str(&out), "index"], &["README.md"]);
    assert_eq!(
        std::fs::read(out.join("README.md")).unwrap(),
        b"# My project\n"
    );
    assert!(!out.join("mls-1d").exists(), "nothing ran");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_report_folder_of_an_earlier_verify_is_accepted() {
    // A case folder without a marker (as the committed reports/) is verify's
    // when its report names all its files.
    let dir = scratch("legacy");
    let out = dir.join("out");
    let args = quick_run(&out, "mls-1d", &[]);
    succeeds(&args);
    std::fs::remove_file(out.join("mls-1d/.verify")).unwrap();
    std::fs::remove_file(out.join(".verify")).unwrap();
    succeeds(&args);
    assert!(out.join("mls-1d/.verify").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn a_link_inside_out_is_refused_and_not_followed() {
    let dir = scratch("link");
    let target = dir.join("users-folder");
    std::fs::create_dir_all(&target).unwrap();
    std::fs::write(target.join("thesis.tex"), "mine").unwrap();
    let out = dir.join("symout");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink(&target, out.join("mls-1d")).unwrap();
    let args = quick_run(&out, "mls-1d", &[]);
    refused(&args, &["symbolic link", "mls-1d"]);
    let mut forced = args.to_vec();
    forced.push("--force");
    refused(&forced, &["symbolic link"]);
    let left: Vec<_> = tree(&target).into_iter().map(|(p, _)| p).collect();
    assert_eq!(left, [PathBuf::from("thesis.tex")]);
    let _ = std::fs::remove_dir_all(&dir);
}

// 2. A second run into the same folder.

#[test]
fn a_second_run_into_the_same_folder_is_refused() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("lock");
    let out = dir.join("out");
    let mut args = vec!["--out", path_str(&out), "-v"];
    args.extend(VORTEX);
    args.extend(["--set", "t_end=0.5", "--output-every", "0.05"]);
    let mut first = verify_cmd(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting verify");
    let mut lines = BufReader::new(first.stdout.take().unwrap()).lines();
    assert!(
        lines.any(|l| l.unwrap().contains(" step 2 ")),
        "the first run never stepped"
    );
    let second = vortex_args(&out, &["--set", "t_end=0.5"]);
    let pid = format!("(pid {})", first.id());
    refused(&second, &["another verify run holds", &pid]);
    // Read to the end: a closed pipe would fail the first run's printing.
    lines.for_each(drop);
    let output = first.wait_with_output().unwrap();
    assert!(output.status.success(), "{output:?}");
    assert_pvds_complete(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

// 3. and 4. A refused or failed run leaves the earlier report whole.

/// The report files of a case folder (not its run state), with their bytes.
fn report_files(case_dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    tree(case_dir)
        .into_iter()
        .filter(|(path, _)| path.components().count() == 1)
        .collect()
}

#[test]
fn a_refused_resume_leaves_the_earlier_report() {
    let dir = scratch("resume-refused");
    let out = dir.join("out");
    succeeds(&vortex_args(
        &out,
        &["--set", "t_end=0.2", "--checkpoint-every", "0.1"],
    ));
    let before = report_files(&out.join("vortex"));
    assert!(before.iter().any(|(p, _)| p.ends_with("report.md")));
    assert!(before.len() > 3, "{before:?}");
    let resume = vortex_args(
        &out,
        &[
            "--set",
            "t_end=0.2",
            "--set",
            "cfl=0.3",
            "--resume",
            path_str(&out),
        ],
    );
    refused(&resume, &["belongs to", "not to this run"]);
    let after = report_files(&out.join("vortex"));
    let names = |files: &[(PathBuf, Vec<u8>)]| -> Vec<PathBuf> {
        files.iter().map(|(p, _)| p.clone()).collect()
    };
    assert_eq!(names(&after), names(&before));
    assert!(after == before, "a report file changed");
    let index = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        index.contains("this run failed; the folder keeps the earlier report"),
        "{index}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_checkpoint_of_an_older_harness_payload_is_refused_naming_both_versions() {
    let dir = scratch("resume-payload-v1");
    let out = dir.join("out");
    let args = ["--set", "t_end=0.2", "--checkpoint-every", "0.1"];
    succeeds(&vortex_args(&out, &args));
    let path = std::fs::read_dir(out.join("vortex/checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "ckpt"))
        .expect("a checkpoint");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut checkpoint = sphmls::checkpoint::Checkpoint::<2>::from_bytes(&bytes).unwrap();
    // Version 1: the driver's record without a version marker, then the case's values.
    let p = Payload::decode(&checkpoint.extra, &path).unwrap();
    checkpoint.extra = vec![p.wall_seconds, p.next_output, p.next_checkpoint, 0.0];
    checkpoint.write(&path).unwrap();
    let mut resume = args.to_vec();
    resume.extend(["--resume", path_str(&out)]);
    let line = refused(
        &vortex_args(&out, &resume),
        &[
            path_str(&path),
            "harness payload version 1",
            "reads version 2",
        ],
    );
    assert!(line.contains("without --resume"), "{line}");
    let _ = std::fs::remove_dir_all(&dir);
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

#[cfg(unix)]
#[test]
fn a_full_disk_leaves_the_earlier_report_and_no_empty_file() {
    let dir = scratch("full");
    let out = dir.join("out");
    succeeds(&vortex_args(&out, &["--set", "t_end=0.2"]));
    let before = report_files(&out.join("vortex"));
    // A file size limit of 8 KiB stands for a full disk: the first .vtu
    // file does not fit. SIGXFSZ is ignored, so the write fails instead.
    let mut args = vortex_args(&out, &["--set", "t_end=0.2", "--output-every", "0.1"]);
    let line = args
        .iter()
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(" ");
    let script = format!(
        "trap '' XFSZ; ulimit -f 16; exec '{}' {line}",
        env!("CARGO_BIN_EXE_verify")
    );
    let output = Command::new("sh").args(["-c", &script]).output().unwrap();
    args.insert(0, "(under ulimit -f)");
    let context = context(&args, &output);
    assert!(!output.status.success(), "{context}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.lines().any(|l| l.starts_with("error: ")),
        "{context}"
    );
    assert!(report_files(&out.join("vortex")) == before, "{context}");
    assert_no_empty_files(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resuming_into_another_folder_brings_the_outputs_the_pvd_lists() {
    let dir = scratch("resume-elsewhere");
    let (ra, rb) = (dir.join("ra"), dir.join("rb"));
    let every = ["--set", "t_end=0.2", "--output-every", "0.05"];
    let mut first = every.to_vec();
    first.extend(["--checkpoint-every", "0.05"]);
    succeeds(&vortex_args(&ra, &first));
    let mut resume = first.clone();
    resume.extend(["--resume", path_str(&ra)]);
    succeeds(&vortex_args(&rb, &resume));
    assert_pvds_complete(&rb);
    let listed: usize = pvds(&rb).iter().map(|p| pvd_files(p).len()).sum();
    assert!(listed > 2, "{listed} outputs");
    let _ = std::fs::remove_dir_all(&dir);
}

// 5. Blow-ups and the prose of the reports.

#[test]
fn a_case_whose_runs_all_blow_up_fails_and_shows_in_the_index() {
    let dir = scratch("blowup");
    let out = dir.join("out");
    let args = quick_run(
        &out,
        "vortex",
        &[
            "--set",
            "n=16",
            "--set",
            "degree=3",
            "--set",
            "sigma=1.10",
            "--set",
            "ale=lagrangian",
        ],
    );
    refused(&args, &["vortex", "every run blew up"]);
    let index = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(index.contains("every run blew up"), "{index}");
    assert!(index.contains("| ERROR |"), "{index}");
    assert!(!index.contains("No case has been run yet"), "{index}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_report_states_the_parameters_of_the_run_not_the_defaults() {
    let dir = scratch("prose");
    let out = dir.join("out");
    let args = quick_run(
        &out,
        "tgv-2d",
        &[
            "--set",
            "mach=0.3",
            "--set",
            "n=12",
            "--set",
            "t_end=0.05",
            "--set",
            "ale=eulerian",
        ],
    );
    // Gates on the decay may fail at this size: only the text matters here.
    let output = verify(&args);
    let report = std::fs::read_to_string(out.join("tgv-2d/report.md"))
        .unwrap_or_else(|e| panic!("{e}; {}", context(&args, &output)));
    assert!(!report.contains("Mach 0.1"), "{report}");
    assert!(report.contains("Mach 0.3"), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

// 6. Bounds before work.

#[test]
fn inputs_are_bounded_before_any_work() {
    let dir = scratch("bounds");
    let out = dir.join("out");
    let base = ["--size", "quick", "--out", path_str(&out)];
    let threads = refused(
        &[&base[..], &["--threads", "100000", "run", "mls-1d"]].concat(),
        &["8 times"],
    );
    assert!(threads.contains("core"), "{threads}");

    let started = Instant::now();
    refused(
        &[&base[..], &["show", "vortex", "--config", "/dev/zero"]].concat(),
        &["/dev/zero", "larger than 1024 KiB"],
    );
    assert!(started.elapsed() < Duration::from_secs(5));

    let long = dir.join("long.toml");
    std::fs::write(&long, format!("ale = \"{}\"\n", "x".repeat(500_000))).unwrap();
    let line = refused(
        &[&base[..], &["show", "vortex", "--config", path_str(&long)]].concat(),
        &["ale"],
    );
    assert!(line.len() < 2000, "{} characters", line.len());

    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    refused(
        &[
            &base[..],
            &["--reference-dir", path_str(&file), "run", "mls-1d"],
        ]
        .concat(),
        &["is not a directory"],
    );
    assert!(!out.exists(), "nothing was written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_that_needs_more_memory_than_available_is_refused_with_its_estimate() {
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|info| {
            let line = info
                .lines()
                .find(|l| l.starts_with("MemAvailable:"))?
                .to_string();
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map(|kib| kib * 1024.0);
    // 128³ particles at the measured bytes per particle of k = 2 and k = 3
    // (the default): refused at once, before anything is allocated.
    for (case, degree) in [("tgv-3d", 3), ("tgv-3d", 2), ("hit", 3)] {
        let dir = scratch(&format!("memory-{case}-{degree}"));
        let out = dir.join("out");
        let set_degree = format!("degree={degree}");
        let args = [
            "--size",
            "quick",
            "--out",
            path_str(&out),
            "run",
            case,
            "--set",
            "n=128",
            "--set",
            &set_degree,
        ];
        let particles = 128usize.pow(3);
        let needed = particles as f64 * verify::harness::bytes_per_3d_particle(degree);
        if available.is_some_and(|a| a < needed) {
            let started = Instant::now();
            let estimate = format!("needs about {:.1} GB of memory", needed / 1e9);
            let count = format!("({particles} particles)");
            refused(&args, &[case, &count, &estimate, "available here"]);
            assert!(
                started.elapsed() < Duration::from_secs(20),
                "refused before allocating, in {:?}",
                started.elapsed()
            );
            assert!(!out.exists(), "nothing was written");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn a_reference_file_with_a_nan_row_is_refused_naming_file_and_row() {
    let dir = scratch("nan");
    let refs = dir.join("refs");
    let dns = refs.join("tgv_re1600_spectral/spectral_Re1600_512.gdiag");
    std::fs::create_dir_all(dns.parent().unwrap()).unwrap();
    std::fs::write(
        &dns,
        "# t Ek eps enstrophy\n0 0.125 0 0.375\n1 NaN 0.01 0.4\n",
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "--size",
        "quick",
        "-q",
        "--out",
        path_str(&out),
        "--reference-dir",
        path_str(&refs),
        "run",
        "tgv-3d",
        "--set",
        "n=8",
        "--set",
        "t_end=0.05",
    ];
    refused(
        &args,
        &["spectral_Re1600_512.gdiag", "line 3", "not finite"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_folder_named_like_a_checkpoint_is_not_one() {
    let dir = scratch("ckpt-folder");
    let resume = dir.join("runs");
    std::fs::create_dir_all(resume.join("vortex/checkpoints/X.ckpt")).unwrap();
    let out = dir.join("out");
    let args = vortex_args(&out, &["--resume", path_str(&resume)]);
    refused(&args, &["holds no checkpoint"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn sigterm_stops_a_run_at_the_largest_thread_count_allowed() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("sigterm");
    let out = dir.join("out");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (8 * cores).to_string();
    let mut args = vec!["--out", path_str(&out), "-v", "--threads", &threads];
    args.extend(["--size", "quick"]);
    args.extend(&VORTEX[4..]);
    let mut child = verify_cmd(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting verify");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(
        lines.any(|l| l.unwrap().contains(" step 2 ")),
        "never stepped"
    );
    let sent = Instant::now();
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    lines.for_each(drop);
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{output:?}");
    assert!(
        sent.elapsed() < Duration::from_secs(10),
        "{:?}",
        sent.elapsed()
    );

    // During a long set-up (a 48³ cloud) there is nothing to save: it ends
    // at once rather than at the first step.
    let args = [
        "--size",
        "quick",
        "--out",
        path_str(&out),
        "-q",
        "run",
        "tgv-3d",
        "--set",
        "n=48",
    ];
    // The handler is in place once the process has started; on a loaded
    // machine that can take longer than the first delay, and a process the
    // signal ended before its handler was there is started again, later.
    for delay in [500, 2_000, 5_000].map(Duration::from_millis) {
        let child = verify_cmd(&args).stderr(Stdio::piped()).spawn().unwrap();
        std::thread::sleep(delay);
        let sent = Instant::now();
        let status = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let output = child.wait_with_output().unwrap();
        if std::os::unix::process::ExitStatusExt::signal(&output.status) == Some(15) {
            continue;
        }
        assert_eq!(output.status.code(), Some(130), "{output:?}");
        assert!(
            sent.elapsed() < Duration::from_secs(2),
            "{:?}",
            sent.elapsed()
        );
        let _ = std::fs::remove_dir_all(&dir);
        return;
    }
    panic!("verify never installed its SIGTERM handler within 5 s of starting");
}

// 7. The commit the binary was built from.

#[test]
fn reports_and_checkpoints_name_the_commit_of_the_build_from_any_folder() {
    let dir = scratch("commit");
    let out = dir.join("out");
    let args = vortex_args(&out, &["--set", "t_end=0.1", "--checkpoint-every", "0.1"]);
    // Run from a folder outside the repository.
    let output = verify_cmd(&args).current_dir(&dir).output().unwrap();
    assert!(output.status.success(), "{output:?}");
    let git = Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    let head = git
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let report = std::fs::read_to_string(out.join("vortex/report.md")).unwrap();
    let expected = head.unwrap_or_else(|| "unknown".to_string());
    assert!(
        report.contains(&format!("**commit:** `{expected}")),
        "{expected}: {}",
        report.lines().nth(2).unwrap_or_default()
    );
    let checkpoints = tree(&out.join("vortex/checkpoints"));
    assert!(!checkpoints.is_empty());
    for (path, bytes) in checkpoints {
        let checkpoint = sphmls::checkpoint::Checkpoint::<2>::from_bytes(&bytes).unwrap();
        assert!(
            checkpoint.label.contains(&format!("verify {expected}")),
            "{}: {}",
            path.display(),
            checkpoint.label
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

// 8. kill -9 at random moments, then resume.

/// The checkpoints and ParaView files of `case_dir`, the checkpoints without
/// the wall time they record.
fn final_state(case_dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    tree(case_dir)
        .into_iter()
        .filter(|(path, _)| path.components().count() > 1)
        .map(|(path, bytes)| {
            if path.extension().is_some_and(|x| x == "ckpt") {
                let mut checkpoint =
                    sphmls::checkpoint::Checkpoint::<2>::from_bytes(&bytes).expect("whole");
                let mut payload = Payload::decode(&checkpoint.extra, &path).expect("a payload");
                payload.wall_seconds = 0.0;
                checkpoint.extra = payload.encode();
                (path, checkpoint.to_bytes())
            } else {
                (path, bytes)
            }
        })
        .collect()
}

#[test]
fn kill_9_at_random_moments_then_resume_ends_in_the_uninterrupted_bytes() {
    let dir = scratch("kill9");
    // About 4 s of work on one thread, so that the kills (0.15 to 0.9 s into
    // each round) land inside the run on a fast machine too.
    let settings = [
        "--set",
        "t_end=100",
        "--output-every",
        "2.5",
        "--checkpoint-every",
        "0.1",
    ];
    let straight = dir.join("straight");
    succeeds(&vortex_args(&straight, &settings));
    let expected = final_state(&straight.join("vortex"));

    let killed = dir.join("killed");
    succeeds(&vortex_args(&killed, &settings));
    let mut earlier = report_files(&killed.join("vortex"));
    // A seeded linear congruential generator: the same kills on every run.
    let mut seed: u64 = 27;
    let mut next_delay = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        Duration::from_millis(150 + (seed >> 33) % 750)
    };
    let mut kills = 0;
    for round in 0..5 {
        let has_checkpoint = killed.join("vortex/checkpoints").is_dir()
            && round > 0
            && tree(&killed.join("vortex/checkpoints"))
                .iter()
                .any(|(p, _)| p.extension().is_some_and(|x| x == "ckpt"));
        let mut args = vortex_args(&killed, &settings);
        if has_checkpoint {
            args.extend(["--resume", path_str(&killed)]);
        }
        let mut child = verify_cmd(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(next_delay());
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        if child.wait().unwrap().success() {
            // Not killed in time: its report replaced the earlier one.
            earlier = report_files(&killed.join("vortex"));
        }
        assert!(
            report_files(&killed.join("vortex")) == earlier,
            "round {round}: the earlier report changed"
        );
        assert_no_empty_files(&killed);
    }
    assert!(kills >= 2, "only {kills} run(s) were killed");
    let mut args = vortex_args(&killed, &settings);
    args.extend(["--resume", path_str(&killed)]);
    succeeds(&args);
    let resumed = final_state(&killed.join("vortex"));
    let names = |s: &[(PathBuf, Vec<u8>)]| s.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
    assert_eq!(names(&resumed), names(&expected));
    for ((path, a), (_, b)) in expected.iter().zip(&resumed) {
        assert!(a == b, "{}: another state after the kills", path.display());
    }
    assert_pvds_complete(&killed);
    let stray: Vec<_> = tree(&killed)
        .into_iter()
        .filter(|(path, _)| is_scratch(path) && !path.ends_with(".verify.lock"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
