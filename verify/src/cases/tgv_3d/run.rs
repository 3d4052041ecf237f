//! One tgv-3d run: the time loop with its samples, the Q slice and
//! checkpoints, in one process or on several ranks ([`super::ranked`]).

use super::super::history::{self, Sample, Sampled};
use super::plan::{Flow, Plan, Variant};
use super::setup::problem;
use crate::drive::{CaseData, Driver, End, OnRanks, Outcome};
use crate::harness::Context;
use sphmls::turbulence::{q_criterion, velocity_gradients};
use sphmls::Simulation;
use std::f64::consts::PI;
use std::time::Instant;

pub struct Run {
    pub variant: Variant,
    /// The solver's name of the run's reading.
    pub reading: String,
    pub n: usize,
    pub samples: Vec<Sample>,
    /// -dEk/dt at each sample.
    pub rate: Vec<f64>,
    /// Q at the particles of the slice nearest z = pi at the end: (x, y, Q).
    pub q_slice: Vec<(f64, f64, f64)>,
    pub steps: usize,
    pub wall: f64,
    /// Why the run stopped before its end (a non-physical state), if it did.
    pub failure: Option<String>,
}

impl Run {
    /// `inviscid, paper (k = 3) + low-Mach Rusanov`.
    pub fn label(&self) -> String {
        format!("{}, {}", self.variant.flow.label(), self.reading)
    }
    pub fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }
    pub fn energy_at(&self, t: f64) -> f64 {
        self.samples
            .iter()
            .find(|s| (s.t - t).abs() < 1e-9)
            .map_or(f64::NAN, |s| s.stats.kinetic_energy)
    }
    /// Ek at the last sample over Ek(0); NaN for a run that stopped early.
    pub fn final_energy_ratio(&self) -> f64 {
        let e0 = self.samples[0].stats.kinetic_energy;
        match (&self.failure, self.samples.last()) {
            (None, Some(s)) => s.stats.kinetic_energy / e0,
            _ => f64::NAN,
        }
    }
    /// Peak of -dEk/dt, skipping the first sample (one-sided difference).
    pub fn peak_dissipation(&self) -> (f64, f64) {
        let t = self.times();
        history::peak(&t[1..], &self.rate[1..])
    }
    pub fn is_flow(&self, flow: Flow) -> bool {
        self.variant.flow == flow
    }
}

/// The checkpoint data of a run: the sample counter `next_sample` and the samples.
fn encode(k: usize, samples: &[Sample]) -> CaseData {
    history::with_samples(CaseData::new().with("next_sample", [k as f64]), samples)
}

/// The inverse of [`encode`]; `None` if the data do not have its series.
fn decode(data: &CaseData) -> Option<(usize, Vec<Sample>)> {
    Some((data.value("next_sample")? as usize, history::samples(data)?))
}

/// The Q slice of a tgv-3d run, in one process or on the ranks of a run
/// on several ([`super::ranked`]).
pub trait QSlice: Sampled {
    /// Q at the particles of the layer of an `n³` lattice nearest z = pi:
    /// (x, y, Q), in the writing process.
    fn q_slice(&self, n: usize) -> Vec<(f64, f64, f64)>;
}

impl QSlice for Simulation<3> {
    fn q_slice(&self, n: usize) -> Vec<(f64, f64, f64)> {
        let grads = velocity_gradients(self);
        self.cloud
            .x
            .iter()
            .zip(&grads)
            .filter(|(x, _)| in_q_slice(x, n))
            .map(|(x, g)| (x[0], x[1], q_criterion(g)))
            .collect()
    }
}

/// The run of `variant` at `n³`: in one process, or on the ranks of
/// `ctx` ([`super::ranked`]).
pub fn run_one(variant: Variant, n: usize, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let problem = problem(variant, n, plan)?;
    match &ctx.ranks {
        None => drive(&mut problem.build()?, variant, n, plan, ctx),
        Some(ranks) => {
            let sim = problem.build_on_ranks(&**ranks)?;
            drive(&mut OnRanks::new(sim, ranks), variant, n, plan, ctx)
        }
    }
}

/// The time loop of [`run_one`] on `sim`, with its samples and checkpoints.
fn drive(
    sim: &mut impl QSlice,
    variant: Variant,
    n: usize,
    plan: &Plan,
    ctx: &Context,
) -> anyhow::Result<Run> {
    let reading = sim.reading();
    let mut samples = vec![sim.sample()];
    let mut k = 1;
    let stem = format!("{}-{n}", variant.stem());
    let label = format!(
        "tgv-3d {stem} {} t_end={} sample={} cfl={}",
        plan.scheme(variant.reading).describe(),
        plan.t_end,
        plan.sample,
        plan.cfl,
    );
    let end = End::Time(plan.t_end);
    let (mut driver, saved) = Driver::start(ctx, "tgv-3d", &stem, label, sim, end)?;
    if let Some(data) = saved {
        (k, samples) = decode(&data).ok_or_else(|| {
            anyhow::anyhow!("tgv-3d {stem}: the checkpoint's time series is damaged")
        })?;
    }
    let clock = Instant::now();
    let mut failure = None;
    while sim.time() < plan.t_end * (1.0 - 1e-12) {
        let target = (k as f64 * plan.sample).min(plan.t_end);
        let outcome = driver.advance(sim, target, plan.cfl, &|| encode(k, &samples))?;
        if let Outcome::BlewUp(e) = outcome {
            failure = Some(format!("stopped at t = {:.3}: {e}", sim.time()));
            break;
        }
        samples.push(Sample {
            t: target,
            ..sim.sample()
        });
        k += 1;
    }
    let earlier_wall = driver.earlier_wall_seconds();
    if failure.is_none() {
        driver.finish(sim, &encode(k, &samples))?;
    }
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    if ctx.writes() {
        let name = format!("timeseries-{}-{n}.csv", variant.stem());
        history::write_csv(&ctx.run_file("tgv-3d", &name)?, &samples, None)?;
    }
    Ok(Run {
        variant,
        reading,
        n,
        rate: history::dissipation_rate(&samples),
        samples,
        q_slice: sim.q_slice(n),
        steps: sim.steps(),
        wall,
        failure,
    })
}

/// Whether a particle at x is in the layer of an `n³` lattice nearest z = pi.
pub fn in_q_slice(x: &[f64; 3], n: usize) -> bool {
    let dx = 2.0 * PI / n as f64;
    (x[2] - (PI - 0.5 * dx)).abs() < 0.25 * dx
}
