//! The readings of the paper's scheme that issue 22 compares, shared by the
//! low-Mach cases: a basis degree k and at most the fixes of [`Fix`] on top
//! of the scheme as the paper states it. The solver's [`sphmls::Reading`]
//! names each in reports; this module selects them (`--set degree`,
//! `--set reading`) and turns one into the Riemann solver and jump damping.

use super::common;
use crate::cases::params;
use crate::harness::{Context, ParamKind, ParamSpec, Size};
use sphmls::{JumpResidual, Reconstruction, RiemannSolver};

/// Jump damping alpha of the [`Fix::JumpDamping`] readings (Hermite
/// residual): the smallest that removes the cubic basis's odd-even mode on
/// the 2D lattice (`tgv_2d/NOTES.md`).
pub const JUMP_DAMPING: f64 = 0.1;

/// The fixes a reading adds to the paper's scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fix {
    /// The paper's scheme as it states it.
    None,
    /// The low-Mach correction of the Riemann states (DESIGN.md 2.2a).
    LowMach,
    /// Jump damping with the Hermite residual (DESIGN.md 2.2b).
    JumpDamping,
    /// Both of the above.
    LowMachJumpDamping,
}

impl Fix {
    pub const ALL: [Fix; 4] = [
        Fix::None,
        Fix::LowMach,
        Fix::JumpDamping,
        Fix::LowMachJumpDamping,
    ];
    pub const NAMES: [&'static str; 4] = [
        Fix::None.name(),
        Fix::LowMach.name(),
        Fix::JumpDamping.name(),
        Fix::LowMachJumpDamping.name(),
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Fix::None => "paper",
            Fix::LowMach => "low-mach",
            Fix::JumpDamping => "jump-damping",
            Fix::LowMachJumpDamping => "low-mach+jump-damping",
        }
    }

    /// Whether the reading corrects the Riemann states for low Mach numbers.
    pub const fn low_mach(self) -> bool {
        matches!(self, Fix::LowMach | Fix::LowMachJumpDamping)
    }

    /// Whether the reading damps the reconstruction's jumps.
    pub const fn damps(self) -> bool {
        matches!(self, Fix::JumpDamping | Fix::LowMachJumpDamping)
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// A reading: the basis degree and the fix on top of the paper's scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reading {
    pub degree: usize,
    pub fix: Fix,
}

impl Reading {
    pub const fn new(degree: usize, fix: Fix) -> Self {
        Self { degree, fix }
    }

    /// The Riemann solver of the reading (eqs. 14-15, or the low-Mach fix).
    pub fn riemann(self) -> RiemannSolver {
        if self.fix.low_mach() {
            RiemannSolver::RusanovLowMach
        } else {
            RiemannSolver::Rusanov
        }
    }

    /// The reading's jump damping: `alpha` if it damps, else none.
    pub fn jump_damping(self, alpha: f64) -> f64 {
        if self.fix.damps() {
            alpha
        } else {
            0.0
        }
    }

    /// `k = 3 low-mach`: the short name of size descriptions.
    pub fn short_name(self) -> String {
        format!("k = {} {}", self.degree, self.fix.name())
    }

    /// `k3-low-mach`: the reading's part of a file stem.
    pub fn stem(self) -> String {
        format!("k{}-{}", self.degree, self.fix.name())
    }
}

/// The readings of the 3D cases, the default last: quick: k = 2 as the
/// paper states it and with the low-Mach fix; small: those, k = 3 as the
/// paper states it and the ablation of the cubic basis (one fix at a time);
/// paper: all but the jump-damping ablation, whose 16³ runs lose more
/// energy than the paper's own k = 3.
pub fn ablation(size: Size, default: Reading) -> Vec<Reading> {
    let r = Reading::new;
    let base = [r(2, Fix::None), r(2, Fix::LowMach)];
    let cubic: &[Reading] = match size {
        Size::Quick => &[],
        Size::Small => &[r(3, Fix::None), r(3, Fix::JumpDamping), r(3, Fix::LowMach)],
        Size::Paper => &[r(3, Fix::None), r(3, Fix::LowMach)],
    };
    base.into_iter()
        .chain(cubic.iter().copied())
        .filter(|&x| x != default)
        .chain([default])
        .collect()
}

/// The scheme settings every reading of a case shares, from the overrides:
/// sigma, the reconstruction, and the alpha and residual of the damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchemeChoices {
    pub sigma: f64,
    pub reconstruction: Reconstruction,
    pub jump_damping: f64,
    pub jump_residual: JumpResidual,
}

impl SchemeChoices {
    pub fn new(ctx: &Context, sigma: f64) -> Self {
        Self {
            sigma: ctx.get(&params::SIGMA).unwrap_or(sigma),
            reconstruction: ctx
                .get(&params::RECONSTRUCTION)
                .unwrap_or(Reconstruction::Conservative),
            jump_damping: ctx.get(&params::JUMP_DAMPING).unwrap_or(JUMP_DAMPING),
            jump_residual: ctx
                .get(&params::JUMP_RESIDUAL)
                .unwrap_or(JumpResidual::Hermite),
        }
    }

    /// Whether these are the defaults the gates were set for.
    pub fn is_default(&self, sigma: f64) -> bool {
        *self
            == Self {
                sigma,
                reconstruction: Reconstruction::Conservative,
                jump_damping: JUMP_DAMPING,
                jump_residual: JumpResidual::Hermite,
            }
    }

    /// The scheme settings of `reading`.
    pub fn scheme(&self, reading: Reading) -> common::Scheme {
        common::Scheme {
            sigma: self.sigma,
            degree: reading.degree,
            reconstruction: self.reconstruction,
            jump_damping: reading.jump_damping(self.jump_damping),
            jump_residual: self.jump_residual,
        }
    }
}

/// The basis degrees of `readings`, in order: `2 and 3`.
pub fn degrees(readings: &[Reading]) -> String {
    let mut k: Vec<String> = readings.iter().map(|r| r.degree.to_string()).collect();
    k.dedup();
    k.join(" and ")
}

/// `Default reading: <its name>.`, the solver's name where a run has it.
pub fn default_line<'a>(
    default: Reading,
    mut names: impl Iterator<Item = (Reading, &'a str)>,
) -> String {
    let name = names
        .find(|(r, _)| *r == default)
        .map_or_else(|| default.short_name(), |(_, n)| n.to_string());
    format!("Default reading: {name}.")
}

/// The readings of `size_readings` that `--set degree` and `--set reading`
/// keep; a pair of both that the size does not run is run alone.
pub fn select(ctx: &Context, size_readings: Vec<Reading>) -> Vec<Reading> {
    let degree = ctx.get(&params::DEGREE).map(|k| k as usize);
    let fix = ctx.get(&params::READING);
    let kept: Vec<Reading> = size_readings
        .into_iter()
        .filter(|r| degree.is_none_or(|k| k == r.degree) && fix.is_none_or(|f| f == r.fix))
        .collect();
    match (kept.is_empty(), degree, fix) {
        (true, Some(degree), Some(fix)) => vec![Reading { degree, fix }],
        _ => kept,
    }
}

/// `--set degree`: the readings of one basis degree.
pub fn degree_param(default: Reading) -> ParamSpec {
    ParamSpec {
        name: params::DEGREE.name(),
        help: "run only the readings of this MLS basis degree k",
        kind: ParamKind::Int {
            default: default.degree as i64,
            min: 1,
            max: 3,
        },
        unset: Some("the size's readings"),
    }
}

/// `--set reading`: the readings with one fix.
pub fn reading_param(default: Reading) -> ParamSpec {
    ParamSpec {
        name: params::READING.name(),
        help: "run only this reading: the paper's scheme, or it with the low-Mach flux or with jump damping",
        kind: ParamKind::Choice {
            default: default.fix.name(),
            options: &Fix::NAMES,
        },
        unset: Some("the size's readings"),
    }
}

/// `--set jump_damping`: alpha of the damping readings.
pub fn jump_damping_param() -> ParamSpec {
    ParamSpec {
        name: params::JUMP_DAMPING.name(),
        help: "odd-even damping alpha of the jump-damping readings",
        kind: ParamKind::Float {
            default: JUMP_DAMPING,
            min: 0.0,
            max: 2.0,
        },
        unset: None,
    }
}

/// `--set jump_residual`: the damping readings' residual, Hermite by default.
pub fn jump_residual_param() -> ParamSpec {
    ParamSpec {
        name: params::JUMP_RESIDUAL.name(),
        help: "gradients of the jump damping's residual (see `verify list vortex`)",
        kind: ParamKind::Choice {
            default: JumpResidual::Hermite.name(),
            options: &sphmls::JumpResidual::NAMES,
        },
        unset: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fix_names_round_trip_and_say_what_they_switch() {
        for fix in Fix::ALL {
            assert_eq!(Fix::from_name(fix.name()), Some(fix));
            let reading = Reading::new(3, fix);
            assert_eq!(
                reading.riemann() == RiemannSolver::RusanovLowMach,
                fix.low_mach()
            );
            assert_eq!(reading.jump_damping(0.1) == 0.1, fix.damps());
        }
        assert_eq!(Fix::from_name("faithful"), None);
        assert_eq!(Reading::new(2, Fix::LowMach).stem(), "k2-low-mach");
    }

    #[test]
    fn the_ablation_grows_with_the_size_and_ends_with_the_default() {
        let default = Reading::new(3, Fix::LowMachJumpDamping);
        let sizes = [Size::Quick, Size::Small, Size::Paper];
        let counts = sizes.map(|size| ablation(size, default).len());
        assert_eq!(counts, [3, 6, 5]);
        for size in sizes {
            let set = ablation(size, default);
            assert_eq!(set.last(), Some(&default));
            assert_eq!(set.iter().filter(|&&r| r == default).count(), 1);
        }
    }
}
