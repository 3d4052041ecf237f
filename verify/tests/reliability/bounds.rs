//! Blow-ups, the prose of the reports, and the bounds of the inputs
//! checked before any work.

use super::*;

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
    args.extend(&vortex()[4..]);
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
