//! One vortex run: the time loop to `t_end` with its checkpoints, the
//! density error against the exact solution and the drift of the totals.

use super::plan::{Config, Plan};
use super::setup::{exact, initial};
use crate::drive::{CaseData, Driver, End, Outcome};
use crate::harness::Context;
use sphmls::diagnostics::{l2_norm, totals, Totals};
use sphmls::{IdealGas, Simulation};
use std::time::Instant;

/// What one run of a configuration at one resolution measured.
pub struct Run {
    /// Particles per axis.
    pub n: usize,
    /// Why the run stopped early, if it did (the error is then NaN).
    pub failure: Option<String>,
    /// L2^N norm of rho - rho_exact at `t_end`.
    pub error: f64,
    /// Time steps taken.
    pub steps: usize,
    /// Wall seconds, those of a resumed run's earlier part included.
    pub wall: f64,
    /// Relative drift of mass and energy, momentum drift over the initial mass,
    /// relative drift of total volume.
    pub drift: [f64; 5],
    /// (x, y, rho) of every particle at `t_end`.
    pub final_density: Vec<(f64, f64, f64)>,
}

/// Runs `cfg` at `n` particles per axis to `plan.t_end`. A run that blows
/// up writes its last good state and is reported, not an error.
pub fn run_one(cfg: Config, n: usize, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let gas = IdealGas::default();
    let mut sim = initial(cfg, n, plan)?;
    let n_particles = sim.cloud.len();
    let start = totals(&sim.cloud, &sim.states);
    let stem = format!("{}-{n}", cfg.file_stem());
    let label = format!(
        "vortex {stem} {} t_end={} cfl={}",
        plan.scheme.describe(),
        plan.t_end,
        plan.cfl
    );
    let (mut driver, _) =
        Driver::start(ctx, "vortex", &stem, label, &mut sim, End::Time(plan.t_end))?;
    let clock = Instant::now();
    let outcome = driver.advance(&mut sim, plan.t_end, plan.cfl, &CaseData::new)?;
    if let Outcome::BlewUp(err) = outcome {
        return blown_up(cfg, n, &sim, &gas, err, clock, ctx);
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &CaseData::new())?;
    debug_assert_eq!(n_particles, n * n);
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    let end = totals(&sim.cloud, &sim.states);
    let error = l2_norm(
        sim.cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| u.rho - exact(&gas, x, plan.t_end, cfg.u_inf()).rho),
    );
    Ok(Run {
        n,
        failure: None,
        error,
        steps: sim.steps,
        wall,
        drift: drift(&start, &end),
        final_density: sim
            .cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| (x[0], x[1], u.rho))
            .collect(),
    })
}

/// Relative drift of mass and energy, momentum drift over the initial mass,
/// relative drift of total volume, from `start` to `end`.
fn drift(start: &Totals<2>, end: &Totals<2>) -> [f64; 5] {
    [
        (end.mass - start.mass) / start.mass,
        (end.momentum[0] - start.momentum[0]) / start.mass,
        (end.momentum[1] - start.momentum[1]) / start.mass,
        (end.energy - start.energy) / start.energy,
        (end.volume - start.volume) / start.volume,
    ]
}

/// The run that blew up with `err`: writes its last good state beside the
/// report and names the file in the failure.
fn blown_up(
    cfg: Config,
    n: usize,
    sim: &Simulation<2>,
    gas: &IdealGas,
    err: impl std::fmt::Display,
    clock: Instant,
    ctx: &Context,
) -> anyhow::Result<Run> {
    let path = ctx.run_file("vortex", &format!("last-good-{}-{n}.csv", cfg.file_stem()))?;
    sphmls::io::write_particles_csv(&path, &sim.cloud, &sim.states, gas)?;
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Run {
        n,
        failure: Some(format!("{err}; last good state in {file}")),
        error: f64::NAN,
        steps: sim.steps,
        wall: clock.elapsed().as_secs_f64(),
        drift: [f64::NAN; 5],
        final_density: Vec::new(),
    })
}
