//! Checkpoints and `--resume`: a run stopped by Ctrl-C and resumed ends in the
//! bytes of an uninterrupted one, for every case with a time loop.

mod common;

use common::*;
use std::path::Path;
use verify::drive::payload::Payload;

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

#[test]
fn ctrl_c_then_resume_ends_in_the_state_of_an_uninterrupted_run() {
    use std::io::{BufRead, BufReader};
    let straight = fresh_out("straight");
    let mut args = vec!["--out", straight.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--checkpoint-every", "0.04"]);
    let output = verify_raw(&args);
    assert!(output.status.success(), "{output:?}");
    let expected = case_checkpoints(&straight, "vortex");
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
    let partial = case_checkpoints(&stopped, "vortex");
    assert!(partial.len() < 5 && !partial.is_empty(), "{partial:?}");

    let mut args = vec!["--out", stopped.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend(["--set", "t_end=1", "--checkpoint-every", "0.04"]);
    args.extend(["--resume", stopped.to_str().unwrap()]);
    let output = verify_raw(&args);
    assert!(output.status.success(), "{output:?}");
    let resumed = case_checkpoints(&stopped, "vortex");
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

/// How a test stops a run: Ctrl-C, which verify handles, or SIGKILL (a lost
/// machine), which leaves the folder as it was at that instant.
#[derive(Clone, Copy, PartialEq)]
enum Stop {
    Interrupt,
    Kill,
}

/// Runs `case` with `args` straight, then again stopped by `stop` once `-v`
/// prints the line of step `step` of run `stem`, then resumed: the resumed
/// runs end in the bytes of the straight ones, and so do the report's CSV
/// files `csvs`.
fn stop_and_resume(
    tag: &str,
    case: &str,
    args: &[&str],
    (stem, step, stop): (&str, usize, Stop),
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
            let signal = if stop == Stop::Kill { "-KILL" } else { "-INT" };
            let status = std::process::Command::new("kill")
                .args([signal, &child.id().to_string()])
                .status()
                .expect("kill");
            assert!(status.success());
            sent = true;
        }
    }
    assert!(sent, "the run never printed `{marker}`");
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let code = (stop == Stop::Interrupt).then_some(130);
    assert_eq!(output.status.code(), code, "{stderr}");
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
    stop_and_resume(
        "walls-resume",
        "walls",
        &args,
        ("poiseuille-rusanov-8", 50, Stop::Interrupt),
        &[],
    );
}

/// A quick tgv-3d run at 8³ to t = 0.5, checkpointed: two runs of 20 steps.
const TGV_3D_CHECKPOINTED: [&str; 12] = [
    "--size",
    "quick",
    "--set",
    "n=8",
    "--set",
    "degree=2",
    "--set",
    "reading=paper",
    "--set",
    "t_end=0.5",
    "--checkpoint-every",
    "0.03",
];

#[test]
fn tgv_3d_resume_after_ctrl_c_is_bit_for_bit() {
    // Stopped in the Re = 1600 run, the second of two, with 18 of its 20
    // steps left: a loaded machine may deliver the signal some steps late.
    stop_and_resume(
        "tgv-3d-resume",
        "tgv-3d",
        &TGV_3D_CHECKPOINTED,
        ("re1600-k2-paper-8", 2, Stop::Interrupt),
        &[],
    );
}

/// Killed in its second run, after the first wrote its time series beside
/// the checkpoints: the folder is still verify's, and the resume in place
/// ends where the straight run does.
#[test]
fn tgv_3d_resume_after_sigkill_is_bit_for_bit() {
    stop_and_resume(
        "tgv-3d-kill",
        "tgv-3d",
        &TGV_3D_CHECKPOINTED,
        ("re1600-k2-paper-8", 2, Stop::Kill),
        &["timeseries-inviscid-k2-paper-8.csv"],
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
    stop_and_resume(
        "hit-resume",
        "hit",
        &args,
        ("k2-paper-16", 6, Stop::Interrupt),
        &[],
    );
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
    stop_and_resume(
        "cylinder-40-resume",
        "cylinder-40",
        &args,
        ("k2-fixes+low-mach-40", 10, Stop::Interrupt),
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
    stop_and_resume(
        "cylinder-100-resume",
        "cylinder-100",
        &args,
        ("k2-fixes+low-mach-40", 10, Stop::Interrupt),
        &csvs,
    );
}
