//! The vortex report: errors and orders (Fig. 11), the jittered cloud, the
//! density maps, the conservation audit and the throughput. No gate is
//! built here.

use super::super::common;
use super::analysis::{finest_order, orders, Results};
use super::plan::{Config, Plan, ALPHA, CFL, JITTER, K, L, SEED, SIGMA, T_END};
use crate::harness::{
    fmt_num, Cell, Context, FieldPlot, Figure, LinePlot, Plot, Section, Series, SlopeTriangle,
    Style, Table,
};
use sphmls::AreaForm;

/// The set-up lines: the vortex, the resolutions and the scheme, and the
/// reading of every configuration.
pub fn setup(plan: &Plan, results: &Results) -> Vec<String> {
    let t = fmt_num(plan.t_end);
    vec![
        format!("Domain [0, {L}]² periodic; K = {K}, alpha = {ALPHA}, rho_inf = p_inf = 1, gamma = 1.4, centre (5, 5)."),
        "Stationary: u_inf = (0, 0); convected: u_inf = (2, 0), one period by t = 5.".into(),
        format!(
            "Resolutions {} particles; basis degree {}, sigma = {}, cubic-spline weight, {} \
             reconstruction, Rusanov flux, SSP-RK3 with CFL = {}, t = {t}.",
            results.levels.iter().map(|n| format!("{n}²")).collect::<Vec<_>>().join(", "),
            plan.scheme.degree,
            fmt_num(plan.scheme.sigma),
            plan.scheme.reconstruction.name(),
            fmt_num(plan.cfl)
        ),
        "Eulerian: w = 0. Lagrangian: w = u, neighbours and MLS operators rebuilt every stage, no shifting.".into(),
        "Error: L2^N norm of rho - rho_exact over the particles at their final positions.".into(),
    ]
    .into_iter()
    .chain(common::reading_lines(
        results
            .runs
            .iter()
            .map(|(cfg, _)| (cfg.label(), plan.scheme.options(cfg.area).reading())),
    ))
    .collect()
}

/// The choices of the scheme the case makes.
pub fn choices() -> Vec<String> {
    vec![
        "Weight: cubic spline M4 (DESIGN.md 2.1 [choice]).".into(),
        "Area vector: A_ij = V_i g_ij - V_j g_ji (symmetric, the paper's reading of eq. 7) and A_ij = 2 V_i g_ij \
         (strong, beyond the paper; DESIGN.md 2.2b). Pairs are the union of both supports."
            .into(),
        "Volume: dV_i/dt = sum_j (w_ij - w_i) . A_ij, the scheme applied to U = 1 (DESIGN.md 2.3 [reading]).".into(),
        "Time step: dt = CFL min_i V_i^(1/2) / (|u_i - w_i| + c_i) (DESIGN.md 2.4).".into(),
    ]
}

/// The L2 density errors of every configuration and their pairwise orders
/// (Fig. 11).
pub fn orders_section(plan: &Plan, results: &Results) -> Section {
    let h = results.spacings();
    let t = fmt_num(plan.t_end);
    let levels = &results.levels;
    let mut columns = vec!["configuration".to_string()];
    columns.extend(levels.iter().map(|n| format!("L2(rho) {n}²")));
    columns.extend(
        levels
            .windows(2)
            .map(|w| format!("order {}²-{}²", w[0], w[1])),
    );
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for (cfg, runs) in &results.runs {
        let errors: Vec<f64> = runs.iter().map(|r| r.error).collect();
        let conv = orders(&h, &errors);
        let mut row = vec![Cell::Text(cfg.label())];
        row.extend(runs.iter().map(|r| match &r.failure {
            Some(_) => Cell::Text(format!("blew up at step {}", r.steps + 1)),
            None => Cell::Sci(r.error),
        }));
        row.extend(conv.eoc.iter().map(|o| Cell::Fixed(*o, 2)));
        rows.push(row);
        if !cfg.jittered {
            series.push(Series {
                label: cfg.label(),
                points: h.iter().copied().zip(errors.iter().copied()).collect(),
                style: if cfg.area == AreaForm::Symmetric {
                    Style::LineMarkers
                } else {
                    Style::DashedLine
                },
            });
        }
    }
    let skipped = skipped(plan, results);
    Section {
        heading: "L2 density error and orders (Fig. 11)".into(),
        paragraphs: vec![
            "Orders are pairwise between consecutive resolutions (dx = 10/N). On a lattice the Eulerian symmetric and \
             strong areas coincide (g_ji = -g_ij), so their rows agree to round-off; they differ once particles move \
             off the lattice (Lagrangian, jittered)."
                .into(),
            lagrangian_paragraph(results),
            failures_paragraph(results, &t),
        ]
        .into_iter()
        .chain((!skipped.is_empty()).then(|| format!("With the parameters of this run, {}.", skipped.join("; "))))
        .collect(),
        tables: vec![Table {
            name: "errors".into(),
            caption: format!("L2^N norm of the density error at t = {t} and pairwise orders."),
            columns,
            rows,
        }],
        figures: vec![Figure {
            name: "fig11-errors".into(),
            caption: format!(
                "L2 density error against dx at t = {t}; solid: symmetric area (the paper's), dashed: strong area."
            ),
            plot: Plot::Lines(LinePlot {
                title: format!("isentropic vortex, t = {t}"),
                x_label: "dx".into(),
                y_label: "L2(rho - rho_exact)".into(),
                log_x: true,
                log_y: true,
                series,
                slope_triangles: vec![
                    SlopeTriangle { order: 1.0, label: "slope 1".into() },
                    SlopeTriangle { order: 2.0, label: "slope 2".into() },
                ],
            }),
        }],
    }
}

/// Why some gates did not run with this plan, if any were skipped.
fn skipped(plan: &Plan, results: &Results) -> Vec<String> {
    let mut skipped = Vec::new();
    if !plan.is_default() {
        skipped.push(format!(
            "the gates on absolute errors are skipped: their bounds hold for t = {}, CFL = {}, sigma = {SIGMA}, \
             a quadratic basis and conservative reconstruction",
            fmt_num(T_END),
            fmt_num(CFL)
        ));
    }
    if results.levels.len() < 2 {
        skipped.push("a single resolution ran, so no order is measured or gated".to_string());
    }
    skipped
}

/// Lists the runs that stopped on a non-physical state.
fn failures_paragraph(results: &Results, t: &str) -> String {
    let failed: Vec<String> = results
        .runs
        .iter()
        .flat_map(|(cfg, runs)| {
            runs.iter().filter_map(move |r| {
                r.failure
                    .as_ref()
                    .map(|f| format!("{} at {}²: {f}", cfg.label(), r.n))
            })
        })
        .collect();
    if failed.is_empty() {
        format!("Every run reached t = {t} with positive density and pressure.")
    } else {
        format!(
            "**Runs that blew up** (the solver stopped them and wrote their last good state): {}",
            failed.join("; ")
        )
    }
}

/// States the Lagrangian orders beside the paper's observation.
fn lagrangian_paragraph(results: &Results) -> String {
    let h = results.spacings();
    let mut parts = Vec::new();
    for convected in [false, true] {
        for area in [AreaForm::Symmetric, AreaForm::Strong] {
            let cfg = Config::lattice(convected, true, area);
            let order = finest_order(&h, &results.errors(cfg));
            parts.push(format!("{}: {order:.2}", cfg.label()));
        }
    }
    format!(
        "The paper observes that the Lagrangian configuration is \"first order at most\". Our Lagrangian orders on the \
         two finest levels: {}. DESIGN.md 2.2b asks whether that is a property of the symmetric area rather than of \
         Lagrangian motion: compare the symmetric and strong rows.",
        parts.join("; ")
    )
}

/// The stationary Eulerian vortex on the jittered cloud against the lattice.
pub fn jitter_section(plan: &Plan, results: &Results) -> Section {
    let t = fmt_num(plan.t_end);
    let mut rows = Vec::new();
    for area in [AreaForm::Symmetric, AreaForm::Strong] {
        let lattice = Config::lattice(false, false, area);
        let jittered = Config {
            jittered: true,
            ..lattice
        };
        let (lattice, jittered) = (results.errors(lattice), results.errors(jittered));
        if lattice.is_empty() || jittered.is_empty() {
            continue;
        }
        for (k, &n) in results.levels.iter().enumerate() {
            rows.push(vec![
                Cell::Text(area.name().into()),
                Cell::Int(n as i64),
                Cell::Sci(lattice[k]),
                Cell::Sci(jittered[k]),
                Cell::Fixed(jittered[k] / lattice[k], 2),
            ]);
        }
    }
    Section {
        heading: format!("Jittered cloud (+-{JITTER} dx per axis), Eulerian stationary vortex"),
        paragraphs: vec![format!(
            "Positions perturbed uniformly in +-{JITTER} dx per axis (ChaCha8, seed {SEED} + N), volumes of the lattice. \
             DESIGN.md 2.2b predicts that the paper's symmetric area loses accuracy on such a cloud and the strong \
             (collocation) area does not."
        )],
        tables: vec![Table {
            name: "jittered".into(),
            caption: format!("L2(rho) at t = {t} on the lattice and on the jittered cloud, and their ratio."),
            columns: ["area", "N", "lattice", "jittered", "jittered / lattice"].map(String::from).to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

/// Density maps of the final state of the Eulerian and the stationary
/// Lagrangian configurations, at the finest level.
pub fn maps_section(plan: &Plan, results: &Results) -> Section {
    let t = fmt_num(plan.t_end);
    let mut maps = Vec::new();
    for cfg in [
        Config::eulerian(false),
        Config::eulerian(true),
        Config::lattice(false, true, AreaForm::Symmetric),
        Config::lattice(false, true, AreaForm::Strong),
    ] {
        if let Some(r) = results.find(cfg).last() {
            maps.push(Figure {
                name: format!("density-{}", cfg.file_stem()),
                caption: format!(
                    "Density at t = {t}, {} at {}², one dot per particle.",
                    cfg.label(),
                    r.n
                ),
                plot: Plot::Field(FieldPlot {
                    title: format!("rho, {} {}²", cfg.label(), r.n),
                    value_label: "rho".into(),
                    points: r.final_density.clone(),
                    bounds: (0.0, L, 0.0, L),
                }),
            });
        }
    }
    Section {
        heading: format!("Density at t = {t}"),
        paragraphs: Vec::new(),
        tables: Vec::new(),
        figures: maps,
    }
}

/// Drift of the totals at the finest level of every configuration.
pub fn conservation_section(plan: &Plan, results: &Results) -> Section {
    let t = fmt_num(plan.t_end);
    let mut rows = Vec::new();
    for (cfg, runs) in &results.runs {
        let Some(r) = runs.last() else { continue };
        let mut row = vec![Cell::Text(cfg.label()), Cell::Int(r.n as i64)];
        row.extend(r.drift.iter().map(|d| Cell::Sci(*d)));
        rows.push(row);
    }
    Section {
        heading: "Conservation audit".into(),
        paragraphs: vec![
            format!("Drift from t = 0 to t = {t} at the finest level: mass, energy and volume relative to their initial totals, \
             momentum over the initial mass. The term -F_i . sum_j A_ij of eq. (10) is not pairwise conservative, so \
             drifts are expected wherever sum_j A_ij != 0 (moving or jittered particles; the strong area)."),
        ],
        tables: vec![Table {
            name: "conservation".into(),
            caption: format!("Relative drift of the totals at t = {t}."),
            columns: ["configuration", "N", "mass", "momentum x", "momentum y", "energy", "volume"]
                .map(String::from)
                .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

/// Wall time and particle-stage updates per second at the finest level.
pub fn performance_section(results: &Results, ctx: &Context) -> Section {
    let mut rows = Vec::new();
    for (cfg, runs) in &results.runs {
        let Some(r) = runs.last() else { continue };
        let updates = (r.n * r.n * 3 * r.steps) as f64;
        rows.push(vec![
            Cell::Text(cfg.label()),
            Cell::Int(r.n as i64),
            Cell::Int(r.steps as i64),
            Cell::Fixed(r.wall, 2),
            Cell::Sci(updates / r.wall),
            Cell::Int(ctx.threads as i64),
        ]);
    }
    Section {
        heading: "Throughput".into(),
        paragraphs: vec![
            "Particle-stage updates per second of whole runs (three SSP-RK3 stages per step; Lagrangian runs rebuild \
             neighbours and MLS operators every stage). Criterion numbers for one residual are in bench/README.md."
                .into(),
        ],
        tables: vec![Table {
            name: "throughput".into(),
            caption: "Wall time and particle-stage updates per second at the finest level.".into(),
            columns: ["configuration", "N", "steps", "wall s", "updates/s", "threads"].map(String::from).to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}
