//! One cylinder run through [`crate::drive`]: local time steps to a steady
//! state (Re = 40) or the global step to an end time (the shedding cases),
//! its [`Record`] carried by the checkpoints, and what the finished run
//! measured.

use super::analysis::{
    asymmetry, nearest_cp, pressure_coefficient, speed_field, stagnation_line, vorticity_field,
    Coefficients, WallForces,
};
use super::plan::{Plan, STEADY_TOLERANCE, UNIT};
use super::readings::Reading;
use super::setup::{free_stream, set_up};
use super::Cylinder;
use crate::drive::{CaseData, Driver, End, Outcome};
use crate::harness::{Case, Context};
use anyhow::anyhow;
use sphmls::forces::{WallFit, WallSampler};
use sphmls::{IdealGas, Simulation};
use std::cell::RefCell;
use std::ops::ControlFlow;
use std::time::Instant;

/// A finished run of one reading.
pub struct Run {
    pub reading: Reading,
    /// (convective time or step, coefficients).
    pub history: Vec<(f64, Coefficients)>,
    /// Steady: (step, residual relative to the first step).
    pub residual: Vec<(f64, f64)>,
    pub final_coefficients: Coefficients,
    pub cp: Vec<(f64, f64)>,
    /// Steady: the forces of the final state by the other wall fit.
    pub other_fit: Option<WallForces>,
    /// Steady: (distance from the wall / D, C_p) of the fluid particles on
    /// the upstream axis, nearest first.
    pub stagnation_line: Vec<(f64, f64)>,
    pub asymmetry: f64,
    pub steps: usize,
    pub wall: f64,
    /// (x, y, |u|/U) and (x, y, vorticity D/U) of the fluid particles.
    pub speed: Vec<(f64, f64, f64)>,
    pub vorticity: Vec<(f64, f64, f64)>,
    pub particles: usize,
    pub ghosts: usize,
}

/// A run that went non-physical before its end.
pub struct Failure {
    pub reading: Reading,
    /// Steps taken and the time reached (local steps and their clock when
    /// steady, convective units when shedding) before the failed step.
    pub steps: usize,
    pub time: f64,
    /// The share of the planned steps or time that was run.
    pub completed: f64,
    pub error: String,
    /// Wall seconds of the run, earlier sessions' included.
    pub wall: f64,
}

impl Run {
    /// The reading's name in tables and gates.
    pub fn label(&self) -> String {
        self.reading.short_name()
    }

    /// The wall pressure coefficient at the sample nearest to `theta`
    /// (radians from the rear stagnation point): C_p(0) at the base, C_p(pi)
    /// at the front of Table 1.
    pub fn cp_at(&self, theta: f64) -> f64 {
        nearest_cp(&self.cp, theta)
    }
}

/// What a run records as it goes. Its checkpoints carry it, so a resumed
/// run reports its whole history.
#[derive(Clone, Debug, Default, PartialEq)]
struct Record {
    /// (convective time or step, coefficients).
    history: Vec<(f64, Coefficients)>,
    /// Steady: (step, RMS over the fluid of the change of rho over each
    /// particle's local step).
    residual: Vec<(f64, f64)>,
}

impl Record {
    /// The residual relative to that of the first step.
    fn relative_residual(&self) -> Vec<(f64, f64)> {
        let r0 = self.residual.first().map_or(f64::NAN, |p| p.1);
        self.residual
            .iter()
            .map(|&(step, r)| (step, r / r0))
            .collect()
    }

    /// Whether the last residual is below [`STEADY_TOLERANCE`] of the first.
    fn converged(&self) -> bool {
        match (self.residual.first(), self.residual.last()) {
            (Some(first), Some(last)) => last.1 / first.1 < STEADY_TOLERANCE,
            _ => false,
        }
    }

    /// As checkpoint data: `history` (rows time or step, pressure C_D,
    /// viscous C_D, C_L) and `residual` (rows step, residual).
    fn encode(&self) -> CaseData {
        CaseData::new()
            .with_rows(
                "history",
                self.history
                    .iter()
                    .map(|(t, c)| [*t, c.cd_pressure, c.cd_viscous, c.cl]),
            )
            .with_rows("residual", self.residual.iter().map(|&(s, r)| [s, r]))
    }

    /// The inverse of [`Record::encode`]; `None` if the data do not have its
    /// series.
    fn decode(data: &CaseData) -> Option<Self> {
        let history = data
            .rows::<4>("history")?
            .into_iter()
            .map(|[t, cd_pressure, cd_viscous, cl]| {
                let c = Coefficients {
                    cd_pressure,
                    cd_viscous,
                    cl,
                };
                (t, c)
            })
            .collect();
        let residual = data.rows::<2>("residual")?;
        let residual = residual.into_iter().map(|[s, r]| (s, r)).collect();
        Some(Record { history, residual })
    }
}

/// One local time step of a steady run of at most `plan.steps` steps, at
/// Courant number `plan.cfl`: records its residual and, at steps 1, 11, 21,
/// ..., at the last step and once more on convergence, the coefficients.
/// Breaks when the residual has fallen below [`STEADY_TOLERANCE`] of the first.
fn steady_step(
    sim: &mut Simulation<2>,
    sampler: &WallSampler<2>,
    plan: &Plan,
    record: &mut Record,
) -> sphmls::Result<ControlFlow<()>> {
    let before: Vec<f64> = sim.fluid_states().iter().map(|u| u.rho).collect();
    let dts = sim.stable_dts(plan.cfl);
    sim.step_local(plan.cfl)?;
    let r = (sim
        .fluid_states()
        .iter()
        .zip(&before)
        .zip(&dts)
        .map(|((u, b), dt)| ((u.rho - b) / dt).powi(2))
        .sum::<f64>()
        / before.len() as f64)
        .sqrt();
    let step = sim.steps;
    record.residual.push((step as f64, r));
    let converged = record.converged();
    let sample = || (step as f64, Coefficients::of(&sampler.sample(sim)));
    if step % 10 == 1 || step == plan.steps {
        record.history.push(sample());
    }
    if converged {
        record.history.push(sample());
        return Ok(ControlFlow::Break(()));
    }
    Ok(ControlFlow::Continue(()))
}

/// The run of `case` with `reading` through the driver: the steady case in
/// local time steps to a steady state or `plan.steps`, the unsteady ones to
/// `plan.t_end`; a [`Failure`] if it goes non-physical. Checkpoints are
/// named `<reading stem>-<n_theta>` and labelled with [`Plan::describe`].
pub fn run_one(
    case: &Cylinder,
    plan: &Plan,
    reading: Reading,
    ctx: &Context,
) -> anyhow::Result<Result<Run, Failure>> {
    let (mut sim, sampler, _) = set_up(case.re, plan, reading, !case.steady())?;
    let clock = Instant::now();
    let name = case.name();
    let stem = format!("{}-{}", reading.stem(), plan.n_theta);
    let t_end = plan.t_end * UNIT;
    let end = if case.steady() {
        End::Steps(plan.steps)
    } else {
        End::Time(t_end)
    };
    let label = format!("{name} {stem} {}", plan.describe(reading));
    let (mut driver, saved) = Driver::start(ctx, name, &stem, label, &mut sim, end)?;
    let record = RefCell::new(match saved {
        Some(data) => Record::decode(&data)
            .ok_or_else(|| anyhow!("{name} {stem}: the checkpoint's history is damaged"))?,
        None => Record::default(),
    });
    let extra = || record.borrow().encode();
    let outcome = if !case.steady() {
        driver.advance_observed(&mut sim, t_end, plan.cfl, &extra, |s| {
            let c = Coefficients::of(&sampler.sample(s));
            record.borrow_mut().history.push((s.time / UNIT, c));
        })?
    } else if record.borrow().converged() {
        // A resumed run that had reached its steady state.
        Outcome::Reached
    } else {
        driver.advance_steps_with(&mut sim, plan.steps, &extra, |sim| {
            steady_step(sim, &sampler, plan, &mut record.borrow_mut())
        })?
    };
    if let Outcome::BlewUp(e) = outcome {
        let (time, completed) = if case.steady() {
            (sim.time, sim.steps as f64 / plan.steps as f64)
        } else {
            (sim.time / UNIT, sim.time / t_end)
        };
        return Ok(Err(Failure {
            reading,
            steps: sim.steps,
            time,
            completed,
            error: format!("{e}"),
            wall: driver.earlier_wall_seconds() + clock.elapsed().as_secs_f64(),
        }));
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &extra())?;
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    finished(
        case,
        plan,
        reading,
        &sim,
        &sampler,
        record.into_inner(),
        wall,
    )
    .map(Ok)
}

/// What the finished run `sim` of `reading` measured, with its `record` and
/// `wall` seconds.
fn finished(
    case: &Cylinder,
    plan: &Plan,
    reading: Reading,
    sim: &Simulation<2>,
    sampler: &WallSampler<2>,
    record: Record,
    wall: f64,
) -> anyhow::Result<Run> {
    let gas = IdealGas::default();
    let p_inf = gas.pressure(&free_stream(&gas, plan.mach));
    let f = sampler.sample(sim);
    let other_fit = match [WallFit::Ghosts, WallFit::OneSided]
        .into_iter()
        .find(|&fit| fit != plan.wall_fit)
    {
        Some(fit) if case.steady() => Some(WallForces::of(sim, sampler, fit, p_inf)?),
        _ => None,
    };
    Ok(Run {
        reading,
        residual: record.relative_residual(),
        history: record.history,
        final_coefficients: Coefficients::of(&f),
        cp: pressure_coefficient(&f, p_inf),
        other_fit,
        stagnation_line: if case.steady() {
            stagnation_line(sim, p_inf)
        } else {
            Vec::new()
        },
        asymmetry: asymmetry(sim, plan.n_theta, &gas),
        steps: sim.steps,
        wall,
        speed: speed_field(sim, &gas),
        vorticity: vorticity_field(sim),
        particles: sim.n_fluid(),
        ghosts: sim.boundary().map_or(0, |b| b.ghosts().len()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_reads_back_from_its_checkpoint_data_and_knows_when_it_converged() {
        let c = Coefficients {
            cd_pressure: 1.2,
            cd_viscous: 0.4,
            cl: -1e-9,
        };
        let mut record = Record {
            history: vec![(1.0, c), (11.0, Coefficients::default())],
            residual: vec![(1.0, 2.0), (2.0, 1.0)],
        };
        assert_eq!(Record::decode(&record.encode()), Some(record.clone()));
        assert_eq!(record.relative_residual(), [(1.0, 1.0), (2.0, 0.5)]);
        assert!(!record.converged());
        record.residual.push((3.0, 1e-6));
        assert!(record.converged());
        assert_eq!(
            Record::decode(&Record::default().encode()),
            Some(Record::default())
        );
        let data = record.encode();
        let residual = data.series("residual").unwrap();
        let cut = data.clone().with("residual", residual[1..].iter().copied());
        assert_eq!(Record::decode(&cut), None);
        assert_eq!(Record::decode(&CaseData::new().with("history", [])), None);
        assert!(!Record::default().converged());
    }
}
