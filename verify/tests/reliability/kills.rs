//! The commit the binary was built from, and kill -9 at random moments
//! followed by a resume.

use super::*;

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
    // About 3 s of work on one thread on a quiet machine (since the
    // residual's cuts of issue 24), so that the kills (0.15 to 0.9 s into
    // each round) land inside the run on a fast machine too.
    let settings = [
        "--set",
        "t_end=300",
        "--output-every",
        "7.5",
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
