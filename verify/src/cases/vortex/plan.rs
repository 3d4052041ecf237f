//! What vortex runs: the vortex's constants, the sizes, the configurations
//! (stationary or convected, Eulerian or Lagrangian, the area form, lattice
//! or jittered cloud) and the settings a context overrides.

use super::super::common::{self, Scheme};
use crate::cases::params;
use crate::harness::{Context, ParamKind, ParamSpec, Size};
use sphmls::AreaForm;

/// Side of the periodic square domain.
pub const L: f64 = 10.0;
/// Vortex strength K of Section 4.2.
pub const K: f64 = 5.0;
/// Decay coefficient alpha of Section 4.2.
pub const ALPHA: f64 = 1.0;
/// Default end time; the gates on absolute errors hold for it.
pub const T_END: f64 = 5.0;
/// Default CFL number; the gates on absolute errors hold for it.
pub const CFL: f64 = 0.4;
/// Default smoothing length over spacing.
pub const SIGMA: f64 = 1.5;
/// Amplitude of the jittered cloud's perturbation, in spacings per axis.
pub const JITTER: f64 = 0.25;
/// Seed of the jittered cloud (plus N).
pub const SEED: u64 = 4242;

/// Particles per axis of each resolution of a size.
pub fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![16, 32],
        Size::Small => vec![16, 32, 64],
        Size::Paper => vec![16, 32, 64, 128],
    }
}

/// Particle spacing of `n` particles per axis.
pub fn spacing(n: usize) -> f64 {
    L / n as f64
}

/// Settings of every run: the overrides or the defaults. `lagrangian` and
/// `area` restrict the configurations run (`None`: all of them).
#[derive(Clone, Debug)]
pub struct Plan {
    /// Particles per axis of the resolutions run (`n` or the size's).
    pub levels: Vec<usize>,
    /// End time.
    pub t_end: f64,
    /// CFL number of the time step (DESIGN.md 2.4).
    pub cfl: f64,
    /// Basis degree, sigma, reconstruction and the jump settings.
    pub scheme: Scheme,
    /// `Some(true)`: Lagrangian configurations only; `Some(false)`: Eulerian.
    pub lagrangian: Option<bool>,
    /// `Some(form)`: configurations of this area-vector form only.
    pub area: Option<AreaForm>,
}

impl Plan {
    /// The plan of `ctx`: its overrides over the defaults.
    pub fn new(ctx: &Context) -> Self {
        Plan {
            levels: ctx
                .get(&params::N)
                .map_or_else(|| levels(ctx.size), |n| vec![n as usize]),
            t_end: ctx.get(&params::T_END).unwrap_or(T_END),
            cfl: ctx.get(&params::CFL).unwrap_or(CFL),
            scheme: Scheme::new(ctx, SIGMA),
            lagrangian: ctx.get(&params::ALE).map(|a| a == "lagrangian"),
            area: ctx.get(&params::AREA),
        }
    }

    /// Whether the runs use the default end time, CFL number and scheme, for
    /// which the reference errors of the gates were measured.
    pub fn is_default(&self) -> bool {
        self.t_end == T_END && self.cfl == CFL && self.scheme.is_default(SIGMA)
    }

    /// Whether configuration `cfg` is among those to run.
    fn runs(&self, cfg: &Config) -> bool {
        self.lagrangian.is_none_or(|l| l == cfg.lagrangian)
            && self.area.is_none_or(|a| a == cfg.area)
    }

    /// The configurations to run, in the report's order: stationary then
    /// convected, Eulerian then Lagrangian, symmetric then strong area on the
    /// lattice; then the jittered Eulerian stationary vortex.
    pub fn configs(&self) -> Vec<Config> {
        let mut configs: Vec<Config> = Vec::new();
        for convected in [false, true] {
            for lagrangian in [false, true] {
                for area in [AreaForm::Symmetric, AreaForm::Strong] {
                    configs.push(Config {
                        convected,
                        lagrangian,
                        area,
                        jittered: false,
                    });
                }
            }
        }
        for area in [AreaForm::Symmetric, AreaForm::Strong] {
            configs.push(Config {
                convected: false,
                lagrangian: false,
                area,
                jittered: true,
            });
        }
        configs.retain(|cfg| self.runs(cfg));
        configs
    }
}

/// One configuration of the vortex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Free stream (2, 0) rather than at rest.
    pub convected: bool,
    /// w = u rather than w = 0.
    pub lagrangian: bool,
    /// Area-vector form (DESIGN.md 2.2b).
    pub area: AreaForm,
    /// Jittered cloud rather than the lattice.
    pub jittered: bool,
}

impl Config {
    /// The lattice configuration with these settings.
    pub fn lattice(convected: bool, lagrangian: bool, area: AreaForm) -> Self {
        Config {
            convected,
            lagrangian,
            area,
            jittered: false,
        }
    }

    /// The Eulerian symmetric-area lattice configuration, the paper's.
    pub fn eulerian(convected: bool) -> Self {
        Config::lattice(convected, false, AreaForm::Symmetric)
    }

    /// The label in tables, figures and checkpoint names.
    pub fn label(&self) -> String {
        format!(
            "{} {} {}{}",
            if self.convected {
                "convected"
            } else {
                "stationary"
            },
            if self.lagrangian {
                "Lagrangian"
            } else {
                "Eulerian"
            },
            self.area.name(),
            if self.jittered { " jittered" } else { "" }
        )
    }

    /// The label as a file-name stem.
    pub fn file_stem(&self) -> String {
        self.label().to_lowercase().replace(' ', "-")
    }

    /// The free-stream velocity.
    pub fn u_inf(&self) -> [f64; 2] {
        if self.convected {
            [2.0, 0.0]
        } else {
            [0.0, 0.0]
        }
    }
}

/// The case's parameters, before the time loop's.
pub fn parameters() -> Vec<ParamSpec> {
    vec![
        ParamSpec {
            name: params::N.name(),
            help: "run only this resolution, particles per axis",
            kind: ParamKind::Int {
                default: 32,
                min: 8,
                max: 1024,
            },
            unset: Some("every resolution of the size"),
        },
        common::sigma(SIGMA),
        common::degree(),
        common::reconstruction(),
        common::jump_damping(0.0),
        common::jump_residual(),
        ParamSpec {
            name: params::ALE.name(),
            help: "run only the Eulerian (w = 0) or the Lagrangian (w = u) configurations",
            kind: ParamKind::Choice {
                default: "eulerian",
                options: &["eulerian", "lagrangian"],
            },
            unset: Some("both"),
        },
        common::area(
            "run only this area-vector form (DESIGN.md 2.2b)",
            Some("both"),
        ),
        common::cfl(CFL),
        common::t_end(T_END, None),
    ]
}
