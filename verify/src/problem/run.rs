//! Running a [`Problem`] through the [`Driver`], what a finished run gives
//! back ([`Solution`]), and the checks that end an example ([`check`]).

use super::{March, Problem, RunOptions};
use crate::drive::{Driver, End, Outcome};
use crate::harness::Gate;
use anyhow::{bail, Result};
use sphmls::diagnostics::Totals;
use sphmls::{Point, Primitive, Simulation};
use std::ops::ControlFlow;
use std::time::Instant;

impl<const D: usize> Problem<D> {
    /// What the run's checkpoints are labelled with: a checkpoint of other
    /// settings is refused on `--resume`. The initial state and the source
    /// are closures and not part of it.
    fn label(&self, sim: &Simulation<D>, settings: &str) -> String {
        let walls: Vec<String> = self
            .walls
            .iter()
            .map(|(bc, s)| format!("{bc:?} on {s:?}"))
            .collect();
        format!(
            "problem {}: {} particles, sigma {}, {:?}, {}, {:?}, {:?}, walls [{}], {settings}",
            self.name,
            sim.n_fluid(),
            self.sigma,
            self.options,
            self.transport.name(),
            self.end,
            self.march,
            walls.join("; "),
        )
    }

    /// Builds the problem and runs it through the driver with the command
    /// line `opts`, in a pool of `--threads` threads. Errors: a problem
    /// that cannot be built, a state that leaves the physical range (the
    /// step and time named), a stop on Ctrl-C (the checkpoint named).
    pub fn run(self, opts: &RunOptions) -> Result<Solution<D>> {
        let threads = opts.threads();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        pool.install(|| self.run_here(opts))
    }

    fn run_here(mut self, opts: &RunOptions) -> Result<Solution<D>> {
        let Some(end) = self.end else {
            bail!(
                "problem `{}`: no end: give one with .until(t_end) or .steps(n)",
                self.name
            );
        };
        let ctx = opts.context()?;
        let mut sim = self.build()?;
        let initial = sim.totals();
        let label = self.label(&sim, &opts.settings());
        let (mut driver, _) =
            Driver::start(&ctx, opts.program(), &self.name, label, &mut sim, end)?;
        let clock = Instant::now();
        let mut observer = self.observer.take();
        let mut observe = |s: &Simulation<D>| {
            observer
                .as_mut()
                .map_or(ControlFlow::Continue(()), |o| o(s))
        };
        let none = Vec::new;
        let outcome = match (end, self.march) {
            (End::Time(t_end), March::Cfl(cfl)) => {
                driver.advance_observed(&mut sim, t_end, cfl, &none, |s| {
                    let _ = observe(s);
                })?
            }
            (End::Time(_), march) => bail!(
                "problem `{}`: {march:?} steps need an end in steps: .steps(n)",
                self.name
            ),
            (End::Steps(steps), march) => {
                driver.advance_steps_with(&mut sim, steps, &none, |s| {
                    match march {
                        March::Cfl(cfl) => s.step(s.stable_dt(cfl))?,
                        March::Fixed(dt) => s.step(dt)?,
                        March::Local(cfl) => s.step_local(cfl).map(|_| ())?,
                    }
                    Ok(observe(s))
                })?
            }
        };
        if let Outcome::BlewUp(e) = outcome {
            bail!(
                "problem `{}` stopped at step {} (t = {:e}): {e}",
                self.name,
                sim.steps,
                sim.time
            );
        }
        let wall_seconds = driver.earlier_wall_seconds() + clock.elapsed().as_secs_f64();
        driver.finish(&sim, &[])?;
        Ok(Solution {
            sim,
            initial,
            wall_seconds,
        })
    }
}

/// A finished run.
pub struct Solution<const D: usize> {
    /// The simulation at its end.
    pub sim: Simulation<D>,
    /// The totals of the fluid particles at t = 0.
    pub initial: Totals<D>,
    /// Wall seconds of the run, those of the processes it resumed from included.
    pub wall_seconds: f64,
}

impl<const D: usize> Solution<D> {
    /// Position, volume and primitive state of every fluid particle.
    pub fn particles(&self) -> impl Iterator<Item = (&Point<D>, f64, Primitive<D>)> + '_ {
        let gas = self.sim.options.gas;
        let n = self.sim.n_fluid();
        self.sim.cloud.x[..n]
            .iter()
            .zip(&self.sim.cloud.volume)
            .zip(self.sim.fluid_states())
            .map(move |((x, v), u)| (x, *v, gas.primitive(u)))
    }

    /// The relative change of the total mass since t = 0.
    pub fn mass_drift(&self) -> f64 {
        (self.sim.totals().mass - self.initial.mass) / self.initial.mass
    }
}

/// Prints each gate as `ok` or `FAILED` with its measured value and
/// criterion; an error names the gates that failed.
pub fn check(gates: &[Gate]) -> Result<()> {
    for g in gates {
        let verdict = if g.passed() { "ok    " } else { "FAILED" };
        println!(
            "{verdict} {}: {:.4e} ({})",
            g.name,
            g.measured,
            g.criterion.describe()
        );
    }
    let failed: Vec<&str> = gates
        .iter()
        .filter(|g| !g.passed())
        .map(|g| g.name.as_str())
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} of {} checks failed: {}",
            failed.len(),
            gates.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
