//! Every case family runs with the cubic basis (`--set degree=3`, DESIGN.md
//! 2.1 and 2.2a), and a sigma too small for it is refused before anything
//! runs, naming the smallest sigma that works. The runs are a few steps long:
//! they check that every part of a case (ghosts, Taylor terms, wall fits,
//! forces, checkpoints, reports) works with k = 3, not its accuracy.

use std::path::PathBuf;

use verify::harness::Context;
use verify::runner::run_cases;

/// A quick-size context with the overrides `set`, writing into a fresh
/// temporary folder.
fn context(tag: &str, set: &[(&str, &str)]) -> Context {
    let out_dir: PathBuf =
        std::env::temp_dir().join(format!("verify-degree-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out_dir);
    Context::quick(out_dir, set)
}

/// Runs case `name` at quick size with `degree=3` and `set`: it must pass
/// its validation, run without error, and say in its report that the basis
/// has degree 3.
fn runs_with_a_cubic_basis(name: &str, set: &[(&str, &str)]) {
    let case = verify::cases::find(name).unwrap_or_else(|| panic!("case {name} is registered"));
    let mut set = set.to_vec();
    set.push(("degree", "3"));
    let ctx = context(name, &set);
    case.validate(&ctx)
        .expect("a sigma the cubic basis can use");
    let summary = run_cases(&[case.as_ref()], &ctx).expect("writing the reports");
    assert!(summary.errors.is_empty(), "{name}: {:?}", summary.errors);
    let report = std::fs::read_to_string(ctx.case_dir(name).join("report.md")).unwrap();
    assert!(report.contains("degree 3"), "{name}: {report}");
    let _ = std::fs::remove_dir_all(&ctx.out_dir);
}

/// The refusal of `degree=3` with `set`, quick size.
fn refusal_with(name: &str, set: &[(&str, &str)]) -> String {
    let case = verify::cases::find(name).unwrap();
    let mut set = set.to_vec();
    set.push(("degree", "3"));
    let ctx = context(name, &set);
    format!(
        "{:#}",
        case.validate(&ctx).expect_err("sigma 1.5 is too small")
    )
}

#[test]
fn periodic_2d_runs_with_a_cubic_basis() {
    runs_with_a_cubic_basis("vortex", &[("n", "16"), ("t_end", "0.5")]);
}

/// The deepest ghosts of the quick channel (two supports below the wall)
/// have one-sided fits, singular for the cubic basis at sigma 1.5.
#[test]
fn walls_refuse_sigma_1_5_and_run_with_a_cubic_basis_at_1_55() {
    let e = refusal_with("walls", &[]);
    assert!(e.contains("allowed: sigma >= 1.55 for degree 3"), "{e}");
    runs_with_a_cubic_basis(
        "walls",
        &[
            ("sigma", "1.55"),
            ("n", "32"),
            ("t_end", "0.005"),
            ("riemann", "rusanov-low-mach"),
        ],
    );
}

/// The outermost far-field ghosts of the quick polar cloud have one-sided
/// fits, singular for the cubic basis at sigma 1.5 (the paper cloud, 120
/// around, is not); the cylinders' k = 3 readings take sigma 1.7 unless set.
#[test]
fn cylinders_refuse_sigma_1_5_and_run_with_a_cubic_basis_at_1_55() {
    let e = refusal_with("cylinder-40", &[("sigma", "1.5")]);
    assert!(e.contains("allowed: sigma >= 1.55 for degree 3"), "{e}");
    runs_with_a_cubic_basis(
        "cylinder-40",
        &[("sigma", "1.55"), ("steps", "10"), ("riemann", "rusanov")],
    );
    runs_with_a_cubic_basis(
        "cylinder-100",
        &[("sigma", "1.55"), ("t_end", "0.3"), ("riemann", "rusanov")],
    );
}

#[test]
fn tgv_3d_runs_with_a_cubic_basis() {
    runs_with_a_cubic_basis("tgv-3d", &[("t_end", "0.02")]);
}

#[test]
fn hit_runs_with_a_cubic_basis() {
    runs_with_a_cubic_basis("hit", &[("reading", "low-mach")]);
}

/// A sigma too small for the cubic basis in 3D (a 3D lattice at sigma 0.6
/// holds 7 neighbours, for 20 basis terms) is refused before anything runs.
#[test]
fn three_d_cases_refuse_a_sigma_too_small_for_the_degree() {
    for name in ["tgv-3d", "hit"] {
        let case = verify::cases::find(name).unwrap();
        let ctx = context(name, &[("degree", "3"), ("sigma", "0.6")]);
        let e = format!("{:#}", case.validate(&ctx).unwrap_err());
        assert!(e.contains("allowed: sigma >= "), "{name}: {e}");
    }
}

/// A sigma whose support would not fit the check's smallest clouds (2h =
/// 0.6 of a 10² unit box at sigma 3) is still accepted: the check grows its
/// clouds to keep the support within half the box.
#[test]
fn a_large_sigma_is_accepted() {
    for name in ["vortex", "tgv-3d"] {
        let case = verify::cases::find(name).unwrap();
        let ctx = context(name, &[("degree", "3"), ("sigma", "3")]);
        case.validate(&ctx)
            .unwrap_or_else(|e| panic!("{name}: {e:#}"));
    }
}
