//! Folders and files verify did not write, a second run into the same
//! folder, and refused or failed runs that leave the earlier report whole.

use super::*;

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
    args.extend(vortex());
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
