//! What hit runs: the sizes, the time step and samples, and the readings of
//! the paper's scheme it compares (issue 22).

use super::super::common;
use super::super::readings::{self, Fix, Reading, SchemeChoices};
use super::setup::{gas, mu0, MU_EXPONENT, PRANDTL};
use crate::cases::params;
use crate::harness::{Context, ParamKind, ParamSpec, Size};
use sphmls::physics::{Viscosity, ViscosityLaw};
use sphmls::{AreaForm, SchemeOptions};

pub const SIGMA: f64 = 1.5;
/// Time steps per eddy turnover at 32³ (the paper's dt = 0.05 with tau = 12.5).
pub const STEPS_PER_TAU_32: usize = 250;
/// Where the paper shows the spectrum (Fig. 20 b).
pub const SPECTRUM_TIME: f64 = 0.3;
/// Samples of the time series per eddy turnover.
pub const SAMPLES_PER_TAU: usize = 25;
pub const SEED: u64 = 2022;
/// Cost of a k = 3 run over a k = 2 one.
const CUBIC_COST: f64 = 1.5;

/// The reading the case calls default: tgv-3d's (the paper's Fig. 19 curve
/// is not public, so no run here can pick one; the readings table shows
/// what each does to the decay and the spectrum).
pub const DEFAULT: Reading = Reading::new(3, Fix::LowMachJumpDamping);

/// The readings a size compares, the default last; the small size carries
/// the ablation of the cubic basis (one fix at a time).
pub fn size_readings(size: Size) -> Vec<Reading> {
    readings::ablation(size, DEFAULT)
}

/// Resolutions, end time in eddy turnovers and, at the quick size, a number
/// of steps instead.
pub fn size_plan(size: Size) -> (Vec<usize>, f64, Option<usize>) {
    match size {
        Size::Quick => (vec![16], 0.0, Some(4)),
        Size::Small => (vec![16], 1.0, None),
        // 64³ is opt-in: `--set n=64`.
        Size::Paper => (vec![16, 32], 4.0, None),
    }
}

pub struct Plan {
    pub levels: Vec<usize>,
    /// End time in eddy turnovers, or a number of steps at the quick size.
    pub t_end_tau: f64,
    pub quick_steps: Option<usize>,
    pub seed: u64,
    /// Sigma, the reconstruction and the jump damping of every reading.
    pub choices: SchemeChoices,
    pub readings: Vec<Reading>,
}

impl Plan {
    pub fn new(ctx: &Context) -> Self {
        let (levels, t_end_tau, quick_steps) = size_plan(ctx.size);
        let t = ctx.get(&params::T_END);
        Plan {
            levels: ctx.get(&params::N).map_or(levels, |n| vec![n as usize]),
            t_end_tau: t.unwrap_or(t_end_tau),
            quick_steps: if t.is_some() { None } else { quick_steps },
            seed: ctx.get(&params::SEED).map_or(SEED, |s| s as u64),
            choices: SchemeChoices::new(ctx, SIGMA),
            readings: readings::select(ctx, size_readings(ctx.size)),
        }
    }

    /// The runs: every reading at every resolution.
    pub fn variants(&self) -> Vec<Variant> {
        self.readings
            .iter()
            .flat_map(|&reading| self.levels.iter().map(move |&n| Variant { n, reading }))
            .collect()
    }

    /// The scheme settings of a reading, for the sigma check and the labels.
    pub fn scheme(&self, reading: Reading) -> common::Scheme {
        self.choices.scheme(reading)
    }

    /// Steps of a run at n³.
    pub fn total_steps(&self, n: usize) -> usize {
        self.quick_steps
            .unwrap_or((self.t_end_tau * steps_per_tau(n) as f64).round() as usize)
    }

    /// Particle steps of the plan, the cubic basis's weighed by its cost.
    pub fn work(&self) -> f64 {
        self.variants()
            .iter()
            .map(|v| {
                let cost = if v.reading.degree >= 3 {
                    CUBIC_COST
                } else {
                    1.0
                };
                cost * (v.n as f64).powi(3) * self.total_steps(v.n) as f64
            })
            .sum()
    }
}

/// Steps per eddy turnover at n³: 250 at 32³, the CFL number kept (the paper).
pub fn steps_per_tau(n: usize) -> usize {
    (STEPS_PER_TAU_32 * n).div_ceil(32)
}

/// One run: a resolution and a reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variant {
    pub n: usize,
    pub reading: Reading,
}

impl Variant {
    /// The scheme of this run: the reading's, with the gas and the
    /// power-law viscosity of Re_lambda0.
    pub fn options(&self, plan: &Plan) -> anyhow::Result<SchemeOptions> {
        let viscosity = Viscosity::new(
            mu0(),
            ViscosityLaw::PowerLaw {
                reference_temperature: 1.0,
                exponent: MU_EXPONENT,
            },
            PRANDTL,
        )?;
        Ok(SchemeOptions {
            riemann: self.reading.riemann(),
            viscosity: Some(viscosity),
            gas: gas(),
            ..plan.scheme(self.reading).options(AreaForm::Symmetric)
        })
    }

    /// `k3-low-mach-16`.
    pub fn stem(&self) -> String {
        format!("{}-{}", self.reading.stem(), self.n)
    }
}

/// The case's parameters, as `verify list` shows them.
pub fn parameters() -> Vec<ParamSpec> {
    vec![
        common::resolution(
            16,
            128,
            "run only this resolution, particles per axis (64 is the opt-in paper level)",
        ),
        ParamSpec {
            name: params::T_END.name(),
            help: "end time in eddy turnovers t/tau",
            kind: ParamKind::Float {
                default: 1.0,
                min: 1e-3,
                max: 10.0,
            },
            unset: Some("the size's end time (quick: a few steps, small 1, paper 4)"),
        },
        ParamSpec {
            name: params::SEED.name(),
            help: "seed of the random initial fields (ChaCha8)",
            kind: ParamKind::Int {
                default: SEED as i64,
                min: 0,
                max: i64::MAX,
            },
            unset: None,
        },
        common::sigma(SIGMA),
        readings::degree_param(DEFAULT),
        readings::reading_param(DEFAULT),
        common::reconstruction(),
        readings::jump_damping_param(),
        readings::jump_residual_param(),
    ]
}
