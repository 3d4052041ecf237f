//! What tgv-3d runs: the two flows of eqs. (32) and (33), the sizes, and the
//! readings of the paper's scheme it compares (issue 22).

use super::super::common;
use super::super::readings::{self, Fix, Reading, SchemeChoices};
use crate::cases::params;
use crate::harness::{Context, ParamSpec, Size};
use sphmls::physics::Viscosity;
use sphmls::{AreaForm, IdealGas, Primitive, SchemeOptions};

pub const SIGMA: f64 = 1.5;
/// CFL number of the convective time step (the paper does not give one).
pub const CFL: f64 = 0.8;
pub const T_END: f64 = 10.0;
/// Reynolds number, Mach number and Prandtl number of eq. (33).
pub const RE: f64 = 1600.0;
pub const M0: f64 = 0.1;
pub const PRANDTL: f64 = 0.71;
/// Mean pressure and gamma of the inviscid case, eq. (32).
pub const P0_INVISCID: f64 = 100.0;
const GAMMA_INVISCID: f64 = 5.0 / 3.0;
/// The sound speed of the inviscid vortex over its velocity scale U = 1.
pub fn inviscid_sound_speed() -> f64 {
    (GAMMA_INVISCID * P0_INVISCID).sqrt()
}
/// Cost of a k = 3 run over a k = 2 one (16³: 1.2 inviscid, 1.5 at Re = 1600).
const CUBIC_COST: f64 = 1.5;

/// The reading the case calls default: the cubic basis with the low-Mach
/// flux keeps the most of the inviscid vortex's energy at 16³, but at 32³
/// it grows a mode once the energy has decayed (NOTES.md); jump damping on
/// top keeps the decay monotonic at both resolutions (the report's readings
/// table shows each reading's numbers).
pub const DEFAULT: Reading = Reading::new(3, Fix::LowMachJumpDamping);

/// The readings a size compares, the default last. The small size carries
/// the ablation of the cubic basis (one fix at a time); the paper size runs
/// the readings that tell k = 2 from k = 3 and the paper from its fix.
pub fn size_readings(size: Size) -> Vec<Reading> {
    readings::ablation(size, DEFAULT)
}

/// Resolutions, end time and sample interval of a size.
pub fn size_plan(size: Size) -> (Vec<usize>, f64, f64) {
    match size {
        // A few steps (about nine at 16³) for the CI gates.
        Size::Quick => (vec![16], 0.1, 0.025),
        Size::Small => (vec![16], T_END, 0.1),
        // 64³ is opt-in: `--set n=64`.
        Size::Paper => (vec![16, 32], T_END, 0.1),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Inviscid,
    Re1600,
}

impl Flow {
    pub const ALL: [Flow; 2] = [Flow::Inviscid, Flow::Re1600];

    pub fn label(self) -> &'static str {
        match self {
            Flow::Inviscid => "inviscid",
            Flow::Re1600 => "Re = 1600",
        }
    }
    pub fn stem(self) -> &'static str {
        match self {
            Flow::Inviscid => "inviscid",
            Flow::Re1600 => "re1600",
        }
    }
    pub fn gas(self) -> IdealGas {
        match self {
            Flow::Inviscid => IdealGas {
                gamma: GAMMA_INVISCID,
                gas_constant: 1.0,
            },
            // T = 1 with p = rho R T and rho = gamma M0² p: R = 1 / (gamma M0²).
            Flow::Re1600 => IdealGas {
                gamma: 1.4,
                gas_constant: 1.0 / (1.4 * M0 * M0),
            },
        }
    }

    /// Eqs. (32) and (33).
    pub fn initial(self, x: &[f64; 3]) -> Primitive<3> {
        let (sx, cx) = x[0].sin_cos();
        let (sy, cy) = x[1].sin_cos();
        let cz = x[2].cos();
        let wave =
            (((2.0 * x[0]).cos() + (2.0 * x[1]).cos()) * (2.0 + (2.0 * x[2]).cos()) - 2.0) / 16.0;
        let u = [sx * cy * cz, -cx * sy * cz, 0.0];
        match self {
            Flow::Inviscid => Primitive {
                rho: 1.0,
                u,
                p: P0_INVISCID + wave,
            },
            Flow::Re1600 => {
                let gamma = self.gas().gamma;
                let p = 1.0 / (gamma * M0 * M0) + wave;
                Primitive {
                    rho: gamma * M0 * M0 * p,
                    u,
                    p,
                }
            }
        }
    }
}

/// What the case runs, each setting overridable.
pub struct Plan {
    pub levels: Vec<usize>,
    pub t_end: f64,
    /// Interval of the sampled time series.
    pub sample: f64,
    pub cfl: f64,
    /// Sigma, the reconstruction and the jump damping of every reading.
    pub choices: SchemeChoices,
    pub readings: Vec<Reading>,
}

impl Plan {
    pub fn new(ctx: &Context) -> Self {
        let (levels, t_end, sample) = size_plan(ctx.size);
        let t = ctx.get(&params::T_END);
        Plan {
            levels: ctx.get(&params::N).map_or(levels, |n| vec![n as usize]),
            t_end: t.unwrap_or(t_end),
            sample: t.map_or(sample, |t| sample.min(t / 4.0)),
            cfl: ctx.get(&params::CFL).unwrap_or(CFL),
            choices: SchemeChoices::new(ctx, SIGMA),
            readings: readings::select(ctx, size_readings(ctx.size)),
        }
    }

    /// Whether the scheme settings are the defaults the gates were set for.
    pub fn is_default(&self) -> bool {
        self.cfl == CFL && self.choices.is_default(SIGMA)
    }

    /// The runs: both flows with every reading.
    pub fn variants(&self) -> Vec<Variant> {
        Flow::ALL
            .into_iter()
            .flat_map(|flow| {
                self.readings
                    .iter()
                    .map(move |&reading| Variant { flow, reading })
            })
            .collect()
    }

    /// The scheme settings of a reading, for the sigma check and the labels.
    pub fn scheme(&self, reading: Reading) -> common::Scheme {
        self.choices.scheme(reading)
    }

    /// Particle steps of the plan: n³ particles, t_end / dt steps with
    /// dt ~ CFL dx / (|u| + c) on dx = 2 pi / n, for both flows and every
    /// reading, the cubic basis's weighed by its cost.
    pub fn work(&self) -> f64 {
        let per_run: f64 = self
            .levels
            .iter()
            .map(|&n| (n as f64).powi(4) * self.t_end / self.cfl)
            .sum();
        let readings: f64 = self
            .readings
            .iter()
            .map(|r| if r.degree >= 3 { CUBIC_COST } else { 1.0 })
            .sum();
        2.0 * readings * per_run
    }
}

/// One run: a flow and a reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    pub flow: Flow,
    pub reading: Reading,
}

impl Variant {
    /// The scheme of this run: the reading's, with the flow's gas and viscosity.
    pub fn options(&self, plan: &Plan) -> anyhow::Result<SchemeOptions> {
        let viscosity = match self.flow {
            Flow::Inviscid => None,
            // mu = rho0 U0 L / Re with rho0 = U0 = L = 1.
            Flow::Re1600 => Some(Viscosity::constant(1.0 / RE, PRANDTL)?),
        };
        Ok(SchemeOptions {
            riemann: self.reading.riemann(),
            viscosity,
            gas: self.flow.gas(),
            ..plan.scheme(self.reading).options(AreaForm::Symmetric)
        })
    }

    /// `inviscid-k3-low-mach`.
    pub fn stem(&self) -> String {
        format!("{}-{}", self.flow.stem(), self.reading.stem())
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
        common::t_end(
            T_END,
            Some("the size's end time (quick 0.1, small and paper 10)"),
        ),
        common::sigma(SIGMA),
        readings::degree_param(DEFAULT),
        readings::reading_param(DEFAULT),
        common::reconstruction(),
        readings::jump_damping_param(),
        readings::jump_residual_param(),
        common::cfl(CFL),
    ]
}
