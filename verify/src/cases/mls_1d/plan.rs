//! The plan of `mls-1d`: resolutions, the quantities of the convergence
//! study, the sigma sweep and the threshold search, and the study's
//! parameters (shared with `mls-2d`).

use super::super::mls_accuracy::{Quantity, QuantitySpec};
use crate::cases::params;
use crate::harness::{Context, ParamKind, ParamSpec, Size};

pub(super) fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![32, 64, 128],
        Size::Small => vec![32, 64, 128, 256],
        Size::Paper => vec![16, 32, 64, 128, 256, 512],
    }
}

/// Sigma step of the sweep on [1, 3] at N = 128, and of the threshold search.
pub(super) fn sweep_step(size: Size) -> f64 {
    match size {
        Size::Quick => 0.05,
        Size::Small | Size::Paper => 0.01,
    }
}

/// Number of random clouds (seeds) over which the smallest working sigma is searched.
pub(super) fn threshold_seeds(size: Size) -> u64 {
    match size {
        Size::Quick => 4,
        Size::Small => 50,
        Size::Paper => 200,
    }
}

pub(super) const SWEEP_N: usize = 128;

/// Wall time of the small size with 2 threads on this 2-core machine:
/// the unit of [`Mls1d::estimated_seconds`].
pub(super) const SMALL_SECONDS_2_THREADS: f64 = 0.94;

/// The parameters of the convergence study of mls-1d and mls-2d.
pub(crate) fn study_parameters() -> Vec<ParamSpec> {
    vec![
        ParamSpec {
            name: params::SIGMA.name(),
            help: "run the convergence study at this sigma only",
            kind: ParamKind::Float {
                default: 1.5,
                min: 0.1,
                max: 4.0,
            },
            unset: Some("the study runs sigma = 1.5 and 2.0"),
        },
        ParamSpec {
            name: params::DEGREE.name(),
            help: "basis degree of the convergence study",
            kind: ParamKind::Int {
                default: 2,
                min: 1,
                max: 3,
            },
            unset: Some("the study runs degrees 2 and 3"),
        },
    ]
}

/// The basis degrees and sigmas the convergence study runs: the `degree` and
/// `sigma` overrides, or k = 2, 3 and sigma = 1.5, 2.0.
pub(crate) fn study_configs(ctx: &Context) -> (Vec<usize>, Vec<f64>) {
    let degrees = ctx
        .get(&params::DEGREE)
        .map_or(vec![2, 3], |k| vec![k as usize]);
    let sigmas = ctx.get(&params::SIGMA).map_or(vec![1.5, 2.0], |s| vec![s]);
    (degrees, sigmas)
}

pub(super) fn midpoint_quantities() -> Vec<QuantitySpec<1>> {
    vec![
        QuantitySpec {
            name: "u",
            quantity: Quantity::derivative(0),
            order: 0,
            min_degree: 1,
        },
        QuantitySpec {
            name: "u'",
            quantity: Quantity::derivative(1),
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "u''",
            quantity: Quantity::derivative(2),
            order: 2,
            min_degree: 2,
        },
    ]
}

pub(super) fn particle_quantities() -> Vec<QuantitySpec<1>> {
    vec![
        QuantitySpec {
            name: "u'",
            quantity: Quantity::derivative(1),
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "u''",
            quantity: Quantity::derivative(2),
            order: 2,
            min_degree: 2,
        },
        QuantitySpec {
            name: "u'''",
            quantity: Quantity::derivative(3),
            order: 3,
            min_degree: 3,
        },
    ]
}

/// Particle spacing at `n` particles on [0, 4].
pub(super) fn spacing(n: usize) -> f64 {
    4.0 / n as f64
}
