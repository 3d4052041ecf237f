//! Running a [`Problem`] through the [`Driver`], what a finished run gives
//! back ([`Solution`]), and the checks that end an example ([`check`]).

use super::{March, Observer, Problem, RunOptions};
use crate::drive::{CaseData, Driver, End, Outcome};
use crate::harness::{Context, Gate};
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
    /// line `opts`, in a pool of `--threads` threads: its files go under
    /// `--out`/`<program>/`. Errors: a problem that cannot be built, a state
    /// that leaves the physical range (the step and time named), a stop on
    /// Ctrl-C (the checkpoint named).
    pub fn run(self, opts: &RunOptions) -> Result<Solution<D>> {
        let ctx = opts.context()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(ctx.threads)
            .build()?;
        pool.install(|| self.run_in(&ctx, opts.program(), &opts.settings()))
    }

    /// [`Problem::run`] under a [`Context`] of the runner, as a case's
    /// simulation: its files go under `<out>/<folder>/`, and `settings`
    /// (the case's parameters) join the checkpoint's label.
    pub fn run_in(mut self, ctx: &Context, folder: &str, settings: &str) -> Result<Solution<D>> {
        let end = match (self.end, self.march) {
            (None, _) => bail!(
                "problem `{}`: no end: give one with .until(t_end) or .steps(n)",
                self.name
            ),
            (Some(End::Time(_)), march @ (March::Fixed(_) | March::Local(_))) => bail!(
                "problem `{}`: {march:?} steps need an end in steps: .steps(n)",
                self.name
            ),
            (Some(end), _) => end,
        };
        let mut sim = self.build()?;
        let initial = sim.totals();
        let label = self.label(&sim, settings);
        let (mut driver, _) = Driver::start(ctx, folder, &self.name, label, &mut sim, end)?;
        let clock = Instant::now();
        let observer = self.observer.take();
        if let Outcome::BlewUp(e) = advance(&mut driver, &mut sim, end, self.march, observer)? {
            bail!(
                "problem `{}` stopped at step {} (t = {:e}): {e}",
                self.name,
                sim.steps,
                sim.time
            );
        }
        let wall_seconds = driver.earlier_wall_seconds() + clock.elapsed().as_secs_f64();
        driver.finish(&sim, &CaseData::new())?;
        Ok(Solution {
            sim,
            initial,
            wall_seconds,
        })
    }
}

/// Runs `sim` to `end` through `driver` with steps sized by `march` (a
/// time end takes CFL steps), calling `observer` after every step.
fn advance<const D: usize>(
    driver: &mut Driver,
    sim: &mut Simulation<D>,
    end: End,
    march: March,
    mut observer: Option<Observer<D>>,
) -> Result<Outcome> {
    let mut observe = |s: &Simulation<D>| {
        observer
            .as_mut()
            .map_or(ControlFlow::Continue(()), |o| o(s))
    };
    let none = CaseData::new;
    match (end, march) {
        (End::Time(t_end), March::Cfl(cfl)) => {
            driver.advance_observed(sim, t_end, cfl, &none, |s| {
                let _ = observe(s);
            })
        }
        (End::Time(_), _) => bail!("{march:?} steps need an end in steps"),
        (End::Steps(steps), march) => driver.advance_steps_with(sim, steps, &none, |s| {
            match march {
                March::Cfl(cfl) => s.step(s.stable_dt(cfl))?,
                March::Fixed(dt) => s.step(dt)?,
                March::Local(cfl) => s.step_local(cfl).map(|_| ())?,
            }
            Ok(observe(s))
        }),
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
