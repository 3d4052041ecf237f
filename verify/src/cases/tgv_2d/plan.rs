//! What tgv-2d runs: the physics, the sizes, and the readings of the paper's
//! scheme it compares (issue 22: the degree, and the fix each degree needs).

use super::super::common;
use super::super::readings;
pub use super::super::readings::{Fix, Reading, JUMP_DAMPING};
use crate::cases::params;
use crate::harness::{Context, ParamKind, ParamSpec, Size};
use sphmls::physics::Viscosity;
use sphmls::{AreaForm, JumpResidual, Reconstruction, SchemeOptions};

pub const RE: f64 = 100.0;
pub const MACH: f64 = 0.1;
pub const U0: f64 = 1.0;
pub const RHO0: f64 = 1.0;
pub const PRANDTL: f64 = 0.72;
/// Smoothing length over spacing; the paper shows 1.5 and 2 (Fig. 9) and
/// names neither here. The cubic basis's ten terms on the moving cloud take
/// [`SIGMA_CUBIC_LAGRANGIAN`]: at 1.5 the stretched cloud leaves particles
/// with too few neighbours and gains energy (`NOTES.md`).
pub const SIGMA: f64 = 1.5;
pub const SIGMA_CUBIC_LAGRANGIAN: f64 = 2.0;
pub const CFL: f64 = 0.4;
/// Particle-shifting coefficient C of DESIGN.md 2.3 (its measurements:
/// `NOTES.md` beside this file).
pub const SHIFT: f64 = 0.2;
/// Interval of the sampled time series.
pub const SAMPLE: f64 = 0.02;
/// The kinetic-energy error the paper's "perfect match" is read as (%).
pub const MATCH_PERCENT: f64 = 0.5;
/// The reading the case calls default: the one that reproduces the paper's
/// decay with the fewest fixes (the report's readings table shows why).
pub const DEFAULT: Reading = Reading::new(3, Fix::JumpDamping);

/// The readings a size compares, the default last.
pub fn size_readings(size: Size) -> Vec<Reading> {
    let r = Reading::new;
    match size {
        Size::Quick => vec![r(2, Fix::None), r(2, Fix::LowMach), DEFAULT],
        Size::Small => vec![
            r(2, Fix::None),
            r(2, Fix::LowMach),
            r(3, Fix::None),
            DEFAULT,
        ],
        Size::Paper => vec![
            r(2, Fix::None),
            r(2, Fix::LowMach),
            r(3, Fix::None),
            r(3, Fix::LowMach),
            r(3, Fix::LowMachJumpDamping),
            DEFAULT,
        ],
    }
}

/// Resolutions and end time of a size. The paper runs 2 500 particles (50²)
/// to t = 2; t = 1 carries the small size's checks.
pub fn size_plan(size: Size) -> (Vec<usize>, f64) {
    match size {
        Size::Quick => (vec![20], 0.2),
        Size::Small => (vec![25, 50], 1.0),
        Size::Paper => (vec![25, 50], 2.0),
    }
}

/// What the case runs: the size's resolutions and end time, the physical and
/// scheme settings, and which variants, each overridable.
pub struct Plan {
    pub levels: Vec<usize>,
    pub t_end: f64,
    pub re: f64,
    pub mach: f64,
    pub cfl: f64,
    pub shift: f64,
    /// `--set sigma`, for every reading; unset: [`default_sigma`].
    pub sigma: Option<f64>,
    pub area: AreaForm,
    pub reconstruction: Reconstruction,
    pub jump_damping: f64,
    pub jump_residual: JumpResidual,
    pub readings: Vec<Reading>,
    pub lagrangian: Option<bool>,
}

impl Plan {
    pub fn new(ctx: &Context) -> Self {
        let (levels, t_end) = size_plan(ctx.size);
        let readings = readings::select(ctx, size_readings(ctx.size));
        Plan {
            levels: ctx.get(&params::N).map_or(levels, |n| vec![n as usize]),
            t_end: ctx.get(&params::T_END).unwrap_or(t_end),
            re: ctx.get(&params::RE).unwrap_or(RE),
            mach: ctx.get(&params::MACH).unwrap_or(MACH),
            cfl: ctx.get(&params::CFL).unwrap_or(CFL),
            shift: ctx.get(&params::SHIFT).unwrap_or(SHIFT),
            sigma: ctx.get(&params::SIGMA),
            area: ctx.get(&params::AREA).unwrap_or(AreaForm::Symmetric),
            reconstruction: ctx
                .get(&params::RECONSTRUCTION)
                .unwrap_or(Reconstruction::Conservative),
            jump_damping: ctx.get(&params::JUMP_DAMPING).unwrap_or(JUMP_DAMPING),
            jump_residual: ctx
                .get(&params::JUMP_RESIDUAL)
                .unwrap_or(JumpResidual::Hermite),
            readings,
            lagrangian: ctx.get(&params::ALE).map(|a| a == "lagrangian-shifting"),
        }
    }

    /// Whether the physics and scheme are the defaults the gates were set for.
    pub fn is_default(&self) -> bool {
        self.re == RE
            && self.mach == MACH
            && self.cfl == CFL
            && self.shift == SHIFT
            && self.sigma.is_none()
            && self.area == AreaForm::Symmetric
            && self.reconstruction == Reconstruction::Conservative
            && self.jump_damping == JUMP_DAMPING
            && self.jump_residual == JumpResidual::Hermite
    }

    /// The runs: every transport the plan keeps, with every reading.
    pub fn variants(&self) -> Vec<Variant> {
        [false, true]
            .into_iter()
            .filter(|l| self.lagrangian.is_none_or(|k| k == *l))
            .flat_map(|lagrangian| {
                self.readings.iter().map(move |&reading| Variant {
                    lagrangian,
                    reading,
                })
            })
            .collect()
    }

    /// The scheme settings of a run, for the sigma check and the labels.
    pub fn scheme(&self, v: &Variant) -> common::Scheme {
        let reading = v.reading;
        common::Scheme {
            sigma: self.sigma.unwrap_or(default_sigma(v)),
            degree: reading.degree,
            reconstruction: self.reconstruction,
            jump_damping: reading.jump_damping(self.jump_damping),
            jump_residual: self.jump_residual,
        }
    }
}

/// The smoothing length over spacing of a run, unless `--set sigma` gives one.
pub fn default_sigma(v: &Variant) -> f64 {
    if v.reading.degree >= 3 && v.lagrangian {
        SIGMA_CUBIC_LAGRANGIAN
    } else {
        SIGMA
    }
}

/// One run of the case: a transport and a reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    pub lagrangian: bool,
    pub reading: Reading,
}

impl Variant {
    pub fn transport(&self) -> &'static str {
        if self.lagrangian {
            "Lagrangian+shifting"
        } else {
            "Eulerian"
        }
    }

    /// `Eulerian, paper (k = 3) + ...`: the transport and the solver's name of the reading.
    pub fn label(&self, plan: &Plan) -> anyhow::Result<String> {
        Ok(format!(
            "{}, {}",
            self.transport(),
            self.reading_name(plan)?
        ))
    }

    /// `paper (k = 3) + ...`, as the solver names the reading.
    pub fn reading_name(&self, plan: &Plan) -> anyhow::Result<String> {
        Ok(self.options(plan)?.reading().to_string())
    }

    /// The scheme of this variant: the reading's, with the viscosity of Re.
    pub fn options(&self, plan: &Plan) -> anyhow::Result<SchemeOptions> {
        Ok(SchemeOptions {
            riemann: self.reading.riemann(),
            viscosity: Some(Viscosity::constant(RHO0 * U0 / plan.re, PRANDTL)?),
            ..plan.scheme(self).options(plan.area)
        })
    }

    /// The file stem of the run: transport, degree, fix.
    pub fn stem(&self) -> String {
        let transport = if self.lagrangian {
            "lagrangian"
        } else {
            "eulerian"
        };
        format!("{transport}-{}", self.reading.stem())
    }
}

/// The case's parameters, as `verify list` shows them.
pub fn parameters() -> Vec<ParamSpec> {
    vec![
        common::resolution(50, 1024, "run only this resolution, particles per axis"),
        ParamSpec {
            unset: Some("1.5, and 2 for the Lagrangian runs with k = 3"),
            ..common::sigma(SIGMA)
        },
        readings::degree_param(DEFAULT),
        readings::reading_param(DEFAULT),
        common::reconstruction(),
        readings::jump_damping_param(),
        readings::jump_residual_param(),
        common::area("area-vector form of every run (DESIGN.md 2.2b)", None),
        common::reynolds(RE, "Reynolds number rho0 U L / mu"),
        common::mach(MACH, "Mach number U / c0 (sets the background pressure p0)"),
        ParamSpec {
            name: params::ALE.name(),
            help: "run only the Eulerian or the Lagrangian+shifting variants",
            kind: ParamKind::Choice {
                default: "eulerian",
                options: &["eulerian", "lagrangian-shifting"],
            },
            unset: Some("both"),
        },
        ParamSpec {
            name: params::SHIFT.name(),
            help: "particle-shifting coefficient C of the Lagrangian variants (DESIGN.md 2.3)",
            kind: ParamKind::Float {
                default: SHIFT,
                min: 0.0,
                max: 1.0,
            },
            unset: None,
        },
        common::cfl(CFL),
        common::t_end(
            1.0,
            Some("the end time of the size (quick 0.2, small 1, paper 2)"),
        ),
    ]
}
