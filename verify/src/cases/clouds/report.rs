//! The report of `clouds`: setup, accuracy, the readings compared. Its gates
//! are in [`super::gates`].

use super::audit::{audit_section, AuditTable};
use super::gates;
use super::plan::{CloudKind, Key, Reading, CFL, T_END};
use super::run::{errors, Run};
use crate::cases::common::{self, Scheme};
use crate::cases::vortex::L;
use crate::convergence::convergence;
use crate::harness::{
    fmt_num, CaseReport, Cell, Figure, LinePlot, Plot, Section, Series, Style, Table,
};

/// The report of the runs `results` at `levels` and of the stability `audit`.
pub(super) fn report(
    levels: &[usize],
    results: &[(Key, Run)],
    audit: &[AuditTable],
    scheme: &Scheme,
) -> CaseReport {
    CaseReport {
        setup: setup_lines(levels, scheme),
        choices: vec![
            "Conservative area: the paper's areas corrected by the least change onto sum_j A_ij = 0, antisymmetry \
             kept (solver `conservative_area`, after Chiu, Wang, Hu and Jameson 2012); linear exactness is not \
             imposed."
                .into(),
        ],
        sections: vec![
            accuracy_section(levels, results),
            comparison_section(levels, results),
            audit_section(audit),
        ],
        gates: gates::gates(levels, results, audit),
    }
}

/// The default scheme's errors and orders on every cloud.
fn accuracy_section(levels: &[usize], results: &[(Key, Run)]) -> Section {
    let h: Vec<f64> = levels.iter().map(|&n| L / n as f64).collect();
    let finest = *levels.last().unwrap_or(&0);
    let errors = |reading: Reading, kind: CloudKind| errors(levels, results, reading, kind);
    let lattice = errors(Reading::DEFAULT, CloudKind::Jittered(0.0));
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for kind in CloudKind::RUN {
        let e = errors(Reading::DEFAULT, kind);
        let conv = convergence(&h, &e, 2);
        let mut row = vec![Cell::Text(kind.label())];
        row.extend(e.iter().map(|v| Cell::Sci(*v)));
        row.extend(conv.eoc.iter().map(|o| Cell::Fixed(*o, 2)));
        let ratio =
            e.last().copied().unwrap_or(f64::NAN) / lattice.last().copied().unwrap_or(f64::NAN);
        row.push(Cell::Fixed(ratio, 2));
        rows.push(row);
        series.push(Series {
            label: kind.label(),
            points: h.iter().copied().zip(e.iter().copied()).collect(),
            style: Style::LineMarkers,
        });
    }
    let failures: Vec<String> = results
        .iter()
        .filter_map(|((reading, kind, n, lag), r)| {
            r.failure.as_ref().map(|f| {
                format!(
                    "{}, {}, {}, {n}²: {f}",
                    reading.label(),
                    kind.label(),
                    if *lag { "Lagrangian" } else { "Eulerian" }
                )
            })
        })
        .collect();
    let mut columns = vec!["cloud".to_string()];
    columns.extend(levels.iter().map(|n| format!("L2(rho) {n}²")));
    columns.extend(
        levels
            .windows(2)
            .map(|w| format!("order {}²-{}²", w[0], w[1])),
    );
    columns.push(format!("error / lattice's at {finest}²"));
    Section {
        heading: format!("Convected vortex on irregular clouds, default scheme ({})", Reading::DEFAULT.label()),
        paragraphs: vec![
            "The isentropic vortex of the `vortex` case convected one period (u_inf = (2, 0), t = 5), Eulerian, on \
             clouds of N² particles: a lattice, the lattice jittered uniformly by +-a dx per axis (volumes of the \
             lattice), and a relaxed random cloud (uniform random points relaxed by a soft repulsion, every particle \
             the mean volume)."
                .into(),
            if failures.is_empty() {
                format!("Every run reached t = {}.", fmt_num(T_END))
            } else {
                format!("Runs that stopped on a non-physical state: {}.", failures.join("; "))
            },
        ],
        tables: vec![Table {
            name: "errors".into(),
            caption: format!("L2^N norm of the density error at t = {} and pairwise orders.", fmt_num(T_END)),
            columns,
            rows,
        }],
        figures: vec![Figure {
            name: "errors".into(),
            caption: "L2 density error against dx, default scheme, one curve per cloud.".into(),
            plot: Plot::Lines(LinePlot {
                title: "convected vortex on irregular clouds".into(),
                x_label: "dx".into(),
                y_label: "L2(rho - rho_exact)".into(),
                log_x: true,
                log_y: true,
                series,
                slope_triangles: Vec::new(),
            }),
        }],
    }
}

/// The setup lines of the report: resolutions, scheme and the readings run.
fn setup_lines(levels: &[usize], scheme: &Scheme) -> Vec<String> {
    vec![
        format!(
            "Resolutions {}; basis degree {}, sigma = {}, cubic-spline weight, {} reconstruction, Rusanov flux, \
             SSP-RK3 with CFL = {}.",
            levels.iter().map(|n| format!("{n}²")).collect::<Vec<_>>().join(", "),
            scheme.degree,
            fmt_num(scheme.sigma),
            scheme.reconstruction.name(),
            fmt_num(CFL)
        ),
    ]
    .into_iter()
    .chain(common::reading_lines(
        [Reading::DEFAULT, Reading::PAPER, Reading::CONSERVATIVE]
            .map(|r| (r.label(), r.options(scheme).reading())),
    ))
    .collect()
}

/// The paper's reading and the conservative area beside the default, with the
/// conservation audit, Eulerian on two clouds and Lagrangian without shifting.
fn comparison_section(levels: &[usize], results: &[(Key, Run)]) -> Section {
    let coarse = &levels[..levels.len() - 1];
    let mut rows = Vec::new();
    for ((reading, kind, n, lag), r) in results {
        if !coarse.contains(n) || (!*lag && *kind == CloudKind::Jittered(0.0)) {
            continue;
        }
        rows.push(vec![
            Cell::Text(reading.label()),
            Cell::Text(kind.label()),
            Cell::Text(
                if *lag {
                    "Lagrangian (stationary)"
                } else {
                    "Eulerian (convected)"
                }
                .into(),
            ),
            Cell::Int(*n as i64),
            Cell::Sci(r.error),
            Cell::Sci(r.drift),
            if *lag {
                Cell::Fixed(r.closest, 3)
            } else {
                Cell::Text("-".into())
            },
            Cell::Text(r.failure.clone().unwrap_or_default()),
        ]);
    }
    Section {
        heading: "Readings compared: accuracy, conservation, Lagrangian motion".into(),
        paragraphs: vec![
            "Drift: the largest of the relative drifts of mass and energy and of the momentum over the mass, from t = 0 \
             to the end of the run. Only the conservative area conserves off the lattice; the strong area is a \
             collocation and the paper's symmetric area carries the per-particle term F_H(U_i) . sum_j A_ij, which \
             vanishes only on a lattice. Lagrangian runs: the stationary vortex, w = u, no shifting; closest: the \
             smallest particle distance over dx seen every 10 steps."
                .into(),
        ],
        tables: vec![Table {
            name: "readings".into(),
            caption: format!("L2(rho) at t = {}, largest drift, closest pair.", fmt_num(T_END)),
            columns: ["reading", "cloud", "motion", "N", "L2(rho)", "drift", "closest / dx", "stopped"]
                .map(String::from)
                .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}
