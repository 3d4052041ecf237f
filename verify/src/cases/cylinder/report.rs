//! The cylinder reports: the set-up lines, the choices, the cloud section
//! (Fig. 14), and the sections of the steady case ([`steady`]) and of the
//! shedding ones ([`shedding`]). No gate is built here.

pub mod readings;
pub mod shedding;
pub mod steady;

use super::plan::{Plan, PRANDTL, RADIUS, RHO, SPEED, STEADY_TOLERANCE};
use super::run::{Failure, Run};
use super::setup::options;
use super::Cylinder;
use crate::cases::common;
use crate::harness::{FieldPlot, Figure, Plot, Section};
use sphmls::PolarCloud;

/// Where the measurements behind the choices are.
const NOTES: &str = "verify/src/cases/cylinder/NOTES.md";

/// Section "The cloud (Fig. 14)": its sizes and the particles near the body.
pub fn cloud_section(
    polar: &PolarCloud,
    runs: &[Run],
    cloud_points: Vec<(f64, f64, f64)>,
) -> Section {
    let first = &runs[0];
    Section {
        heading: "The cloud (Fig. 14)".into(),
        paragraphs: vec![format!(
            "{} fluid particles: {} around, {} rings from R = {RADIUS} to {:.2} growing by q = {:.4} \
             (cell aspect, radial over circumferential spacing, ln q / dtheta = {:.3}); {} ghosts (body and \
             far field).",
            first.particles,
            polar.n_theta,
            polar.n_rings,
            polar.outer_radius(),
            polar.growth,
            polar.aspect(),
            first.ghosts
        )],
        tables: Vec::new(),
        figures: vec![Figure {
            name: "fig14-cloud".into(),
            caption: "Particles near the body: fluid (1) and the mirror ghosts inside the body (0)."
                .into(),
            plot: Plot::Field(FieldPlot {
                title: format!("polar cloud, {} around", polar.n_theta),
                value_label: "fluid (1) / ghost (0)".into(),
                points: cloud_points
                    .into_iter()
                    .filter(|p| p.0.abs() < 1.5 && p.1.abs() < 1.5)
                    .collect(),
                bounds: (-1.5, 1.5, -1.5, 1.5),
            }),
        }],
    }
}

/// The run whose fields the figures show: the first default reading that
/// finished, else the first run.
pub fn shown<'a>(plan: &Plan, runs: &'a [Run]) -> &'a Run {
    runs.iter()
        .find(|r| plan.is_default(r.reading))
        .unwrap_or(&runs[0])
}

/// The set-up lines: the physics, the cloud and the scheme, the start, the
/// wall times and the reading of every run.
pub fn setup(
    case: &Cylinder,
    plan: &Plan,
    polar: &PolarCloud,
    (runs, failures): (&[Run], &[Failure]),
) -> anyhow::Result<Vec<String>> {
    let walls: Vec<String> = plan
        .readings
        .iter()
        .filter_map(|&reading| {
            let name = reading.short_name();
            if let Some(r) = runs.iter().find(|r| r.reading == reading) {
                Some(format!("{name}: {} steps in {:.1} s", r.steps, r.wall))
            } else {
                let f = failures.iter().find(|f| f.reading == reading)?;
                Some(format!(
                    "{name}: {} steps (non-physical) in {:.1} s",
                    f.steps, f.wall
                ))
            }
        })
        .collect();
    let readings = common::reading_lines(
        plan.readings
            .iter()
            .map(|&r| {
                let options = options(case.re, plan, r)?;
                Ok((
                    r.short_name(),
                    options.reading().with_walls(r.wall_ghosts()),
                ))
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
    );
    let lines = vec![
        format!(
            "Cylinder of radius R = {RADIUS} (D = 1) at the origin, free stream rho = {RHO}, u = ({SPEED}, 0), \
             Mach {}, Re = rho U D / mu = {}, Pr = {PRANDTL}, gamma = 1.4, constant viscosity.",
            plan.mach, case.re
        ),
        format!(
            "Polar cloud of {} around and {} rings ({} particles), outer radius {:.2}; Eulerian; cubic spline, \
             {}, conservative reconstruction, SSP-RK3 at CFL {} with the viscous limit; the basis degree \
             and the fixes of each run are its reading (below).",
            polar.n_theta,
            polar.n_rings,
            polar.len(),
            polar.outer_radius(),
            sigmas(plan),
            plan.cfl
        ),
        start_line(case, plan),
        format!("Wall times: {}.", walls.join("; ")),
    ];
    Ok(lines.into_iter().chain(readings).collect())
}

/// `MLS basis degree 2 at sigma = 1.5, degree 3 at sigma = 1.7`: the
/// smoothing length of each degree run.
fn sigmas(plan: &Plan) -> String {
    let mut seen: Vec<(usize, f64)> = Vec::new();
    for &r in &plan.readings {
        let pair = (r.degree, plan.scheme(r).sigma);
        if !seen.contains(&pair) {
            seen.push(pair);
        }
    }
    seen.sort_by_key(|p| p.0);
    let parts: Vec<String> = seen
        .iter()
        .map(|(k, sigma)| format!("degree {k} at sigma = {sigma}"))
        .collect();
    format!("MLS basis {}", parts.join(", "))
}

/// The set-up line of the start and the time stepping.
fn start_line(case: &Cylinder, plan: &Plan) -> String {
    if case.steady() {
        format!(
            "Impulsive start from the free stream, local time stepping (each particle at its own stable step) \
             for at most {} steps, stopping when the density residual falls below {STEADY_TOLERANCE:.0e} of \
             its first value.",
            plan.steps
        )
    } else {
        format!(
            "Impulsive start from the free stream plus a transverse bump v = 0.3 U exp(-|x - (1.5, 0)|²/0.5) \
             behind the body to trigger shedding; global time step to t U/D = {}.",
            plan.t_end
        )
    }
}

/// The choices of the case: the wall and far field, the cloud, the forces,
/// the known error at the wall and the fixes, as the first default reading
/// has them. The measurements behind them are in [`NOTES`].
pub fn choices(plan: &Plan) -> Vec<String> {
    let default = plan.defaults[0];
    vec![
        "No-slip adiabatic wall and far field by mirror particles (DESIGN.md 3 [choice]): ghosts at the radial \
         reflection of every fluid particle within 4h of the wall, volumes scaled by the area element \
         (R - d)/(R + d), state u_g = -u_m (plus the Taylor term, next line) with rho, p, T even; far-field \
         ghosts (reflections through the outer circle) hold the free stream (the paper: \"free-stream \
         variables are fixed at the outer boundary\")."
            .into(),
        common::wall_ghosts_text(default.wall_ghosts()),
        format!(
            "Cloud [choice]: the paper's 120 x 90 = 10800 particles (small: 60 x 45), outer radius 20 D; the \
             paper's Fig. 14 is not available to us and it gives no outer radius. With the count fixed, the radius \
             sets the radial spacing: square cells would reach R e^(3 pi/2) = 55.7 D, and 20 D makes the cells 0.78 \
             times as deep as wide. The runs behind the radius (what moves the shedding is the radial spacing, not \
             the far field) are in {NOTES}."
        ),
        format!(
            "Forces: F = sum_b S_b (-p_b n_b + tau_b . n_b) at the wall points at the angles of the particles \
             (sphmls::forces), p and grad u fitted by `{}` (`--set wall_fit=ghosts|one-sided`): `ghosts`, the \
             default, evaluates the MLS fit of the \
             nearest fluid particle, whose support holds the ghosts, on the wall; the odd ghosts get the wall \
             shear wrong by O(h dp/ds), first order (solver test \
             wall_shear_stress_of_a_curved_profile_converges_at_second_order: orders 1.04, 1.02), the \
             Taylor ghosts get it to second order (1.97, 2.02). `one-sided` \
             fits the fluid particles alone, centred on the wall point, the velocity fit holding the wall point \
             at rest: second order (2.25) on the same test. The flow is the same for both.",
            plan.wall_fit.name()
        ),
        format!(
            "Known error at the wall [finding, mended in part by the Taylor ghosts]: the first particle off the \
             wall carries a pressure error, seen as the first-point excess on the stagnation line (the \
             stagnation-line figure of the Re = 40 report). Its measurements over the resolution, the Mach \
             number, the flux and the ghosts, and our reading of it, are in {NOTES}."
        ),
        format!(
            "Area form {} in the default reading (DESIGN.md 2.2b). The polar cloud is not a lattice, but it is \
             smooth (no jitter): the strong area, consistent on any cloud, is the default here; the paper's \
             symmetric area runs in the `paper` readings and in every reading with `--set area=symmetric` \
             (the readings table).",
            default.area().name()
        ),
        format!(
            "Face gradient of the viscous flux: {} (a fix of ours beside eq. 17, `--set face_gradient=fit|corrected`). \
             The fits' own gradients at the midpoint (eq. 17, `fit`) feed an odd-even mode: on a lattice its \
             viscous power is positive (solver test corrected_face_gradient_damps_the_odd_even_mode), and on the \
             paper-size cloud at Re = 40 that mode grew in the recirculation zone until the Rusanov run went \
             non-physical ({NOTES}). `corrected` replaces the component along x_j - x_i of the two sides' mean \
             gradient by the difference of the particle values over |x_j - x_i|: exact for quadratic fields \
             like the fits, and it damps the mode.",
            default.face_gradient().name()
        ),
        format!(
            "Odd-even damping of the reconstruction: alpha = {} (a fix of ours beside eq. 16, \
             `--set jump_damping=0` for the paper's scheme): each side's midpoint value moves by -+ alpha r / 2 \
             with r = (U_j - U_i) - (grad_i + grad_j) . (x_j - x_i) / 2, which is zero for quadratic fields and \
             O(1) on an odd-even mode. Without it the quadratic fits alias the reconstructed jump of that mode to \
             the wrong sign on a lattice, so the Rusanov dissipation feeds it (solver test \
             jump_damping_damps_the_odd_even_mode), and the polar cloud is a lattice locally: with the corrected \
             face gradient alone, the Rusanov run at the paper size still went non-physical ({NOTES}).",
            default.jump_damping(plan.damping(default.degree).0)
        ),
    ]
}
