//! What walls runs: the channel's physics, the sizes, the fluxes and the
//! scheme, each overridable (`verify list`).

use super::super::common::{self, Scheme};
use crate::cases::params;
use crate::harness::{Context, ParamKind, ParamSpec, Size};
use sphmls::boundary::NoSlipGhosts;
use sphmls::physics::Viscosity;
use sphmls::time::VISCOUS_NUMBER;
use sphmls::{AreaForm, FaceGradient, IdealGas, RiemannSolver, SchemeOptions};

/// Channel height H.
pub const HEIGHT: f64 = 1.0;
/// Density.
pub const RHO: f64 = 1.0;
/// Reference speed U: the Couette wall speed, the Poiseuille centre-line speed.
pub const SPEED: f64 = 1.0;
/// Default Reynolds number U H / nu.
pub const RE: f64 = 10.0;
/// Default Mach number U/c **[choice]**: low enough that the compressible
/// start-up flows match the incompressible series they are compared with
/// (the viscous heating of the adiabatic walls perturbs them by far less
/// than the errors at the resolutions run; measurements in `NOTES.md`).
pub const MACH: f64 = 0.025;
/// Prandtl number.
pub const PRANDTL: f64 = 0.72;
/// Default smoothing length over spacing.
pub const SIGMA: f64 = 1.5;
/// Default CFL number.
pub const CFL: f64 = 0.4;
/// Default viscous time `T = nu t / H²` of the start-up comparison: well
/// before the steady state (the slowest mode is still exp(-pi² T) = 0.61 of
/// its start).
pub const T_VISC: f64 = 0.05;
/// Steps of the steady-Couette and slip-wall checks.
pub const HOLD_STEPS: usize = 100;
/// Particles across the channel of the steady-Couette and slip-wall checks,
/// unless `n` is set.
pub const HOLD_N: usize = 16;
/// Wall time of the small size with 2 threads, measured (`NOTES.md`): the
/// unit of the case's estimated seconds.
pub const SMALL_SECONDS_2_THREADS: f64 = 150.0;
/// The paper's Rusanov flux and the low-Mach correction (DESIGN.md 2.2a).
pub const FLUXES: [RiemannSolver; 2] = [RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach];

/// Particles across the channel of the start-up runs **[choice]**: from 32
/// up, where the errors are in their asymptotic range. At 8 across only the
/// two middle rows have supports (radius 3 dx) free of ghosts, and the
/// orders of coarser channels are pre-asymptotic (`NOTES.md`).
pub fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![32, 64],
        Size::Small => vec![32, 64, 128],
        Size::Paper => vec![32, 64, 128, 256],
    }
}

/// Columns of the periodic strip: the flow does not depend on x, and the
/// support 2h = 2 sigma dx must stay below half the period (8 at the
/// default sigma).
pub fn columns(sigma: f64) -> usize {
    8.max((4.0 * sigma).floor() as usize + 1)
}

/// What the case runs: resolutions, physics, scheme and fluxes, each
/// overridable (`verify list`).
#[derive(Clone, Debug)]
pub struct Plan {
    /// Particles across of the start-up runs.
    pub levels: Vec<usize>,
    /// Particles across of the exact-state checks.
    pub hold_n: usize,
    /// Reynolds number U H / nu.
    pub re: f64,
    /// Mach number U / c.
    pub mach: f64,
    /// End of the start-up runs in viscous time `nu t / H²`.
    pub t_visc: f64,
    /// CFL number of the acoustic time step (DESIGN.md 2.4).
    pub cfl: f64,
    /// Basis degree, sigma, reconstruction and the jump settings.
    pub scheme: Scheme,
    /// Area-vector form (DESIGN.md 2.2b).
    pub area: AreaForm,
    /// The fluxes of the start-up runs.
    pub riemann: Vec<RiemannSolver>,
    /// How the no-slip ghosts continue the velocity.
    pub ghosts: NoSlipGhosts,
    /// Face gradient of the viscous flux (eq. 17 or corrected).
    pub face_gradient: FaceGradient,
    /// Odd-even damping of the reconstruction.
    pub jump_damping: f64,
}

impl Plan {
    /// The plan of `ctx`: its overrides over the defaults.
    pub fn new(ctx: &Context) -> Self {
        let n = ctx.get(&params::N).map(|n| n as usize);
        Plan {
            levels: n.map_or_else(|| levels(ctx.size), |n| vec![n]),
            hold_n: n.unwrap_or(HOLD_N),
            re: ctx.get(&params::RE).unwrap_or(RE),
            mach: ctx.get(&params::MACH).unwrap_or(MACH),
            t_visc: ctx.get(&params::T_END).unwrap_or(T_VISC),
            cfl: ctx.get(&params::CFL).unwrap_or(CFL),
            scheme: Scheme::new(ctx, SIGMA),
            area: ctx.get(&params::AREA).unwrap_or(AreaForm::Symmetric),
            riemann: common::riemann_override(ctx).map_or(FLUXES.to_vec(), |r| vec![r]),
            ghosts: common::wall_ghosts_choice(ctx),
            face_gradient: ctx
                .get(&params::FACE_GRADIENT)
                .unwrap_or(FaceGradient::Corrected),
            jump_damping: ctx.get(&params::JUMP_DAMPING).unwrap_or(0.0),
        }
    }

    /// Kinematic viscosity `nu = U H / Re`.
    pub fn nu(&self) -> f64 {
        SPEED * HEIGHT / self.re
    }

    /// The spacings dx = H/n of the start-up levels.
    pub fn spacings(&self) -> Vec<f64> {
        self.levels.iter().map(|&n| HEIGHT / n as f64).collect()
    }

    /// The settings in a run's checkpoint label.
    pub fn describe(&self) -> String {
        format!(
            "re={} mach={} t_visc={} cfl={} {} area={} face_gradient={} jump_damping={} wall_ghosts={}",
            self.re,
            self.mach,
            self.t_visc,
            self.cfl,
            self.scheme.describe(),
            self.area.name(),
            self.face_gradient.name(),
            self.jump_damping,
            self.ghosts.name()
        )
    }

    /// Particle steps of the whole case: start-up runs to `t_visc` with the
    /// acoustic or viscous step, whichever is smaller (DESIGN.md 2.4), and
    /// the exact-state checks, on the fluid and two ghost layers of 4h.
    pub fn work(&self) -> f64 {
        let gas = IdealGas::default();
        let cols = columns(self.scheme.sigma) as f64;
        let particles = |n: usize| cols * (n as f64 + 8.0 * self.scheme.sigma);
        let start_up: f64 = self
            .levels
            .iter()
            .map(|&n| {
                let dx = HEIGHT / n as f64;
                let acoustic = self.cfl * dx / (SPEED + SPEED / self.mach);
                let diffusivity = self.nu() * (gas.gamma / PRANDTL).max(1.0);
                let dt = acoustic.min(VISCOUS_NUMBER * dx * dx / diffusivity);
                particles(n) * self.t_visc * HEIGHT * HEIGHT / self.nu() / dt
            })
            .sum();
        2.0 * self.riemann.len() as f64 * start_up
            + 3.0 * HOLD_STEPS as f64 * particles(self.hold_n)
    }

    /// The scheme of a channel run with `riemann`, viscous or not.
    pub fn options(&self, riemann: RiemannSolver, viscous: bool) -> anyhow::Result<SchemeOptions> {
        let viscosity = if viscous {
            Some(Viscosity::constant(RHO * self.nu(), PRANDTL)?)
        } else {
            None
        };
        Ok(SchemeOptions {
            riemann,
            face_gradient: self.face_gradient,
            jump_damping: self.jump_damping,
            viscosity,
            ..self.scheme.options(self.area)
        })
    }
}

/// The case's parameters, before the time loop's.
pub fn parameters() -> Vec<ParamSpec> {
    vec![
        common::resolution(
            HOLD_N as i64,
            1024,
            "run only this resolution, particles across the channel (also of the exact-state checks)",
        ),
        common::sigma(SIGMA),
        common::degree(),
        common::reconstruction(),
        common::area("area-vector form (DESIGN.md 2.2b)", None),
        common::reynolds(RE, "Reynolds number U H / nu"),
        common::mach(MACH, "Mach number U / c (sets the pressure)"),
        ParamSpec {
            name: params::T_END.name(),
            help: "end of the start-up runs in viscous time nu t / H² (t = 0.5 at Re = 10)",
            kind: ParamKind::Float {
                default: T_VISC,
                min: 1e-6,
                max: 100.0,
            },
            unset: None,
        },
        common::cfl(CFL),
        common::riemann(),
        common::wall_ghosts(),
        common::face_gradient(FaceGradient::Corrected),
        common::jump_damping(0.0),
    ]
}
