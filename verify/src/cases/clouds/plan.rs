//! The plan of `clouds`: its constants, the clouds and readings it runs, and
//! the list of runs.

use crate::cases::common::Scheme;
use crate::harness::Size;
use crate::problem::CloudSpec;
use sphmls::{AreaForm, JumpResidual, SchemeOptions};

pub(super) const T_END: f64 = 5.0;
pub(super) const CFL: f64 = 0.4;
pub(super) const SIGMA: f64 = 1.5;
const SEED: u64 = 4242;
/// Jump damping of the schemes run with it (the cylinders' value).
pub(super) const DAMPING: f64 = 0.5;
/// Sweeps of the relaxed random cloud's repulsion.
pub(super) const SWEEPS: usize = 40;

/// A cloud of the runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum CloudKind {
    Jittered(f64),
    Relaxed,
}

impl CloudKind {
    pub const RUN: [Self; 5] = [
        Self::Jittered(0.0),
        Self::Jittered(0.25),
        Self::Jittered(0.35),
        Self::Jittered(0.5),
        Self::Relaxed,
    ];

    pub fn label(self) -> String {
        match self {
            Self::Jittered(0.0) => "lattice".into(),
            Self::Jittered(a) => format!("jittered +-{a} dx"),
            Self::Relaxed => "relaxed random".into(),
        }
    }

    /// The cloud of `n` particles per axis, seeded by n.
    pub fn spec(self, n: usize) -> CloudSpec<2> {
        let seed = SEED + n as u64;
        match self {
            Self::Jittered(amplitude) => CloudSpec::Jittered {
                n: [n, n],
                amplitude,
                seed,
            },
            Self::Relaxed => CloudSpec::BlueNoise {
                n: [n, n],
                sweeps: SWEEPS,
                seed,
            },
        }
    }
}

/// A scheme of the comparison: an area form and a jump damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Reading {
    pub area: AreaForm,
    pub damping: f64,
    pub residual: JumpResidual,
}

impl Reading {
    /// The default on irregular clouds: stable and second order with either
    /// degree, not conservative.
    pub const DEFAULT: Self = Self {
        area: AreaForm::Strong,
        damping: DAMPING,
        residual: JumpResidual::Hermite,
    };
    pub const PAPER: Self = Self {
        area: AreaForm::Symmetric,
        damping: 0.0,
        residual: JumpResidual::Midpoint,
    };
    pub const CONSERVATIVE: Self = Self {
        area: AreaForm::Conservative,
        damping: DAMPING,
        residual: JumpResidual::Hermite,
    };

    /// `paper` with no switch on, else its switches (see [`sphmls::Reading`]).
    pub fn label(self) -> String {
        let switches = self.options(&Scheme::defaults(SIGMA)).reading().switches;
        if switches.is_empty() {
            "paper".into()
        } else {
            switches.join(" + ")
        }
    }

    pub fn options(self, scheme: &Scheme) -> SchemeOptions {
        self.apply(scheme.options(self.area))
    }

    /// `base` with this reading's area and damping.
    pub fn apply(self, base: SchemeOptions) -> SchemeOptions {
        SchemeOptions {
            area: self.area,
            jump_damping: self.damping,
            jump_residual: self.residual,
            ..base
        }
    }
}

pub(super) fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![16, 32],
        Size::Small => vec![32, 64, 128],
        Size::Paper => vec![32, 64, 128, 256],
    }
}

/// A run: its reading, cloud, resolution and whether it is Lagrangian.
pub(super) type Key = (Reading, CloudKind, usize, bool);

/// Every run of `levels`: the default scheme on every cloud at every level,
/// the paper's reading and the conservative area on two clouds below the
/// finest level, and the Lagrangian runs on the lattice below the finest level.
pub(super) fn runs(levels: &[usize]) -> Vec<Key> {
    let coarse = &levels[..levels.len() - 1];
    let mut runs = Vec::new();
    for kind in CloudKind::RUN {
        for &n in levels {
            runs.push((Reading::DEFAULT, kind, n, false));
        }
    }
    for kind in [CloudKind::Jittered(0.35), CloudKind::Relaxed] {
        for reading in [Reading::PAPER, Reading::CONSERVATIVE] {
            for &n in coarse {
                runs.push((reading, kind, n, false));
            }
        }
    }
    for reading in [Reading::DEFAULT, Reading::PAPER, Reading::CONSERVATIVE] {
        for &n in coarse {
            runs.push((reading, CloudKind::Jittered(0.0), n, true));
        }
    }
    runs
}
