//! Every gate of the paper's cases passes at `--size quick`. The runner prints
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
    }
}

/// Runs case `name` at quick size and asserts no gate failed and no error.
fn assert_quick_gates_pass(name: &str) {
    let case = verify::cases::find(name).unwrap_or_else(|| panic!("case {name} is registered"));
    let ctx = quick_context(name);
    let summary = run_cases(&[case.as_ref()], &ctx).expect("writing the reports");
    let gates = std::fs::read_to_string(ctx.case_dir(name).join("summary.csv"))
        .unwrap_or_else(|e| format!("(no summary.csv: {e})"));
    println!("{gates}");
    assert!(summary.errors.is_empty(), "{name}: {:?}", summary.errors);
    assert_eq!(summary.failed_gates, 0, "{name}: gates failed:\n{gates}");
    assert!(summary.passed_gates > 0, "{name} has no gates");
    let _ = std::fs::remove_dir_all(&ctx.out_dir);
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

#[test]
fn walls_quick_gates_pass() {
    assert_quick_gates_pass("walls");
}
