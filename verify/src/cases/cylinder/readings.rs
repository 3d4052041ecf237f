//! The readings the cylinders run (issue 22): the paper's scheme at a basis
//! degree k, with our fixes for the polar cloud on top, none, one at a time
//! (the ablation) or all. Each fix is one switch of the scheme or of the
//! wall; `--set area=`, `face_gradient=`, `jump_damping=`, `riemann=` and
//! `wall_ghosts=` turn one on or off in every reading of a run.

use sphmls::boundary::NoSlipGhosts;
use sphmls::{AreaForm, FaceGradient, RiemannSolver};

/// A fix of ours on top of the paper's scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fix {
    /// The strong area form (DESIGN.md 2.2b) instead of the symmetric one (eq. 7).
    StrongArea,
    /// The face gradient corrected along x_j - x_i instead of the fits' (eq. 17).
    CorrectedGradient,
    /// The odd-even damping of the reconstruction (beside eq. 16).
    JumpDamping,
    /// The low-Mach correction of the Riemann states (DESIGN.md 2.2a).
    LowMach,
    /// The Taylor term of the no-slip ghosts' velocity (DESIGN.md 3).
    TaylorGhosts,
}

impl Fix {
    pub const ALL: [Fix; 5] = [
        Fix::StrongArea,
        Fix::CorrectedGradient,
        Fix::JumpDamping,
        Fix::LowMach,
        Fix::TaylorGhosts,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Fix::StrongArea => "strong-area",
            Fix::CorrectedGradient => "corrected-gradient",
            Fix::JumpDamping => "jump-damping",
            Fix::LowMach => "low-mach",
            Fix::TaylorGhosts => "taylor-ghosts",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// A set of [`Fix`]es.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fixes(u8);

impl Fixes {
    /// The paper's scheme as it states it.
    pub const NONE: Fixes = Fixes(0);
    /// What the Rusanov runs on the polar cloud were found to need at k = 2
    /// (`NOTES.md`): the strong area, the corrected face gradient, jump
    /// damping and the Taylor ghosts.
    pub const FIXES: Fixes = Fixes::NONE
        .with(Fix::StrongArea)
        .with(Fix::CorrectedGradient)
        .with(Fix::JumpDamping)
        .with(Fix::TaylorGhosts);

    pub const fn with(self, fix: Fix) -> Self {
        Fixes(self.0 | fix.bit())
    }

    pub const fn has(self, fix: Fix) -> bool {
        self.0 & fix.bit() != 0
    }

    /// These fixes with `fix` on or off.
    pub fn set(self, fix: Fix, on: bool) -> Self {
        if on {
            self.with(fix)
        } else {
            Fixes(self.0 & !fix.bit())
        }
    }

    /// `paper`, `paper+jump-damping`, ..., `fixes`, `fixes+low-mach`.
    pub fn name(self) -> String {
        let (base, rest) = if self.0 & Self::FIXES.0 == Self::FIXES.0 {
            ("fixes", Fixes(self.0 & !Self::FIXES.0))
        } else {
            ("paper", self)
        };
        Fix::ALL
            .into_iter()
            .filter(|&f| rest.has(f))
            .fold(base.to_string(), |name, f| name + "+" + f.name())
    }
}

/// A reading: the basis degree and the fixes on top of the paper's scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reading {
    pub degree: usize,
    pub fixes: Fixes,
}

impl Reading {
    pub const fn new(degree: usize, fixes: Fixes) -> Self {
        Self { degree, fixes }
    }

    /// `k = 3 paper+jump-damping`: the reading's name in tables and gates.
    pub fn short_name(self) -> String {
        format!("k = {} {}", self.degree, self.fixes.name())
    }

    /// `k3-paper+jump-damping`: the reading's part of a file stem.
    pub fn stem(self) -> String {
        format!("k{}-{}", self.degree, self.fixes.name())
    }

    pub fn area(self) -> AreaForm {
        if self.fixes.has(Fix::StrongArea) {
            AreaForm::Strong
        } else {
            AreaForm::Symmetric
        }
    }

    pub fn face_gradient(self) -> FaceGradient {
        if self.fixes.has(Fix::CorrectedGradient) {
            FaceGradient::Corrected
        } else {
            FaceGradient::Fit
        }
    }

    pub fn riemann(self) -> RiemannSolver {
        if self.fixes.has(Fix::LowMach) {
            RiemannSolver::RusanovLowMach
        } else {
            RiemannSolver::Rusanov
        }
    }

    pub fn wall_ghosts(self) -> NoSlipGhosts {
        if self.fixes.has(Fix::TaylorGhosts) {
            NoSlipGhosts::Taylor
        } else {
            NoSlipGhosts::Odd
        }
    }

    /// The reading's jump damping: `alpha` if it damps, else none.
    pub fn jump_damping(self, alpha: f64) -> f64 {
        if self.fixes.has(Fix::JumpDamping) {
            alpha
        } else {
            0.0
        }
    }
}

/// The readings of the ablation at degree k: the paper's scheme, then it
/// with each fix alone.
pub fn ablation(degree: usize) -> Vec<Reading> {
    let one = Fix::ALL.map(|f| Reading::new(degree, Fixes::NONE.with(f)));
    std::iter::once(Reading::new(degree, Fixes::NONE))
        .chain(one)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_say_which_fixes_are_on() {
        assert_eq!(Fixes::NONE.name(), "paper");
        assert_eq!(Fixes::FIXES.name(), "fixes");
        assert_eq!(Fixes::FIXES.with(Fix::LowMach).name(), "fixes+low-mach");
        let two = Fixes::NONE.with(Fix::TaylorGhosts).with(Fix::StrongArea);
        assert_eq!(two.name(), "paper+strong-area+taylor-ghosts");
        let r = Reading::new(3, Fixes::NONE.with(Fix::JumpDamping));
        assert_eq!(r.short_name(), "k = 3 paper+jump-damping");
        assert_eq!(r.stem(), "k3-paper+jump-damping");
    }

    #[test]
    fn each_fix_switches_its_own_option() {
        let paper = Reading::new(2, Fixes::NONE);
        assert_eq!(paper.area(), AreaForm::Symmetric);
        assert_eq!(paper.face_gradient(), FaceGradient::Fit);
        assert_eq!(paper.riemann(), RiemannSolver::Rusanov);
        assert_eq!(paper.wall_ghosts(), NoSlipGhosts::Odd);
        assert_eq!(paper.jump_damping(0.5), 0.0);
        let all = Fix::ALL
            .into_iter()
            .fold(Fixes::NONE, |fixes, f| fixes.with(f));
        let fixed = Reading::new(2, all);
        assert_eq!(fixed.area(), AreaForm::Strong);
        assert_eq!(fixed.face_gradient(), FaceGradient::Corrected);
        assert_eq!(fixed.riemann(), RiemannSolver::RusanovLowMach);
        assert_eq!(fixed.wall_ghosts(), NoSlipGhosts::Taylor);
        assert_eq!(fixed.jump_damping(0.5), 0.5);
        assert_eq!(all.set(Fix::LowMach, false), Fixes::FIXES);
        let ablation = ablation(3);
        assert_eq!(ablation.len(), 1 + Fix::ALL.len());
        assert!(ablation.iter().all(|r| r.degree == 3));
    }
}
