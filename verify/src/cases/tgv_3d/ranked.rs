//! One tgv-3d run on several ranks (`mpiexec -n N`, feature `mpi`): each
//! rank advances its share of the particles ([`RankSimulation`]), the
//! samples are reductions over the ranks' own particles, and only the Q
//! slice is gathered, on rank 0, which alone prints and writes the time
//! series. No checkpoints or ParaView files: those flags are refused on
//! several ranks.

use super::super::history::{self, Sample};
use super::plan::{Plan, Variant};
use super::run::{in_q_slice, Run};
use super::setup::problem;
use crate::harness::{CaseRanks, Context, Verbosity};
use sphmls::parallel::{RankSimulation, Ranks};
use sphmls::turbulence::q_criterion;
use std::time::Instant;

/// The run of `variant` at `n³` on `ranks`, as [`super::run::run_one`]
/// runs it in one process: the same steps and samples.
pub fn run_on_ranks(
    variant: Variant,
    n: usize,
    plan: &Plan,
    ctx: &Context,
    ranks: &CaseRanks,
) -> anyhow::Result<Run> {
    let ranks: &(dyn Ranks + Send + Sync) = &**ranks;
    let mut sim = problem(variant, n, plan)?.build_on_ranks(ranks)?;
    ctx.control.count_run();
    let reading = sim.options().reading().to_string();
    let stem = format!("{}-{n}", variant.stem());
    let talks = ctx.writes() && ctx.control.verbosity > Verbosity::Quiet;
    if talks {
        println!(
            "      run {stem} ({} particles, {} ranks) from t = 0 to {}",
            n * n * n,
            ranks.size(),
            plan.t_end
        );
    }
    let mut samples = vec![sample(&sim, ranks)];
    let clock = Instant::now();
    let mut failure = None;
    let mut k = 1;
    while sim.time < plan.t_end * (1.0 - 1e-12) {
        let target = (k as f64 * plan.sample).min(plan.t_end);
        // A failed step fails on every rank alike.
        if let Err(e) = sim.run_until(target, plan.cfl, ranks) {
            ctx.control.count_blow_up(&e.to_string());
            failure = Some(format!("stopped at t = {:.3}: {e}", sim.time));
            break;
        }
        samples.push(Sample {
            t: target,
            ..sample(&sim, ranks)
        });
        k += 1;
    }
    let wall = clock.elapsed().as_secs_f64();
    if talks {
        println!(
            "      done {stem}: t = {} after {} steps",
            sim.time, sim.steps
        );
    }
    if ctx.writes() {
        let name = format!("timeseries-{}-{n}.csv", variant.stem());
        history::write_csv(&ctx.run_file("tgv-3d", &name)?, &samples, None)?;
    }
    Ok(Run {
        variant,
        reading,
        n,
        rate: history::dissipation_rate(&samples),
        q_slice: q_slice(&sim, n, ranks),
        samples,
        steps: sim.steps,
        wall,
        failure,
    })
}

/// The sample of the current state, reduced over the ranks.
fn sample(sim: &RankSimulation<3>, ranks: &(impl Ranks + ?Sized)) -> Sample {
    Sample::on_ranks(sim, &sim.velocity_gradients(ranks), ranks)
}

/// The Q slice of [`super::run::run_one`], on rank 0 (empty on the
/// others): each rank's own particles in the layer, gathered there and
/// put in the particles' global order.
fn q_slice(
    sim: &RankSimulation<3>,
    n: usize,
    ranks: &(impl Ranks + ?Sized),
) -> Vec<(f64, f64, f64)> {
    let grads = sim.velocity_gradients(ranks);
    let owned = sim.owned();
    let (mut globals, mut values) = (Vec::new(), Vec::new());
    for ((&g, x), grad) in owned.global.iter().zip(&owned.x).zip(&grads) {
        if in_q_slice(x, n) {
            globals.push(g as u64);
            values.extend([x[0], x[1], q_criterion(grad)]);
        }
    }
    let globals = ranks.gather_u64(&globals).concat();
    let values = ranks.gather_f64(&values).concat();
    let mut slice: Vec<(u64, (f64, f64, f64))> = globals
        .into_iter()
        .zip(values.chunks_exact(3).map(|v| (v[0], v[1], v[2])))
        .collect();
    slice.sort_by_key(|&(g, _)| g);
    slice.into_iter().map(|(_, point)| point).collect()
}
