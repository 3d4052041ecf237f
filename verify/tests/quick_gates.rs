//! Every gate of the paper's cases passes at `--size quick`, and every
//! parameter a case declares is read by its run. The runner prints
//! one line per gate with the measured value and its bound, so a failure shows
//! the numbers in the captured output.

use std::collections::BTreeMap;
use std::path::PathBuf;

use verify::harness::{Context, Size};
use verify::runner::run_cases;

/// A quick-size context writing into a fresh temporary folder.
fn quick_context(tag: &str) -> Context {
    let out_dir: PathBuf =
        std::env::temp_dir().join(format!("verify-quick-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out_dir);
    Context {
        size: Size::Quick,
        out_dir,
        reference_dir: None,
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        overrides: BTreeMap::new(),
        control: Default::default(),
        ranks: None,
    }
}

/// Runs case `name` at quick size, asserts no gate failed and no error, and
/// returns the names of the files the case wrote.
fn assert_quick_gates_pass(name: &str) -> Vec<String> {
    assert_quick_gates_pass_with(name, &[])
}

/// [`assert_quick_gates_pass`] with the parameters `set` (`--set NAME=VALUE`).
fn assert_quick_gates_pass_with(name: &str, set: &[(&str, &str)]) -> Vec<String> {
    let case = verify::cases::find(name).unwrap_or_else(|| panic!("case {name} is registered"));
    let tag = set
        .iter()
        .fold(name.to_string(), |t, (k, v)| format!("{t}-{k}-{v}"));
    let mut ctx = quick_context(&tag);
    ctx.overrides
        .extend(set.iter().map(|(k, v)| (k.to_string(), v.to_string())));
    let summary = run_cases(&[case.as_ref()], &ctx).expect("writing the reports");
    let dir = ctx.case_dir(name);
    let gates = std::fs::read_to_string(dir.join("summary.csv"))
        .unwrap_or_else(|e| format!("(no summary.csv: {e})"));
    println!("{gates}");
    assert!(summary.errors.is_empty(), "{name}: {:?}", summary.errors);
    assert_eq!(summary.failed_gates, 0, "{name}: gates failed:\n{gates}");
    assert!(summary.passed_gates > 0, "{name} has no gates");
    let read = ctx.control.parameters_read();
    let unread: Vec<&str> = case
        .parameters()
        .iter()
        .map(|p| p.name)
        .filter(|n| !read.contains(n))
        .collect();
    assert!(
        unread.is_empty(),
        "{name} declares parameters its run never reads: {unread:?}"
    );
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("the case folder")
        .map(|e| {
            e.expect("a folder entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    files.sort();
    let _ = std::fs::remove_dir_all(&ctx.out_dir);
    files
}

#[test]
fn mls_1d_quick_gates_pass() {
    assert_quick_gates_pass("mls-1d");
}

#[test]
fn mls_2d_quick_gates_pass() {
    assert_quick_gates_pass("mls-2d");
}

#[test]
fn vortex_quick_gates_pass() {
    assert_quick_gates_pass("vortex");
}

/// The default reading (k = 3 with jump damping) beats the paper's k = 2
/// scheme on both transports.
#[test]
fn tgv_2d_quick_gates_pass() {
    assert_quick_gates_pass("tgv-2d");
}

#[test]
fn clouds_quick_gates_pass() {
    assert_quick_gates_pass("clouds");
}

#[test]
fn walls_quick_gates_pass() {
    assert_quick_gates_pass("walls");
}

/// The quick cylinder stays finite and mirror-symmetric about the wake axis.
#[test]
fn cylinder_40_quick_gates_pass() {
    let files = assert_quick_gates_pass("cylinder-40");
    for stem in [
        "table1.csv",
        "fig14-cloud.png",
        "fig16-cp.png",
        "residual.png",
    ] {
        assert!(files.iter().any(|f| f == stem), "{stem} missing: {files:?}");
    }
}

/// The same with the odd no-slip ghosts of DESIGN.md 3 (the default is the
/// Taylor-corrected ghosts). The `walls` quick gates are not run with them:
/// the odd ghosts are first order where d_nn u does not vanish, and their
/// Couette start-up reads order 1.77 between 32 and 64 across (low-Mach
/// flux; 1.95 between 64 and 128), which the order gate of 1.8 refuses.
#[test]
fn cylinder_40_quick_gates_pass_with_odd_ghosts() {
    assert_quick_gates_pass_with("cylinder-40", &[("wall_ghosts", "odd")]);
}

#[test]
fn tgv_3d_quick_gates_pass() {
    let files = assert_quick_gates_pass("tgv-3d");
    for stem in [
        "timeseries-inviscid-k2-paper-16.csv",
        "timeseries-re1600-k2-low-mach-16.csv",
        "timeseries-re1600-k3-low-mach+jump-damping-16.csv",
        "readings.csv",
        "peak-dissipation.csv",
        "fig23-dissipation-re1600.png",
    ] {
        assert!(files.iter().any(|f| f == stem), "{stem} missing: {files:?}");
    }
}

#[test]
fn hit_quick_gates_pass() {
    let files = assert_quick_gates_pass("hit");
    for stem in [
        "timeseries-k2-paper-16.csv",
        "timeseries-k2-low-mach-16.csv",
        "timeseries-k3-low-mach+jump-damping-16.csv",
        "readings.csv",
        "initial-conditions.csv",
        "fig20-spectrum.png",
    ] {
        assert!(files.iter().any(|f| f == stem), "{stem} missing: {files:?}");
    }
}
