//! The walls report: per start-up flow its errors and profile, the
//! convergence of both flows, the exact states, the set-up and the choices.
//! No gate is built here.

use super::super::common;
use super::plan::{columns, Plan, HEIGHT, HOLD_STEPS, PRANDTL, RHO, SPEED};
use super::run::{Results, Run};
use super::setup::Flow;
use crate::convergence::convergence;
use crate::harness::{
    fmt_num, Cell, Figure, LinePlot, Plot, Section, Series, SlopeTriangle, Style, Table,
};
use sphmls::RiemannSolver;

/// The readings of the case's runs: the start-up flows and the steady
/// Couette between no-slip walls, the free streams between slip walls and a
/// far field (no no-slip ghost).
fn readings(plan: &Plan) -> anyhow::Result<Vec<String>> {
    let mut runs = Vec::new();
    for &riemann in &plan.riemann {
        let reading = plan
            .options(riemann, true)?
            .reading()
            .with_walls(plan.ghosts);
        runs.push((format!("start-up flows, {}", riemann.label()), reading));
    }
    let rusanov = RiemannSolver::Rusanov;
    let steady = plan
        .options(rusanov, true)?
        .reading()
        .with_walls(plan.ghosts);
    runs.push(("steady Couette".to_string(), steady));
    runs.push((
        "slip-wall free streams".to_string(),
        plan.options(rusanov, false)?.reading(),
    ));
    Ok(common::reading_lines(runs))
}

/// The set-up lines: the channel, the physics, the scheme, the walls and
/// the reading of every run.
pub fn setup(plan: &Plan) -> anyhow::Result<Vec<String>> {
    let readings = readings(plan)?;
    Ok(vec![
        format!(
            "Channel of height H = {HEIGHT} between walls at y = 0 and y = H, periodic in x over {} columns \
             (the flow does not depend on x); cell-centred lattices of n = {} particles across.",
            columns(plan.scheme.sigma),
            plan.levels.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
        ),
        format!(
            "rho = {RHO}, U = {SPEED}, Mach U/c = {}, Re = U H / nu = {}, Pr = {PRANDTL}, gamma = 1.4, constant viscosity.",
            fmt_num(plan.mach),
            fmt_num(plan.re)
        ),
        format!(
            "Eulerian, basis degree {}, cubic spline, sigma = {}, {} area, {} reconstruction, {} face \
             gradient of the viscous flux, odd-even damping alpha = {}, SSP-RK3 with CFL = {} and the \
             viscous limit; the start-up flows with the {} flux, the exact-state checks with the Rusanov one.",
            plan.scheme.degree,
            fmt_num(plan.scheme.sigma),
            plan.area.name(),
            plan.scheme.reconstruction.name(),
            plan.face_gradient.name(),
            fmt_num(plan.jump_damping),
            fmt_num(plan.cfl),
            plan.riemann
                .iter()
                .map(|r| r.label())
                .collect::<Vec<_>>()
                .join(" and ")
        ),
        "Walls: mirror (ghost) particles of every fluid particle within 4h of a wall (two supports), \
         same volume and h; no-slip adiabatic u_g = 2 u_wall - u_m (plus the Taylor term, see the choices) with rho, p, T even; slip: normal velocity reversed; \
         far field: the free-stream state. Ghost states refreshed before every Runge-Kutta stage, never updated."
            .into(),
    ]
    .into_iter()
    .chain(readings)
    .collect())
}

/// The choices of the case; the measurements behind them are in `NOTES.md`.
pub fn choices(plan: &Plan) -> Vec<String> {
    vec![
        "Mirror particles for walls (DESIGN.md 3 [choice]; the paper gives no wall formula).".into(),
        common::wall_ghosts_text(plan.ghosts),
        format!(
            "Mach {} [choice]: the compressible runs are compared with the incompressible analytic \
             solutions, which the viscous heating of the adiabatic walls perturbs (the heated fluid at the \
             moving wall is thinner, so nu is larger there). The default Mach number keeps that perturbation, \
             measured against a 1D compressible finite-volume solution of the Couette start-up \
             (verify/scripts/couette_compressible_1d.py), well below the errors at the resolutions run, and the \
             resolutions start at 32 across, where the orders are asymptotic; the measurements behind both \
             choices are in verify/src/cases/walls/NOTES.md. The low-Mach correction is the Thornber one of \
             DESIGN.md 2.2a.",
            fmt_num(plan.mach)
        ),
        format!(
            "Face gradient of the viscous flux: {} (`--set face_gradient=fit|corrected`; `fit` is eq. 17, \
             `corrected` our fix that the cylinders also use). With the fits' gradients the Taylor ghosts let \
             an odd-even mode grow at the walls with the Rusanov flux on fine channels at low Mach; the \
             corrected face gradient, or the odd-even damping of the reconstruction alone \
             (`--set jump_damping=0.5`), removes it (measurements in verify/src/cases/walls/NOTES.md). The \
             default has no odd-even damping (alpha = {}): at low Mach its dissipation scales with the sound speed.",
            plan.face_gradient.name(),
            fmt_num(plan.jump_damping)
        ),
        "On jittered clouds the viscous scheme grows a slow mode even without walls (periodic shear wave, \
         +-0.2 dx, both area forms): this case stays on lattices; the cylinder's polar cloud is smooth, not jittered."
            .into(),
    ]
}

/// The error table of the start-up runs `rs` of `flow` with `riemann`.
fn errors_table(plan: &Plan, flow: Flow, riemann: RiemannSolver, rs: &[Run]) -> Table {
    let levels = plan.levels.len();
    let h = plan.spacings();
    let label = format!("{}, {}", flow.name(), riemann.label());
    let l2: Vec<f64> = rs.iter().map(|r| r.l2).collect();
    let max: Vec<f64> = rs.iter().map(|r| r.max).collect();
    let c = convergence(&h, &l2, levels);
    let cm = convergence(&h, &max, levels);
    let rows = rs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let order = |v: &[f64]| if k == 0 { f64::NAN } else { v[k - 1] };
            vec![
                Cell::Int(r.n as i64),
                Cell::Sci(r.l2),
                Cell::Fixed(order(&c.eoc), 2),
                Cell::Sci(r.max),
                Cell::Fixed(order(&cm.eoc), 2),
                Cell::Int(r.ghosts as i64),
                Cell::Int(r.steps as i64),
                Cell::Fixed(r.wall, 2),
            ]
        })
        .collect();
    Table {
        name: format!("{}-{}-errors", flow.name().to_lowercase(), riemann.name()),
        caption: format!(
            "{label}: velocity error relative to U at nu t/H² = {} against the start-up series, \
             with its order per refinement (fitted over all levels: L2 {:.2}, max {:.2}); ghosts, steps and wall seconds.",
            fmt_num(plan.t_visc),
            c.fitted,
            cm.fitted
        ),
        columns: ["n across", "L2 error", "L2 order", "max error", "max order", "ghosts", "steps", "wall s"]
            .map(String::from)
            .to_vec(),
        rows,
    }
}

/// The profile of `flow` across the channel at the end, at the finest and
/// the coarsest level of `rs`, against the series and the steady profile.
fn profile_figure(plan: &Plan, flow: Flow, shown: RiemannSolver, rs: &[Run]) -> Figure {
    let t_visc = fmt_num(plan.t_visc);
    let curve = |t: f64, label: &str, style| Series {
        label: label.into(),
        points: (0..=200)
            .map(|k| {
                let y = HEIGHT * k as f64 / 200.0;
                (flow.exact(y, t), y)
            })
            .collect(),
        style,
    };
    let particles = |r: &Run| Series {
        label: format!("SPH-MLS n = {}", r.n),
        points: r.profile.iter().map(|&(y, u)| (u, y)).collect(),
        style: Style::Markers,
    };
    let finest = rs.last().expect("at least one level");
    let mut series = vec![
        curve(plan.t_visc, "analytic", Style::Line),
        curve(f64::INFINITY, "steady", Style::DashedLine),
        particles(finest),
    ];
    if rs.len() > 1 {
        series.push(particles(&rs[0]));
    }
    Figure {
        name: format!("{}-profile", flow.name().to_lowercase()),
        caption: format!(
            "{}: u across the channel at nu t/H² = {t_visc} (one column of particles, {}) against \
             the start-up series, and the steady profile (dashed).",
            flow.name(),
            shown.label()
        ),
        plot: Plot::Lines(LinePlot {
            title: format!("{} profile, nu t/H² = {t_visc}", flow.name()),
            x_label: "u / U".into(),
            y_label: "y / H".into(),
            log_x: false,
            log_y: false,
            series,
            slope_triangles: Vec::new(),
        }),
    }
}

/// The section of one start-up flow: its series, an error table per flux
/// and the profiles of the first flux (Rusanov unless `riemann` is set).
pub fn flow_section(plan: &Plan, flow: Flow, variants: &[(RiemannSolver, Vec<Run>)]) -> Section {
    let (shown, rs) = &variants[0];
    Section {
        heading: format!("{} start-up flow", flow.name()),
        paragraphs: vec![match flow {
            Flow::Couette => "From rest, the top wall set moving at U at t = 0, the bottom wall at rest: \
                u = U [s + sum_n 2 (-1)^n / (n pi) sin(n pi s) exp(-n² pi² T)], s = y/H, T = nu t/H². \
                The impulsive start is a jump in the ghost velocities at t = 0."
                .into(),
            Flow::Poiseuille => "From rest between walls at rest, driven by the body force G = 8 nu U/H² per unit \
                mass (the solver's `body_force` source): u = 4U [s (1 - s) - sum_{n odd} 8/(n pi)³ sin(n pi s) exp(-n² pi² T)]; \
                its steady state is u = G y (H - y)/(2 nu)."
                .into(),
        }],
        tables: variants
            .iter()
            .map(|(riemann, rs)| errors_table(plan, flow, *riemann, rs))
            .collect(),
        figures: vec![profile_figure(plan, flow, *shown, rs)],
    }
}

/// The errors of both flows against the spacing, L2 and max.
pub fn convergence_section(plan: &Plan, results: &Results) -> Section {
    let h = plan.spacings();
    let mut series = Vec::new();
    for (flow, variants) in &results.flows {
        for (riemann, rs) in variants {
            let label = format!("{}, {}", flow.name(), riemann.label());
            let line = |name: &str, value: fn(&Run) -> f64, style| Series {
                label: format!("{label} {name}"),
                points: h.iter().copied().zip(rs.iter().map(value)).collect(),
                style,
            };
            series.push(line("L2", |r| r.l2, Style::LineMarkers));
            series.push(line("max", |r| r.max, Style::DashedLine));
        }
    }
    Section {
        heading: "Convergence".into(),
        paragraphs: vec![
            "Errors of both flows against the particle spacing dx = H/n, on uniform lattices. The Rusanov \
             dissipation scales with the sound speed (DESIGN.md 2.2a), so at these resolutions the Rusanov errors \
             are dominated by the flux dissipation, which converges faster than the second-order viscous \
             discretisation; the low-Mach rows show the latter more directly (verify/src/cases/walls/NOTES.md)."
                .into(),
        ]
        .into_iter()
        .chain((plan.levels.len() < 2).then(|| {
            "A single resolution ran (`n` is set), so no order is measured or gated.".to_string()
        }))
        .collect(),
        tables: Vec::new(),
        figures: vec![Figure {
            name: "convergence".into(),
            caption: "Velocity errors relative to U against dx/H (L2 solid, max dashed).".into(),
            plot: Plot::Lines(LinePlot {
                title: "wall flows: velocity error".into(),
                x_label: "dx / H".into(),
                y_label: "error / U".into(),
                log_x: true,
                log_y: true,
                series,
                slope_triangles: vec![SlopeTriangle {
                    order: 2.0,
                    label: "2".into(),
                }],
            }),
        }],
    }
}

/// The exact-state checks: steady Couette and uniform flow along slip walls.
pub fn exact_states_section(plan: &Plan, results: &Results) -> Section {
    let (du, dv) = results.steady;
    let [slip, far_field] = results.slip;
    Section {
        heading: "Exact states".into(),
        paragraphs: vec![format!(
            "At n = {} across, {HOLD_STEPS} steps. The linear Couette profile and its odd continuation into \
             the ghosts are reproduced exactly by the quadratic fits, and the adiabatic walls heat the fluid uniformly, \
             so u = U y/H stays an exact solution: max |u - U y/H| / U = {du:.2e}, max |v| / U = {dv:.2e}. \
             A uniform inviscid stream along slip walls (normal velocity reversed in the ghosts) changes by at most \
             {slip:.2e} (relative, any component) between two slip walls, and {far_field:.2e} with a far field on top.",
            plan.hold_n
        )],
        tables: Vec::new(),
        figures: Vec::new(),
    }
}
