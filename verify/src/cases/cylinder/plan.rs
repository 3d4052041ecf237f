//! What a cylinder run does: the physics (Section 4.4), the sizes, the
//! parameters, the [`Plan`] of a run from the [`Context`] and its work.

use super::readings::{ablation, Fix, Fixes, Reading};
use super::Cylinder;
use crate::cases::common::{self, Scheme};
use crate::cases::{params, readings};
use crate::harness::{Context, ParamKind, ParamSpec, Size};
use sphmls::boundary::NoSlipGhosts;
use sphmls::forces::WallFit;
use sphmls::time::VISCOUS_NUMBER;
use sphmls::{AreaForm, FaceGradient, IdealGas, JumpResidual, PolarCloud, RiemannSolver};

/// Body radius (Section 4.4): D = 1.
pub const RADIUS: f64 = 0.5;
/// Free-stream density.
pub const RHO: f64 = 1.0;
/// Free-stream speed U.
pub const SPEED: f64 = 1.0;
/// Prandtl number.
pub const PRANDTL: f64 = 0.72;
/// Smoothing length over particle spacing of the k <= 2 readings unless
/// `--set sigma=`.
pub const SIGMA: f64 = 1.5;
/// Smoothing length of the k = 3 readings **[choice]**: the far-field
/// ghosts' fits of the polar cloud need sigma >= 1.65 for the ten terms of
/// the cubic basis (the case's check of sigma says so at 1.5); 1.7 leaves a
/// margin.
pub const CUBIC_SIGMA: f64 = 1.7;
/// Courant number (section 2.4) of the local steps of the steady case.
pub const STEADY_CFL: f64 = 0.4;
/// Courant number of the shedding runs' global step **[choice; the paper
/// gives none]**: the acoustic step at Mach 0.1 is ten times the convective
/// one, so it sets the cost. The impulsive start is stable up to 1.2 and the
/// shedding statistics do not move between 0.4 and 0.8 (`NOTES.md`); 0.8
/// leaves a margin below 1.2 and halves the paper run of 0.4.
pub const UNSTEADY_CFL: f64 = 0.8;
/// The convective time unit D / U.
pub const UNIT: f64 = 2.0 * RADIUS / SPEED;
/// Fluid-particle steps per second with 2 threads, the unit of
/// [`Cylinder::estimated_seconds`] of all three cases (their global and local steps cost about the same):
/// measured on the paper-size cylinder-40 run (`NOTES.md`).
pub const PARTICLE_STEPS_PER_SECOND_2_THREADS: f64 = 2.5e5;
/// Local steps a steady paper-size run takes to the residual
/// [`STEADY_TOLERANCE`]: the mean of that run's two fluxes.
pub const STEADY_STEPS_PAPER: f64 = 14012.0;
/// Outer radius of the small and paper clouds **[choice]**: 20 D. The paper
/// gives 120 points around and 10800 in all, i.e. 90 rings, and no outer
/// radius; with the count fixed, the radius sets the radial spacing. Square
/// cells would reach `R e^(3 pi / 2)` = 55.7 D; at 20 D the cells near the
/// wall are 0.78 times as deep as wide, which resolves the boundary layer
/// better, and the far field is still far (`NOTES.md`).
pub const PAPER_OUTER_RADIUS: f64 = 20.0;
/// The odd-even damping of the reconstruction of the k <= 2 readings that
/// damp (`SchemeOptions::jump_damping`, midpoint residual): without it the
/// polar cloud, a lattice near the body, lets the Riemann solver feed the
/// odd-even mode.
pub const JUMP_DAMPING: f64 = 0.5;
/// The damping of the k = 3 readings that damp, with the Hermite residual
/// (zero on cubic fields, so the damping keeps the cubic fits' accuracy):
/// the tgv cases' smallest alpha that removes the cubic basis's odd-even
/// mode; on the small cylinder-40 cloud it keeps the paper's k = 3 scheme
/// stable as the midpoint residual at 0.5 does (`NOTES.md`).
pub const CUBIC_JUMP_DAMPING: f64 = readings::JUMP_DAMPING;
/// Relative density residual at which the steady runs stop early.
pub const STEADY_TOLERANCE: f64 = 1e-6;

/// Rings of the small and paper clouds for `n_theta` points around: the
/// paper's ratio, 90 rings for 120 around.
fn paper_rings(n_theta: usize) -> usize {
    3 * n_theta / 4
}

/// What a size runs unless overridden.
pub struct SizePlan {
    pub n_theta: usize,
    pub outer_radius: f64,
    pub mach: f64,
    /// Steady: the most local time steps; unsteady: 0.
    pub steps: usize,
    /// Unsteady: end time in convective units D/U; steady: 0.
    pub t_end: f64,
}

/// The defaults of `size` for the steady case or the shedding ones.
pub fn size_plan(size: Size, steady: bool) -> SizePlan {
    let (n_theta, outer_radius, mach, steps, t_end) = match (size, steady) {
        (Size::Quick, true) => (40, 8.0, 0.2, 300, 0.0),
        (Size::Quick, false) => (40, 8.0, 0.3, 0, 2.0),
        (Size::Small, true) => (60, PAPER_OUTER_RADIUS, 0.2, 1500, 0.0),
        (Size::Small, false) => (60, PAPER_OUTER_RADIUS, 0.3, 0, 60.0),
        (Size::Paper, true) => (120, PAPER_OUTER_RADIUS, 0.1, 60000, 0.0),
        (Size::Paper, false) => (120, PAPER_OUTER_RADIUS, 0.1, 0, 100.0),
    };
    SizePlan {
        n_theta,
        outer_radius,
        mach,
        steps,
        t_end,
    }
}

/// Whether a size runs the low-Mach flux alone by default: the small
/// shedding runs. There the Rusanov flux damps the wake to a steady one, and
/// both fluxes would not fit the small size's 5 minutes (`NOTES.md`). The
/// paper size runs both (DESIGN.md 2.2a: the Rusanov number is the paper's
/// flux).
pub fn low_mach_only(size: Size, steady: bool) -> bool {
    size == Size::Small && !steady
}

/// The readings a case calls default, held to the paper's tables: k = 2
/// with the fixes, with the Rusanov flux and with the low-Mach one.
pub fn default_readings(size: Size, steady: bool) -> Vec<Reading> {
    let fixes = Reading::new(2, Fixes::FIXES);
    let low_mach = Reading::new(2, Fixes::FIXES.with(Fix::LowMach));
    if low_mach_only(size, steady) {
        vec![low_mach]
    } else {
        vec![fixes, low_mach]
    }
}

/// The readings a size runs beside the defaults, to show which reproduces
/// the paper: none at quick; at Re = 40 the paper's scheme at k = 2, the
/// ablation at k = 3 (the paper's scheme, then one fix at a time) and k = 3
/// with the fixes; in the shedding cases the paper's scheme at k = 3 and it
/// with jump damping, the one fix that keeps k = 3 stable at Re = 40
/// (`NOTES.md`), and at the paper size the paper's scheme at k = 2 too.
pub fn studied_readings(size: Size, steady: bool) -> Vec<Reading> {
    let paper = |k| Reading::new(k, Fixes::NONE);
    match (size, steady) {
        (Size::Quick, _) => Vec::new(),
        (_, true) => std::iter::once(paper(2))
            .chain(ablation(3))
            .chain([Reading::new(3, Fixes::FIXES)])
            .collect(),
        (Size::Small, false) => vec![
            paper(3),
            Reading::new(3, Fixes::NONE.with(Fix::JumpDamping)),
        ],
        (Size::Paper, false) => vec![
            paper(2),
            paper(3),
            Reading::new(3, Fixes::NONE.with(Fix::JumpDamping)),
        ],
    }
}

/// The fixes that `--set` turns on (true) or off (false) in every reading.
fn switched_fixes(ctx: &Context) -> [(Fix, Option<bool>); 5] {
    [
        (
            Fix::StrongArea,
            ctx.get(&params::AREA).map(|a| a == AreaForm::Strong),
        ),
        (
            Fix::CorrectedGradient,
            ctx.get(&params::FACE_GRADIENT)
                .map(|g| g == FaceGradient::Corrected),
        ),
        (
            Fix::JumpDamping,
            ctx.get(&params::JUMP_DAMPING).map(|alpha| alpha > 0.0),
        ),
        (
            Fix::LowMach,
            common::riemann_override(ctx).map(|r| r == RiemannSolver::RusanovLowMach),
        ),
        (
            Fix::TaylorGhosts,
            ctx.get(&params::WALL_GHOSTS)
                .map(|g| g == NoSlipGhosts::Taylor),
        ),
    ]
}

/// `readings` with the fixes of `--set` switched, of the `--set degree`
/// only (or, for `force_degree`, moved to it), each once.
fn overridden(ctx: &Context, readings: Vec<Reading>, force_degree: bool) -> Vec<Reading> {
    let switches = switched_fixes(ctx);
    let degree = ctx.get(&params::DEGREE).map(|k| k as usize);
    let mut out: Vec<Reading> = Vec::new();
    for r in readings {
        let fixes = switches
            .iter()
            .fold(r.fixes, |f, &(fix, on)| on.map_or(f, |on| f.set(fix, on)));
        let r = match degree {
            Some(k) if force_degree => Reading::new(k, fixes),
            Some(k) if k != r.degree => continue,
            _ => Reading::new(r.degree, fixes),
        };
        if !out.contains(&r) {
            out.push(r);
        }
    }
    out
}

/// What a run does, from the size and the overrides.
#[derive(Clone, Debug)]
pub struct Plan {
    pub n_theta: usize,
    pub outer_radius: f64,
    /// Rings between the body and `outer_radius`; `None`: square cells.
    pub n_rings: Option<usize>,
    pub mach: f64,
    /// Steady: the most local time steps; unsteady: unused.
    pub steps: usize,
    /// Unsteady: end time in convective units D/U.
    pub t_end: f64,
    /// `--set jump_damping=` (> 0), the alpha of every reading that damps.
    pub jump_damping: Option<f64>,
    /// `--set jump_residual=`, for every reading that damps.
    pub jump_residual: Option<JumpResidual>,
    /// How the wall pressure and shear are fitted for the forces.
    pub wall_fit: WallFit,
    /// Courant number of the time step (section 2.4; local steps when steady).
    pub cfl: f64,
    /// The readings run, the defaults last.
    pub readings: Vec<Reading>,
    /// The readings held to the paper's tables.
    pub defaults: Vec<Reading>,
    /// `--set sigma=`, for every reading.
    pub sigma: Option<f64>,
    /// The reconstruction and the jump damping's residual (`--set`).
    pub scheme: Scheme,
}

impl Plan {
    /// The plan of `case` at the size of `ctx`, with its overrides.
    pub fn new(case: &Cylinder, ctx: &Context) -> Self {
        let SizePlan {
            n_theta,
            outer_radius,
            mach,
            steps,
            t_end,
        } = size_plan(ctx.size, case.steady());
        let n_theta = ctx.get(&params::N_THETA).map_or(n_theta, |n| n as usize);
        // The quick cloud keeps square cells (its few rings reach 8 D).
        let n_rings = match ctx.get(&params::N_RINGS) {
            Some(n) => Some(n as usize),
            None if ctx.size == Size::Quick => None,
            None => Some(paper_rings(n_theta)),
        };
        let steady = case.steady();
        let defaults = overridden(ctx, default_readings(ctx.size, steady), true);
        let mut readings = overridden(ctx, studied_readings(ctx.size, steady), false);
        readings.retain(|r| !defaults.contains(r));
        readings.extend(&defaults);
        Plan {
            n_theta,
            outer_radius: ctx.get(&params::OUTER_RADIUS).unwrap_or(outer_radius),
            n_rings,
            mach: ctx.get(&params::MACH).unwrap_or(mach),
            steps: ctx.get(&params::STEPS).map_or(steps, |n| n as usize),
            t_end: ctx.get(&params::T_END).unwrap_or(t_end),
            jump_damping: ctx.get(&params::JUMP_DAMPING).filter(|&alpha| alpha > 0.0),
            jump_residual: ctx.get(&params::JUMP_RESIDUAL),
            wall_fit: ctx.get(&params::WALL_FIT).unwrap_or_default(),
            cfl: ctx.get(&params::CFL).unwrap_or(case.default_cfl()),
            readings,
            defaults,
            sigma: ctx.get(&params::SIGMA),
            scheme: Scheme::new(ctx, SIGMA),
        }
    }

    /// The scheme settings of `reading`: its degree, the sigma of that
    /// degree ([`SIGMA`], [`CUBIC_SIGMA`]) and its jump damping
    /// ([`Plan::damping`]), each unless set.
    pub fn scheme(&self, reading: Reading) -> Scheme {
        let sigma = if reading.degree >= 3 {
            CUBIC_SIGMA
        } else {
            SIGMA
        };
        let (alpha, jump_residual) = self.damping(reading.degree);
        Scheme {
            sigma: self.sigma.unwrap_or(sigma),
            degree: reading.degree,
            jump_damping: reading.jump_damping(alpha),
            jump_residual,
            ..self.scheme
        }
    }

    /// The alpha and residual of the readings of `degree` that damp:
    /// [`JUMP_DAMPING`] with the midpoint residual for k <= 2,
    /// [`CUBIC_JUMP_DAMPING`] with the Hermite one for k = 3, unless set.
    pub fn damping(&self, degree: usize) -> (f64, JumpResidual) {
        let (alpha, residual) = if degree >= 3 {
            (CUBIC_JUMP_DAMPING, JumpResidual::Hermite)
        } else {
            (JUMP_DAMPING, JumpResidual::Midpoint)
        };
        (
            self.jump_damping.unwrap_or(alpha),
            self.jump_residual.unwrap_or(residual),
        )
    }

    /// Whether `reading` is one the case is held to the paper's tables by.
    pub fn is_default(&self, reading: Reading) -> bool {
        self.defaults.contains(&reading)
    }

    /// The settings of a run of `reading` in its checkpoint label (sigma,
    /// the degree and the reconstruction only where they are not the
    /// defaults; the jump damping where it is on).
    pub fn describe(&self, reading: Reading) -> String {
        format!(
            "n_theta={} outer_radius={} n_rings={} mach={} area={} face_gradient={} wall_fit={} wall_ghosts={} riemann={} steps={} t_end={} cfl={}{}",
            self.n_theta,
            self.outer_radius,
            self.n_rings.map_or("square".to_string(), |n| n.to_string()),
            self.mach,
            reading.area().name(),
            reading.face_gradient().name(),
            self.wall_fit.name(),
            reading.wall_ghosts().name(),
            reading.riemann().name(),
            self.steps,
            self.t_end,
            self.cfl,
            self.scheme(reading).changes(SIGMA)
        )
    }

    /// The cloud: `n_rings` rings, or square cells (aspect 1).
    pub fn polar(&self) -> anyhow::Result<PolarCloud> {
        Ok(match self.n_rings {
            Some(n) => PolarCloud::with_rings(self.n_theta, RADIUS, self.outer_radius, n)?,
            None => PolarCloud::new(self.n_theta, RADIUS, self.outer_radius, 1.0)?,
        })
    }
}

/// Fluid-particle steps of `case` run as `plan`: particles times steps, for
/// each reading (a k = 3 one counted as [`CUBIC_COST`] k = 2 ones). A steady run takes `plan.steps`, or fewer when it converges
/// first (as the paper-size run did after [`STEADY_STEPS_PAPER`]); an unsteady one
/// `t_end / dt` with the stable step of the first ring (the smallest
/// particles) in the free stream, `CFL dx / (U + c)` or the viscous limit.
pub fn work(case: &Cylinder, plan: &Plan) -> anyhow::Result<f64> {
    let polar = plan.polar()?;
    let steps = if case.steady() {
        (plan.steps as f64).min(STEADY_STEPS_PAPER)
    } else {
        let gas = IdealGas::default();
        let dx = polar.build(plan.scheme.sigma)?.spacing(0);
        let nu = SPEED * 2.0 * RADIUS / case.re;
        let diffusivity = nu * (gas.gamma / PRANDTL).max(1.0);
        let acoustic = plan.cfl * dx / (SPEED + SPEED / plan.mach);
        plan.t_end * UNIT / acoustic.min(VISCOUS_NUMBER * dx * dx / diffusivity)
    };
    let runs: f64 = plan
        .readings
        .iter()
        .map(|r| if r.degree >= 3 { CUBIC_COST } else { 1.0 })
        .sum();
    Ok(runs * polar.len() as f64 * steps)
}

/// The cost of a k = 3 step over a k = 2 one in the estimate of the run
/// time: the 2D residual's ratio at equal sigma, 1.15 to 1.4 (bench/README.md,
/// issue #22), times the (1.7 / 1.5)² = 1.28 times more neighbours of
/// [`CUBIC_SIGMA`].
const CUBIC_COST: f64 = 1.7;

/// The size line of `case` at `size` (`verify list`).
pub fn describe_size(case: &Cylinder, size: Size) -> String {
    let p = size_plan(size, case.steady());
    let work = match (size, case.steady()) {
        (Size::Quick, true) => format!("{} local steps", p.steps),
        (_, true) => format!("up to {} local steps", p.steps),
        (_, false) => format!("t U/D = {}", p.t_end),
    };
    let names = |readings: Vec<Reading>| -> String {
        let names: Vec<String> = readings.iter().map(|r| r.short_name()).collect();
        names.join(", ")
    };
    let studied = studied_readings(size, case.steady());
    let beside = if studied.is_empty() {
        String::new()
    } else {
        format!("; beside them {}", names(studied))
    };
    format!(
        "polar cloud of {} points around, Mach {}, {work}; default readings {}{beside}",
        p.n_theta,
        p.mach,
        names(default_readings(size, case.steady()))
    )
}

/// The area forms a cylinder runs: the paper's and the strong form.
const AREAS: [&str; 2] = [AreaForm::Symmetric.name(), AreaForm::Strong.name()];

/// The `--set` parameters of `case` but the driver's.
pub fn parameters(case: &Cylinder) -> Vec<ParamSpec> {
    // The fixes' switches apply to every reading; unset, each has its own.
    let each = Some("each reading's own");
    let mut p = vec![
        ParamSpec {
            unset: Some("1.5 for k <= 2, 1.7 for k = 3"),
            ..common::sigma(SIGMA)
        },
        ParamSpec {
            help: "MLS basis degree k: run only the readings of this degree (the default ones moved to it)",
            unset: Some("each reading's own"),
            ..common::degree()
        },
    ];
    p.extend(cloud_parameters());
    p.extend([
        ParamSpec {
            name: params::AREA.name(),
            help: "area form of DESIGN.md 2.2b, in every reading",
            kind: ParamKind::Choice {
                default: AreaForm::Strong.name(),
                options: &AREAS,
            },
            unset: each,
        },
        ParamSpec {
            unset: each,
            ..common::face_gradient(FaceGradient::Corrected)
        },
        ParamSpec {
            name: params::WALL_FIT.name(),
            help: "fit of the wall pressure and shear for the forces: through the ghosts, or one-sided (second order)",
            kind: ParamKind::Choice {
                default: WallFit::Ghosts.name(),
                options: &WallFit::NAMES,
            },
            unset: None,
        },
        ParamSpec {
            help: "odd-even damping alpha of the readings that damp; 0 turns the damping off in every reading, \
                   a positive alpha on",
            unset: Some("each reading's own; alpha 0.5 at k <= 2, 0.1 at k = 3"),
            ..common::jump_damping(JUMP_DAMPING)
        },
        ParamSpec {
            unset: Some("midpoint at k <= 2, hermite at k = 3"),
            ..common::jump_residual()
        },
        ParamSpec {
            help: "Riemann solver of every reading: the paper's Rusanov or the low-Mach correction",
            unset: each,
            ..common::riemann()
        },
        ParamSpec {
            unset: each,
            ..common::wall_ghosts()
        },
        common::cfl(case.default_cfl()),
    ]);
    p.push(if case.steady() {
        ParamSpec {
            name: params::STEPS.name(),
            help: "most local time steps towards the steady state",
            kind: ParamKind::Int {
                default: 1500,
                min: 1,
                max: 10_000_000,
            },
            unset: Some("the size's"),
        }
    } else {
        common::t_end(60.0, Some("the size's, in units D/U"))
    });
    p
}

/// The parameters of the cloud and the free stream.
fn cloud_parameters() -> [ParamSpec; 4] {
    [
        ParamSpec {
            name: params::N_THETA.name(),
            help: "points around the cylinder (the paper: 120)",
            kind: ParamKind::Int {
                default: 60,
                min: 40,
                max: 1000,
            },
            unset: Some("the size's: 40, 60, 120"),
        },
        ParamSpec {
            name: params::OUTER_RADIUS.name(),
            help: "radius of the far-field circle",
            kind: ParamKind::Float {
                default: PAPER_OUTER_RADIUS,
                min: 2.0,
                max: 1000.0,
            },
            unset: Some("8 at quick, 20 otherwise"),
        },
        ParamSpec {
            name: params::N_RINGS.name(),
            help: "rings of particles out to outer_radius (the paper's 10800 = 120 x 90)",
            kind: ParamKind::Int {
                default: 90,
                min: 2,
                max: 10_000,
            },
            unset: Some("3/4 of n_theta (square cells at quick)"),
        },
        ParamSpec {
            name: params::MACH.name(),
            help: "free-stream Mach number",
            kind: ParamKind::Float {
                default: 0.1,
                min: 0.01,
                max: 0.6,
            },
            unset: Some("the size's"),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(case: &Cylinder, size: Size, set: &[(&str, &str)]) -> Plan {
        let ctx = Context {
            size,
            ..Context::quick(std::env::temp_dir(), set)
        };
        Plan::new(case, &ctx)
    }

    #[test]
    fn the_defaults_come_last_and_set_switches_a_fix_in_every_reading() {
        let steady = Cylinder { re: 40.0 };
        let small = plan(&steady, Size::Small, &[]);
        let n = small.readings.len();
        assert_eq!(small.readings[n - 2..], small.defaults[..]);
        assert_eq!(small.defaults, default_readings(Size::Small, true));
        assert_eq!(plan(&steady, Size::Quick, &[]).readings, small.defaults);
        // The paper's area everywhere: no reading keeps the strong one.
        let symmetric = plan(&steady, Size::Small, &[("area", "symmetric")]);
        assert!(symmetric
            .readings
            .iter()
            .all(|r| r.area() == AreaForm::Symmetric));
        // One flux: the two defaults become one.
        let rusanov = plan(&steady, Size::Quick, &[("riemann", "rusanov")]);
        assert_eq!(rusanov.readings, [Reading::new(2, Fixes::FIXES)]);
        // A degree keeps its own readings and moves the defaults to it.
        let cubic = plan(&steady, Size::Small, &[("degree", "3")]);
        assert!(cubic.readings.iter().all(|r| r.degree == 3));
        assert!(cubic.is_default(Reading::new(3, Fixes::FIXES)));
        assert_eq!(cubic.scheme(cubic.readings[0]).sigma, CUBIC_SIGMA);
        let off = plan(&steady, Size::Quick, &[("jump_damping", "0")]);
        assert!(off.readings.iter().all(|r| r.jump_damping(0.5) == 0.0));
    }
}
