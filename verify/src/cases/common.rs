//! Parameters shared by the cases that run the scheme, and the check that
//! sigma leaves enough neighbours for the basis degree.

use crate::cases::params;
use anyhow::{anyhow, Result};
use sphmls::boundary::NoSlipGhosts;
use sphmls::{
    AreaForm, Cloud, Domain, FaceGradient, Geometry, JumpResidual, Reading, Reconstruction,
    RiemannSolver, SchemeOptions,
};

use crate::harness::{Context, ParamKind, ParamSpec};

/// Smoothing length over spacing, eq. (8).
pub fn sigma(default: f64) -> ParamSpec {
    ParamSpec {
        name: params::SIGMA.name(),
        help: "smoothing length over particle spacing, h = sigma V^(1/D) (eq. 8)",
        kind: ParamKind::Float {
            default,
            min: 0.1,
            max: 4.0,
        },
        unset: None,
    }
}

/// MLS basis degree.
pub fn degree() -> ParamSpec {
    ParamSpec {
        name: params::DEGREE.name(),
        help: "MLS basis degree k",
        kind: ParamKind::Int {
            default: 2,
            min: 1,
            max: 3,
        },
        unset: None,
    }
}

/// Variables the midpoint reconstruction fits.
pub fn reconstruction() -> ParamSpec {
    ParamSpec {
        name: params::RECONSTRUCTION.name(),
        help: "variables reconstructed at the midpoints (eq. 16)",
        kind: ParamKind::Choice {
            default: Reconstruction::Conservative.name(),
            options: &Reconstruction::NAMES,
        },
        unset: None,
    }
}

/// End time, CFL number.
pub fn t_end(default: f64, unset: Option<&'static str>) -> ParamSpec {
    ParamSpec {
        name: params::T_END.name(),
        help: "end time of every run",
        kind: ParamKind::Float {
            default,
            min: 1e-9,
            max: 1000.0,
        },
        unset,
    }
}

/// CFL number of the convective time step.
pub fn cfl(default: f64) -> ParamSpec {
    ParamSpec {
        name: params::CFL.name(),
        help: "CFL number of the time step",
        kind: ParamKind::Float {
            default,
            min: 0.01,
            max: 1.0,
        },
        unset: None,
    }
}

/// Particles per axis of a single run; unset, the size's resolutions.
pub fn resolution(default: i64, max: i64, help: &'static str) -> ParamSpec {
    ParamSpec {
        name: params::N.name(),
        help,
        kind: ParamKind::Int {
            default,
            min: 8,
            max,
        },
        unset: Some("every resolution of the size"),
    }
}

/// Area-vector form (DESIGN.md 2.2b); `unset` says what an unset value
/// means where that is not the symmetric form.
pub fn area(help: &'static str, unset: Option<&'static str>) -> ParamSpec {
    ParamSpec {
        name: params::AREA.name(),
        help,
        kind: ParamKind::Choice {
            default: AreaForm::Symmetric.name(),
            options: &AreaForm::NAMES,
        },
        unset,
    }
}

/// Reynolds number; a positive one keeps the viscosity positive.
pub fn reynolds(default: f64, help: &'static str) -> ParamSpec {
    ParamSpec {
        name: params::RE.name(),
        help,
        kind: ParamKind::Float {
            default,
            min: 1e-3,
            max: 1e6,
        },
        unset: None,
    }
}

/// Mach number of the reference speed, which sets the pressure level.
pub fn mach(default: f64, help: &'static str) -> ParamSpec {
    ParamSpec {
        name: params::MACH.name(),
        help,
        kind: ParamKind::Float {
            default,
            min: 1e-3,
            max: 0.9,
        },
        unset: None,
    }
}

/// One Riemann solver only; unset, both (DESIGN.md 2.2a).
pub fn riemann() -> ParamSpec {
    ParamSpec {
        name: params::RIEMANN.name(),
        help: "run only this Riemann solver: the paper's Rusanov or the low-Mach correction",
        kind: ParamKind::Choice {
            default: RiemannSolver::Rusanov.name(),
            options: &RiemannSolver::NAMES,
        },
        unset: Some("both"),
    }
}

/// `--set wall_ghosts`: how the no-slip ghosts continue the velocity.
pub fn wall_ghosts() -> ParamSpec {
    ParamSpec {
        name: params::WALL_GHOSTS.name(),
        help: "no-slip ghost velocity: odd about the wall (DESIGN.md 3) or odd plus the Taylor term d² d_nn u (second order)",
        kind: ParamKind::Choice {
            default: NoSlipGhosts::Taylor.name(),
            options: &NoSlipGhosts::NAMES,
        },
        unset: None,
    }
}

/// The no-slip ghosts of `--set wall_ghosts=...`, Taylor by default.
pub fn wall_ghosts_choice(ctx: &Context) -> NoSlipGhosts {
    ctx.get(&params::WALL_GHOSTS).unwrap_or_default()
}

/// The report line on the no-slip ghost velocity of a run.
pub fn wall_ghosts_text(ghosts: NoSlipGhosts) -> String {
    let this = match ghosts {
        NoSlipGhosts::Odd => "this run: `odd`, the ghost of DESIGN.md 3",
        NoSlipGhosts::Taylor => "this run: `taylor`, our fix and the default",
    };
    format!(
        "No-slip ghost velocity (`--set wall_ghosts=odd|taylor`; {this}): `odd` is u_g = 2 u_w - u_m, \
         DESIGN.md 3, which continues the velocity only to first order where d_nn u does not vanish (a \
         curved wall, a pressure gradient along the wall); `taylor` adds the Taylor term d² d_nn u at the \
         foot, d the depth of the partner, with d_nn u from a one-sided quadratic MLS fit at the foot over \
         the fluid particles, the wall point held at the wall velocity (sphmls::boundary): the \
         continuation to O(d⁴). Solver tests: it continues a quadratic velocity exactly on a plane and a \
         circle, gives the Poiseuille parabola its exact viscous rate (odd ghosts: 43 % off near the walls \
         at 16 across), and makes the wall shear read through the ghosts second order (orders 1.97, 2.02 \
         against 1.04, 1.02)."
    )
}

/// `--set face_gradient`: the face gradient of the viscous flux.
pub fn face_gradient(default: FaceGradient) -> ParamSpec {
    ParamSpec {
        name: params::FACE_GRADIENT.name(),
        help: "face gradient of the viscous flux: the fits' (eq. 17) or corrected along x_j - x_i",
        kind: ParamKind::Choice {
            default: default.name(),
            options: &FaceGradient::NAMES,
        },
        unset: None,
    }
}

/// `--set jump_damping`: the odd-even damping alpha of the reconstruction.
pub fn jump_damping(default: f64) -> ParamSpec {
    ParamSpec {
        name: params::JUMP_DAMPING.name(),
        help: "odd-even damping alpha of the reconstruction (0: the paper's scheme)",
        kind: ParamKind::Float {
            default,
            min: 0.0,
            max: 2.0,
        },
        unset: None,
    }
}

/// The report lines naming the reading of every run, `runs` as (label,
/// reading) pairs: one `Reading: <reading>; runs: <labels>` line per reading,
/// in the order the readings first appear, the labels apart by `; ` (a label
/// may hold commas).
pub fn reading_lines(runs: impl IntoIterator<Item = (String, Reading)>) -> Vec<String> {
    let mut groups: Vec<(Reading, Vec<String>)> = Vec::new();
    for (label, reading) in runs {
        match groups.iter_mut().find(|(r, _)| *r == reading) {
            Some((_, labels)) if !labels.contains(&label) => labels.push(label),
            Some(_) => {}
            None => groups.push((reading, vec![label])),
        }
    }
    groups
        .into_iter()
        .map(|(reading, labels)| format!("Reading: {reading}; runs: {}.", labels.join("; ")))
        .collect()
}

/// `--set jump_residual`: where the jump damping's residual takes the fits'
/// gradients ([`JumpResidual`]).
pub fn jump_residual() -> ParamSpec {
    ParamSpec {
        name: params::JUMP_RESIDUAL.name(),
        help: "gradients of the jump damping's residual: the fits' at the midpoint, at the particles (trapezoid), or \
               those plus the Hessians' end correction (hermite)",
        kind: ParamKind::Choice {
            default: JumpResidual::Midpoint.name(),
            options: &JumpResidual::NAMES,
        },
        unset: None,
    }
}

/// The Riemann solver `--set riemann=...` picks, if any.
pub fn riemann_override(ctx: &Context) -> Option<RiemannSolver> {
    ctx.get(&params::RIEMANN)
}

/// The scheme settings `sigma`, `degree`, `reconstruction`, `jump_damping`
/// and `jump_residual` of `ctx` (cases with a jump damping of their own
/// override the damping in their options).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scheme {
    pub sigma: f64,
    pub degree: usize,
    pub reconstruction: Reconstruction,
    pub jump_damping: f64,
    pub jump_residual: JumpResidual,
}

impl Scheme {
    /// The defaults: `sigma` as given, quadratic basis, conservative
    /// reconstruction.
    pub fn defaults(sigma: f64) -> Self {
        Scheme {
            sigma,
            degree: 2,
            reconstruction: Reconstruction::Conservative,
            jump_damping: 0.0,
            jump_residual: JumpResidual::Midpoint,
        }
    }

    /// The overrides of `ctx`, or the [`Scheme::defaults`].
    pub fn new(ctx: &Context, default_sigma: f64) -> Self {
        let defaults = Self::defaults(default_sigma);
        Scheme {
            sigma: ctx.get(&params::SIGMA).unwrap_or(defaults.sigma),
            degree: ctx
                .get(&params::DEGREE)
                .map_or(defaults.degree, |k| k as usize),
            reconstruction: ctx
                .get(&params::RECONSTRUCTION)
                .unwrap_or(defaults.reconstruction),
            jump_damping: ctx
                .get(&params::JUMP_DAMPING)
                .unwrap_or(defaults.jump_damping),
            jump_residual: ctx
                .get(&params::JUMP_RESIDUAL)
                .unwrap_or(defaults.jump_residual),
        }
    }

    /// Whether these are the paper's settings with sigma `default_sigma`.
    pub fn is_default(&self, default_sigma: f64) -> bool {
        *self == Self::defaults(default_sigma)
    }

    /// `sigma = .., degree = .., reconstruction = ..`, then the jump damping
    /// where it is on, for labels.
    pub fn describe(&self) -> String {
        format!(
            "sigma={} degree={} reconstruction={}{}",
            self.sigma,
            self.degree,
            self.reconstruction.name(),
            self.jump_changes()
        )
    }

    /// ` jump_damping=.. jump_residual=..` where the damping is on, else nothing.
    fn jump_changes(&self) -> String {
        if self.jump_damping > 0.0 {
            format!(
                " jump_damping={} jump_residual={}",
                self.jump_damping,
                self.jump_residual.name()
            )
        } else {
            String::new()
        }
    }

    /// Scheme options with this degree and reconstruction.
    pub fn options(&self, area: AreaForm) -> SchemeOptions {
        SchemeOptions {
            degree: self.degree,
            area,
            reconstruction: self.reconstruction,
            jump_damping: self.jump_damping,
            jump_residual: self.jump_residual,
            ..SchemeOptions::default()
        }
    }

    /// The settings that differ from the defaults (`sigma` = `default_sigma`,
    /// degree 2, conservative reconstruction), each as ` name=value`: what
    /// the checkpoint label of a case that once had none of them adds, so
    /// that runs of other settings never resume each other's checkpoints
    /// while the default runs keep their labels.
    pub fn changes(&self, default_sigma: f64) -> String {
        let defaults = Self::defaults(default_sigma);
        let mut out = String::new();
        if self.sigma != defaults.sigma {
            out += &format!(" sigma={}", self.sigma);
        }
        if self.degree != defaults.degree {
            out += &format!(" degree={}", self.degree);
        }
        if self.reconstruction != defaults.reconstruction {
            out += &format!(" reconstruction={}", self.reconstruction.name());
        }
        out + &self.jump_changes()
    }

    /// Refuses a sigma too small for the degree on the 2D clouds a case may
    /// meet: the MLS operators must be buildable on a 2D lattice and on two
    /// lattices jittered by a quarter of the spacing (as the vortex case's),
    /// 32² or as many as keep the support within half the box. See
    /// [`Scheme::check_sigma`].
    pub fn check_neighbours(&self) -> Result<()> {
        self.check_sigma(|s| s.lattices_2d())
    }

    /// Refuses a sigma too small for the degree on a periodic 3D lattice
    /// (the clouds of tgv-3d and hit: 123 neighbours at sigma 1.5, for the
    /// 20 terms of the cubic basis). See [`Scheme::check_sigma`].
    pub fn check_neighbours_3d(&self) -> Result<()> {
        self.check_sigma(|s| {
            let domain = Domain::periodic([0.0; 3], [1.0; 3])?;
            let cloud = Cloud::lattice(domain, [s.particles_per_axis(8); 3], s.sigma)?;
            Geometry::build(&cloud, &s.options(AreaForm::Symmetric))?;
            Ok(())
        })
    }

    /// The 2D clouds of [`Scheme::check_neighbours`].
    pub fn lattices_2d(&self) -> anyhow::Result<()> {
        let domain = Domain::periodic([0.0, 0.0], [1.0, 1.0])?;
        for (n, amplitude, seed) in [(10, 0.0, 0), (32, 0.25, 1), (32, 0.25, 2)] {
            let n = self.particles_per_axis(n);
            let cloud = Cloud::jittered(domain.clone(), [n, n], self.sigma, amplitude, seed)?;
            Geometry::build(&cloud, &self.options(AreaForm::Symmetric))?;
        }
        Ok(())
    }

    /// At least `n`, and enough particles per axis of a unit periodic box
    /// that the support `2h = 2 sigma / n` (eq. 8 with the lattice volumes,
    /// which the jittered clouds keep too) stays within half the box, as the
    /// neighbour search requires.
    fn particles_per_axis(&self, n: usize) -> usize {
        n.max((4.0 * self.sigma + 2.0).ceil() as usize)
    }

    /// Refuses a sigma too small for the degree: `builds`, given these
    /// settings with a sigma, sets up the case's clouds (and walls, and
    /// whatever fits them) and fails where an MLS fit is singular. The error
    /// names the smallest sigma, in steps of 0.05 up to 4, for which `builds`
    /// succeeds. A run can still meet a cloud `builds` did not (particles
    /// that moved, another seed); the solver then stops it naming the
    /// particle.
    pub fn check_sigma(&self, builds: impl Fn(&Scheme) -> anyhow::Result<()>) -> Result<()> {
        let at = |sigma: f64| builds(&Scheme { sigma, ..*self });
        let why = match at(self.sigma) {
            Ok(()) => return Ok(()),
            Err(e) => format!("{e:#}"),
        };
        let smallest = (2..=80)
            .map(|k| k as f64 * 0.05)
            .find(|&s| s > self.sigma && at(s).is_ok());
        Err(anyhow!(
            "`sigma` = {} leaves too few neighbours for a degree-{} basis ({why}); allowed: sigma >= {} for degree {}",
            self.sigma,
            self.degree,
            smallest.map_or("(none up to 4)".to_string(), |s| format!("{s:.2}")),
            self.degree
        ))
    }
}

/// The set-up line of a run on `ranks` MPI ranks (`None`: one process).
pub fn ranks_line(ranks: Option<usize>) -> Option<String> {
    ranks.map(|n| {
        format!(
            "Ran on {n} MPI ranks (`mpiexec -n {n}`), each advancing its share of the particles with the \
             halo of the others; the samples are sums over the ranks' own particles, the thread counts are \
             per rank."
        )
    })
}
