//! The runs of walls through the time loop with its checkpoints: the
//! start-up flows against their series, and the exact-state checks (steady
//! Couette, uniform flow along slip walls).

use super::plan::{Plan, HEIGHT, HOLD_STEPS, RHO, SPEED};
use super::setup::{channel_sim, Flow};
use crate::drive::{CaseData, Driver, End, Outcome, StepSize};
use crate::harness::Context;
use anyhow::bail;
use sphmls::boundary::WallKind;
use sphmls::diagnostics::l2_norm;
use sphmls::time::body_force;
use sphmls::{RiemannSolver, Simulation};
use std::time::Instant;

/// The start-up runs of one flow: per Riemann solver, one run per level.
pub type FlowRuns = Vec<(RiemannSolver, Vec<Run>)>;

/// Everything the case ran.
pub struct Results {
    /// The start-up runs of each flow.
    pub flows: Vec<(Flow, FlowRuns)>,
    /// Steady Couette: max |u - U y/H| / U and max |v| / U after
    /// [`HOLD_STEPS`] steps.
    pub steady: (f64, f64),
    /// Uniform flow: the largest relative change between slip walls, and
    /// with a far field on top.
    pub slip: [f64; 2],
}

/// Runs every start-up flow of `plan` and the exact-state checks.
pub fn run_all(plan: &Plan, ctx: &Context) -> anyhow::Result<Results> {
    let mut flows = Vec::new();
    for flow in [Flow::Couette, Flow::Poiseuille] {
        let mut variants = Vec::new();
        for &riemann in &plan.riemann {
            let r = plan
                .levels
                .iter()
                .map(|&n| start_up(flow, riemann, n, plan, ctx))
                .collect::<anyhow::Result<Vec<_>>>()?;
            variants.push((riemann, r));
        }
        flows.push((flow, variants));
    }
    let steady = steady_couette(plan, ctx)?;
    let slip = [
        uniform_slip(plan, false, ctx)?,
        uniform_slip(plan, true, ctx)?,
    ];
    Ok(Results {
        flows,
        steady,
        slip,
    })
}

/// The run `stem` of `sim` through the driver, to `end`: `advance` takes its
/// steps. A blown-up state stops the case with its error.
fn drive(
    ctx: &Context,
    plan: &Plan,
    stem: &str,
    sim: &mut Simulation<2>,
    end: End,
) -> anyhow::Result<()> {
    let label = format!("walls {stem} {}", plan.describe());
    let (mut driver, _) = Driver::start(ctx, "walls", stem, label, sim, end)?;
    let outcome = match end {
        End::Time(t) => driver.advance(sim, t, plan.cfl, &CaseData::new)?,
        End::Steps(steps) => {
            driver.advance_steps(sim, steps, StepSize::Cfl(plan.cfl), &CaseData::new)?
        }
    };
    if let Outcome::BlewUp(e) = outcome {
        bail!("walls {stem}: {e}");
    }
    driver.finish(sim, &CaseData::new())
}

/// One start-up run.
pub struct Run {
    /// Particles across.
    pub n: usize,
    /// L2^N norm of the velocity error relative to U.
    pub l2: f64,
    /// Max norm of the velocity error relative to U.
    pub max: f64,
    /// Ghost particles at the end.
    pub ghosts: usize,
    /// Time steps taken.
    pub steps: usize,
    /// Wall seconds.
    pub wall: f64,
    /// (y, u) of the particles of the first column.
    pub profile: Vec<(f64, f64)>,
}

/// No-slip walls at rest (bottom) and moving at `(top, 0)`.
fn no_slip(plan: &Plan, top: f64) -> [WallKind<2>; 2] {
    [
        WallKind::NoSlip {
            velocity: [0.0; 2],
            ghosts: plan.ghosts,
        },
        WallKind::NoSlip {
            velocity: [top, 0.0],
            ghosts: plan.ghosts,
        },
    ]
}

/// The start-up of `flow` from rest with `riemann` at `n` across, to
/// `plan.t_visc`, against its series.
fn start_up(
    flow: Flow,
    riemann: RiemannSolver,
    n: usize,
    plan: &Plan,
    ctx: &Context,
) -> anyhow::Result<Run> {
    let top = match flow {
        Flow::Couette => SPEED,
        Flow::Poiseuille => 0.0,
    };
    let mut sim = channel_sim(plan, n, riemann, true, |_| no_slip(plan, top), |_| 0.0)?;
    if flow == Flow::Poiseuille {
        sim.source = Some(body_force([
            8.0 * plan.nu() * SPEED / (HEIGHT * HEIGHT),
            0.0,
        ]));
    }
    let clock = Instant::now();
    let stem = format!("{}-{}-{n}", flow.name().to_lowercase(), riemann.name());
    let t_end = plan.t_visc * HEIGHT * HEIGHT / plan.nu();
    drive(ctx, plan, &stem, &mut sim, End::Time(t_end))?;
    let errors: Vec<f64> = sim
        .fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .map(|(u, x)| (u.mom[0] / u.rho - flow.exact(x[1], plan.t_visc)) / SPEED)
        .collect();
    let x0 = sim.cloud.x[0][0];
    let profile = sim
        .fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .filter(|(_, x)| x[0] == x0)
        .map(|(u, x)| (x[1], u.mom[0] / u.rho))
        .collect();
    Ok(Run {
        n,
        l2: l2_norm(errors.iter().copied()),
        max: errors.iter().fold(0.0f64, |m, e| m.max(e.abs())),
        ghosts: sim.boundary().map_or(0, |b| b.ghosts().len()),
        steps: sim.steps,
        wall: clock.elapsed().as_secs_f64(),
        profile,
    })
}

/// The steady Couette profile `u = U y / H` after [`HOLD_STEPS`] steps: the
/// largest deviation of u and of v, relative to U.
fn steady_couette(plan: &Plan, ctx: &Context) -> anyhow::Result<(f64, f64)> {
    let n = plan.hold_n;
    let walls = |_| no_slip(plan, SPEED);
    let mut sim = channel_sim(plan, n, RiemannSolver::Rusanov, true, walls, |y| {
        SPEED * y / HEIGHT
    })?;
    let stem = format!("steady-couette-{n}");
    drive(ctx, plan, &stem, &mut sim, End::Steps(HOLD_STEPS))?;
    let mut du: f64 = 0.0;
    let mut dv: f64 = 0.0;
    for (u, x) in sim.fluid_states().iter().zip(&sim.cloud.x) {
        du = du.max((u.mom[0] / u.rho - SPEED * x[1] / HEIGHT).abs() / SPEED);
        dv = dv.max((u.mom[1] / u.rho).abs() / SPEED);
    }
    Ok((du, dv))
}

/// Uniform inviscid flow `u = (U, 0)` between slip walls (bottom) and a slip
/// wall or far field (top): the largest relative change of any component.
fn uniform_slip(plan: &Plan, far_field: bool, ctx: &Context) -> anyhow::Result<f64> {
    let n = plan.hold_n;
    let walls = |state| {
        let top = if far_field {
            WallKind::FarField { state }
        } else {
            WallKind::Slip
        };
        [WallKind::Slip, top]
    };
    let mut sim = channel_sim(plan, n, RiemannSolver::Rusanov, false, walls, |_| SPEED)?;
    let start = sim.fluid_states().to_vec();
    let stem = format!("slip-{}{n}", if far_field { "far-field-" } else { "" });
    drive(ctx, plan, &stem, &mut sim, End::Steps(HOLD_STEPS))?;
    let mut worst: f64 = 0.0;
    for (u, e) in sim.fluid_states().iter().zip(&start) {
        let scale = [RHO, SPEED, SPEED, e.energy];
        for ((a, b), s) in u.to_vec().into_iter().zip(e.to_vec()).zip(scale) {
            worst = worst.max((a - b).abs() / s);
        }
    }
    Ok(worst)
}
