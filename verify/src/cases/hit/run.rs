//! One hit run: the fixed-step loop with its samples, the spectrum near
//! t/tau = 0.3 and checkpoints.

use super::super::history::{self, Sample, Sampled};
use super::plan::{steps_per_tau, Plan, Variant, SAMPLES_PER_TAU, SPECTRUM_TIME};
use super::setup::{problem, tau, K0};
use crate::drive::{CaseData, Driver, End, OnRanks, Outcome, StepSize};
use crate::harness::Context;
use sphmls::turbulence::{Lattice, Spectrum};
use sphmls::{Point, State};
use std::time::Instant;

pub struct Run {
    pub variant: Variant,
    /// The solver's name of the run's reading.
    pub reading: String,
    pub samples: Vec<Sample>,
    /// The spectra of sqrt(rho) u at t = 0 and nearest t/tau = 0.3 (or the end), with their t/tau.
    pub initial_spectrum: Spectrum,
    pub spectrum: (f64, Spectrum),
    /// Dilatational share of the initial velocity energy.
    pub initial_dilatational: f64,
    pub steps: usize,
    pub max_cfl: f64,
    pub wall: f64,
    /// Why the run stopped before its end (a non-physical state), if it did.
    pub failure: Option<String>,
}

impl Run {
    /// `paper (k = 3) + low-Mach Rusanov 16³`.
    pub fn label(&self) -> String {
        format!("{} {}³", self.reading, self.variant.n)
    }

    /// Ek at the last sample over Ek(0); NaN for a run that stopped early.
    pub fn final_energy_ratio(&self) -> f64 {
        let e0 = self.samples[0].stats.kinetic_energy;
        match (&self.failure, self.samples.last()) {
            (None, Some(s)) => s.stats.kinetic_energy / e0,
            _ => f64::NAN,
        }
    }

    /// The largest ratio `E(k + 1) / E(k)` over the upper half of the
    /// resolved shells, k0 <= k < n/2, of the spectrum near t/tau = 0.3:
    /// above 1 where energy piles up at the smallest scales.
    pub fn pile_up(&self) -> f64 {
        let spectrum = &self.spectrum.1;
        (K0 as usize..self.variant.n / 2)
            .map(|k| spectrum.energy[k + 1] / spectrum.energy[k])
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

fn weighted_velocity(states: &[State<3>]) -> Vec<Point<3>> {
    states
        .iter()
        .map(|u| {
            let s = u.rho.sqrt();
            u.mom.map(|m| m / s)
        })
        .collect()
}

/// What a run has gathered by a step: the last step whose samples are taken,
/// the largest CFL number, the samples and the spectrum near t/tau = 0.3
/// once taken.
#[derive(Clone, Debug, Default)]
struct Gathered {
    done: usize,
    max_cfl: f64,
    samples: Vec<Sample>,
    spectrum: Option<(f64, Spectrum)>,
}

impl Gathered {
    /// As checkpoint data: `done`, `max_cfl`, the samples and, once taken,
    /// the spectrum (`spectrum_time` in t/tau, `wavenumber`, `energy`).
    fn encode(&self) -> CaseData {
        let mut data = CaseData::new()
            .with("done", [self.done as f64])
            .with("max_cfl", [self.max_cfl]);
        data = history::with_samples(data, &self.samples);
        if let Some((t, s)) = &self.spectrum {
            data = data
                .with("spectrum_time", [*t])
                .with("wavenumber", s.wavenumber.iter().copied())
                .with("energy", s.energy.iter().copied());
        }
        data
    }

    /// The inverse of [`Gathered::encode`]; `None` if the data do not have
    /// its series.
    fn decode(data: &CaseData) -> Option<Self> {
        let spectrum = match data.value("spectrum_time") {
            None => None,
            Some(t) => {
                let wavenumber = data.series("wavenumber")?.to_vec();
                let energy = data.series("energy")?.to_vec();
                if wavenumber.len() != energy.len() {
                    return None;
                }
                Some((t, Spectrum { wavenumber, energy }))
            }
        };
        Some(Self {
            done: data.value("done")? as usize,
            max_cfl: data.value("max_cfl")?,
            samples: history::samples(data)?,
            spectrum,
        })
    }
}

/// The run of `variant`: in one process, or on the ranks of `ctx`, where
/// every rank samples alike and the spectra are computed on rank 0 from
/// the gathered states and sent to the others.
pub fn run_one(variant: Variant, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let n = variant.n;
    let problem = problem(n, plan.choices.sigma, plan.seed)?.scheme(variant.options(plan)?);
    let lattice = Lattice::cube(&problem.initial_cloud()?, n)?;
    match &ctx.ranks {
        None => drive(&mut problem.build()?, &lattice, variant, plan, ctx),
        Some(ranks) => {
            let sim = problem.build_on_ranks(&**ranks)?;
            drive(&mut OnRanks::new(sim, ranks), &lattice, variant, plan, ctx)
        }
    }
}

/// The fixed-step loop of [`run_one`] on `sim`, whose particles are those
/// of `lattice`.
fn drive(
    sim: &mut impl Sampled,
    lattice: &Lattice,
    variant: Variant,
    plan: &Plan,
    ctx: &Context,
) -> anyhow::Result<Run> {
    let n = variant.n;
    let reading = sim.reading();
    let initial = sim.whole_states();
    let dilatational = initial
        .as_ref()
        .map(|states| {
            let velocity: Vec<Point<3>> = states.iter().map(|u| u.mom.map(|m| m / u.rho)).collect();
            lattice.dilatational_fraction(&velocity)
        })
        .transpose();
    let initial_dilatational =
        writer_values(sim, dilatational.map(|d| d.into_iter().collect()))?[0];
    let initial_spectrum = spectrum(sim, lattice, initial.as_deref())?;
    let per_tau = steps_per_tau(n);
    let dt = tau() / per_tau as f64;
    let total = plan.total_steps(n);
    let every = if plan.quick_steps.is_some() {
        1
    } else {
        (per_tau / SAMPLES_PER_TAU).max(1)
    };
    let spectrum_step = ((SPECTRUM_TIME * per_tau as f64).round() as usize).min(total);
    let mut run = Gathered {
        samples: vec![sim.sample()],
        ..Gathered::default()
    };
    let stem = variant.stem();
    let label = format!(
        "hit {stem} {} seed={} steps={total} dt={dt:e}",
        plan.scheme(variant.reading).describe(),
        plan.seed,
    );
    let (mut driver, saved) = Driver::start(ctx, "hit", &stem, label, sim, End::Steps(total))?;
    if let Some(data) = saved {
        run = Gathered::decode(&data).ok_or_else(|| {
            anyhow::anyhow!("hit {stem}: the checkpoint's time series is damaged")
        })?;
    }
    let clock = Instant::now();
    let mut failure = None;
    while run.done < total {
        let step = run.done + 1;
        // A checkpoint written during the step holds the state after it, but
        // not yet its samples: a resumed run takes only those.
        if sim.steps() < step {
            // The CFL number of the fixed step: dt / (CFL-1 step).
            run.max_cfl = run.max_cfl.max(dt / sim.stable_dt(1.0));
            let extra = || run.encode();
            let outcome = driver.advance_steps(sim, step, StepSize::Fixed(dt), &extra)?;
            if let Outcome::BlewUp(e) = outcome {
                failure = Some(format!("stopped at step {step}: {e}"));
                break;
            }
        }
        if step.is_multiple_of(every) || step == total {
            run.samples.push(sim.sample());
        }
        if step == spectrum_step {
            let now = spectrum(sim, lattice, sim.whole_states().as_deref())?;
            run.spectrum = Some((sim.time() / tau(), now));
        }
        run.done = step;
    }
    let earlier_wall = driver.earlier_wall_seconds();
    if failure.is_none() {
        driver.finish(sim, &run.encode())?;
    }
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    if ctx.writes() {
        let name = format!("timeseries-{}.csv", variant.stem());
        history::write_csv(&ctx.run_file("hit", &name)?, &run.samples, Some(tau()))?;
    }
    Ok(Run {
        variant,
        reading,
        spectrum: run
            .spectrum
            .unwrap_or_else(|| (0.0, initial_spectrum.clone())),
        samples: run.samples,
        initial_spectrum,
        initial_dilatational,
        steps: run.done,
        max_cfl: run.max_cfl,
        wall,
        failure,
    })
}

/// The spectrum of sqrt(rho) u of `states` (the whole cloud's, in the
/// writing process) on `lattice`, in every process of `sim`'s run.
fn spectrum(
    sim: &impl Sampled,
    lattice: &Lattice,
    states: Option<&[State<3>]>,
) -> anyhow::Result<Spectrum> {
    let computed = states
        .map(|states| lattice.spectrum(&weighted_velocity(states)))
        .transpose();
    let values = computed.map(|s| {
        s.map(|s| [s.wavenumber, s.energy].concat())
            .unwrap_or_default()
    });
    let values = writer_values(sim, values)?;
    let (wavenumber, energy) = values.split_at(values.len() / 2);
    Ok(Spectrum {
        wavenumber: wavenumber.to_vec(),
        energy: energy.to_vec(),
    })
}

/// The `values` the writing process computed, in every process of `sim`'s
/// run; an error there fails every process.
fn writer_values(
    sim: &impl Sampled,
    values: Result<Vec<f64>, impl Into<anyhow::Error>>,
) -> anyhow::Result<Vec<f64>> {
    if sim.any(values.is_err()) {
        return Err(values.err().map_or_else(
            || anyhow::anyhow!("the analysis failed on rank 0"),
            Into::into,
        ));
    }
    Ok(sim.shared(values.ok().unwrap_or_default()))
}
