//! `--set` parameters reach the cases: the MLS convergence study runs only the
//! overridden sigma and degree, the vortex only the overridden resolution, end
//! time and CFL number, and gates that no longer apply are left out.

use std::collections::BTreeMap;

use verify::harness::{CaseReport, Cell, Context, Size, Table};

/// Runs case `name` at quick size with the given overrides, without writing
/// a report.
fn run_with(name: &str, overrides: &[(&str, &str)]) -> CaseReport {
    let out_dir =
        std::env::temp_dir().join(format!("verify-overrides-{}-{name}", std::process::id()));
    let ctx = Context {
        size: Size::Quick,
        out_dir: out_dir.clone(),
        reference_dir: None,
        threads: 1,
        overrides: overrides
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect::<BTreeMap<_, _>>(),
        control: Default::default(),
        ranks: None,
    };
    let case = verify::cases::find(name).expect("registered case");
    let report = case.run(&ctx).expect("case runs");
    let _ = std::fs::remove_dir_all(&out_dir);
    report
}

fn table<'a>(report: &'a CaseReport, name: &str) -> Option<&'a Table> {
    report
        .sections
        .iter()
        .flat_map(|s| &s.tables)
        .find(|t| t.name == name)
}

#[test]
fn mls_1d_runs_only_the_overridden_sigma_and_degree() {
    let report = run_with("mls-1d", &[("sigma", "2.0"), ("degree", "3")]);
    let orders = table(&report, "orders").expect("orders table");
    assert!(!orders.rows.is_empty());
    for row in &orders.rows {
        assert_eq!(row[0], Cell::Int(3), "{row:?}");
        assert_eq!(row[2], Cell::Fixed(2.0, 2), "{row:?}");
    }
    assert!(
        table(&report, "sigma-comparison").is_none(),
        "one sigma: nothing to compare"
    );
    let names: Vec<&str> = report.gates.iter().map(|g| g.name.as_str()).collect();
    assert!(
        names
            .iter()
            .filter(|n| n.starts_with("order "))
            .all(|n| n.contains("k=3") && n.contains("sigma=2 ")),
        "{names:?}"
    );
    assert!(!names.iter().any(|n| n.starts_with("sigma 1.5 beats")));
    // The sigma sweep and threshold search are not affected.
    assert!(table(&report, "neighbour-counts").is_some());
    assert!(names
        .iter()
        .any(|n| n.starts_with("smallest working sigma")));
}

#[test]
fn vortex_runs_one_resolution_to_the_given_time() {
    let report = run_with("vortex", &[("n", "16"), ("t_end", "0.25"), ("cfl", "0.5")]);
    let errors = table(&report, "errors").expect("errors table");
    assert_eq!(errors.columns, ["configuration", "L2(rho) 16²"]);
    assert_eq!(
        errors.caption,
        "L2^N norm of the density error at t = 0.25 and pairwise orders."
    );
    assert!(
        report
            .setup
            .iter()
            .any(|s| s.contains("CFL = 0.5, t = 0.25")),
        "{:?}",
        report.setup
    );
    // No order from one level, no absolute-error gate away from t = 5, CFL = 0.4,
    // and the jittered ratio is gated at 32² and 64² only.
    assert!(report.gates.is_empty(), "{:?}", report.gates);
    let text: String = report
        .sections
        .iter()
        .flat_map(|s| &s.paragraphs)
        .cloned()
        .collect();
    assert!(text.contains("a single resolution ran"), "{text}");
    assert!(
        text.contains("gates on absolute errors are skipped"),
        "{text}"
    );
    assert!(text.contains("Every run reached t = 0.25"), "{text}");
}

#[test]
fn vortex_runs_only_the_chosen_motion_area_and_scheme() {
    let report = run_with(
        "vortex",
        &[
            ("n", "16"),
            ("t_end", "0.1"),
            ("ale", "eulerian"),
            ("area", "strong"),
            ("degree", "3"),
            ("sigma", "2"),
            ("reconstruction", "primitive"),
        ],
    );
    let errors = table(&report, "errors").expect("errors table");
    let labels: Vec<&Cell> = errors.rows.iter().map(|r| &r[0]).collect();
    assert_eq!(
        labels,
        [
            &Cell::Text("stationary Eulerian strong".into()),
            &Cell::Text("convected Eulerian strong".into()),
            &Cell::Text("stationary Eulerian strong jittered".into()),
        ]
    );
    let setup = report.setup.join("\n");
    assert!(
        setup.contains("basis degree 3, sigma = 2,") && setup.contains("primitive reconstruction"),
        "{setup}"
    );
    assert!(report.gates.is_empty(), "{:?}", report.gates);
}

#[test]
fn tgv_runs_one_variant_with_the_given_physics() {
    let report = run_with(
        "tgv-2d",
        &[
            ("n", "12"),
            ("t_end", "0.04"),
            ("re", "50"),
            ("mach", "0.2"),
            ("ale", "eulerian"),
            ("degree", "2"),
            ("reading", "low-mach"),
        ],
    );
    let errors = table(&report, "errors").expect("errors table");
    assert_eq!(errors.rows.len(), 1, "{:?}", errors.rows);
    assert_eq!(
        errors.rows[0][0],
        Cell::Text("Eulerian, paper (k = 2) + low-Mach Rusanov".into())
    );
    assert_eq!(errors.rows[0][1], Cell::Int(12));
    let setup = report.setup.join("\n");
    assert!(
        setup.contains("Re = rho0 U L / mu = 50 ") && setup.contains("Mach U/c0 = 0.2 "),
        "{setup}"
    );
    assert!(report.gates.is_empty(), "{:?}", report.gates);
}
