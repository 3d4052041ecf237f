//! Every report names the reading of its runs in `Reading: ...` lines made by
//! the solver's `Reading` (issue 22), and none calls a run "faithful": the
//! paper's scheme is `paper (k = K)`, every fix a named switch on top of it.

use sphmls::boundary::NoSlipGhosts;
use sphmls::physics::Viscosity;
use sphmls::{AreaForm, FaceGradient, JumpResidual, RiemannSolver, SchemeOptions};
use verify::harness::Context;
use verify::runner::run_cases;

/// The `report.md` of case `name` at quick size with the parameters `set`.
fn quick_report(name: &str, set: &[(&str, &str)]) -> String {
    let tag: String = set.iter().map(|(k, v)| format!("-{k}-{v}")).collect();
    let out_dir = std::env::temp_dir().join(format!(
        "verify-readings-{}-{name}{tag}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out_dir);
    let ctx = Context::quick(out_dir.clone(), set);
    let case = verify::cases::find(name).unwrap_or_else(|| panic!("case {name} is registered"));
    let summary = run_cases(&[case.as_ref()], &ctx).expect("writing the report");
    assert!(summary.errors.is_empty(), "{name}: {:?}", summary.errors);
    let md = std::fs::read_to_string(ctx.case_dir(name).join("report.md")).expect("report.md");
    let _ = std::fs::remove_dir_all(&out_dir);
    md
}

/// The reading of every `Reading: <reading>; runs: ...` line of `md`.
fn readings(md: &str) -> Vec<&str> {
    md.lines()
        .filter_map(|line| line.trim_start_matches("- ").strip_prefix("Reading: "))
        .map(|rest| rest.split("; runs: ").next().unwrap_or(rest))
        .collect()
}

fn assert_never_faithful(md: &str) {
    let lines: Vec<&str> = md
        .lines()
        .filter(|l| l.to_lowercase().contains("faithful"))
        .collect();
    assert!(
        lines.is_empty(),
        "a report calls a run faithful: {lines:#?}"
    );
}

fn viscous(options: SchemeOptions) -> SchemeOptions {
    SchemeOptions {
        viscosity: Some(Viscosity::constant(0.01, 0.72).expect("a viscosity")),
        ..options
    }
}

/// tgv-2d runs the paper's scheme, the low-Mach flux on top of it, and its
/// default: the cubic basis with jump damping (Hermite residual).
#[test]
fn tgv_2d_quick_report_names_the_paper_and_each_fix() {
    let md = quick_report("tgv-2d", &[("ale", "eulerian")]);
    let paper = viscous(SchemeOptions::default());
    let low_mach = SchemeOptions {
        riemann: RiemannSolver::RusanovLowMach,
        ..paper
    };
    let cubic_damped = SchemeOptions {
        degree: 3,
        jump_damping: 0.1,
        jump_residual: JumpResidual::Hermite,
        ..paper
    };
    let expected = [&paper, &low_mach, &cubic_damped].map(|o| o.reading().to_string());
    assert_eq!(readings(&md), expected);
    assert_eq!(
        expected,
        [
            "paper (k = 2)",
            "paper (k = 2) + low-Mach Rusanov",
            "paper (k = 3) + jump damping 0.1 (hermite residual)"
        ]
    );
    assert_never_faithful(&md);
}

/// cylinder-40's Rusanov run carries the cylinders' fixes: its reading names
/// each, and it is neither "paper" nor "faithful".
#[test]
fn cylinder_40_quick_report_names_every_fix_of_its_rusanov_run() {
    let md = quick_report("cylinder-40", &[("riemann", "rusanov")]);
    let options = viscous(SchemeOptions {
        area: AreaForm::Strong,
        jump_damping: 0.5,
        face_gradient: FaceGradient::Corrected,
        ..SchemeOptions::default()
    });
    let reading = options.reading().with_walls(NoSlipGhosts::Taylor);
    assert!(!reading.is_paper());
    assert_eq!(readings(&md), [reading.to_string()]);
    assert_eq!(
        reading.to_string(),
        "paper (k = 2) + strong area + jump damping 0.5 + corrected face gradient + Taylor wall ghosts"
    );
    assert_never_faithful(&md);
}

/// `--set jump_residual` reaches the cylinders' scheme: the reading names it.
#[test]
fn cylinder_40_names_the_hermite_residual_it_was_given() {
    let md = quick_report(
        "cylinder-40",
        &[("riemann", "rusanov"), ("jump_residual", "hermite")],
    );
    let options = viscous(SchemeOptions {
        area: AreaForm::Strong,
        jump_damping: 0.5,
        jump_residual: JumpResidual::Hermite,
        face_gradient: FaceGradient::Corrected,
        ..SchemeOptions::default()
    });
    let reading = options.reading().with_walls(NoSlipGhosts::Taylor);
    assert_eq!(readings(&md), [reading.to_string()]);
    assert!(reading
        .to_string()
        .contains("jump damping 0.5 (hermite residual)"));
}
