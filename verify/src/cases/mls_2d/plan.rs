//! The plan of `mls-2d`: resolutions, the quantities of the convergence
//! study, and the cost model of its estimate.

use super::super::mls_accuracy::{Quantity, QuantitySpec};
use crate::harness::Size;

/// Wall time of the small size with 2 threads on this 2-core machine:
/// the unit of [`Mls2d::estimated_seconds`].
pub(super) const SMALL_SECONDS_2_THREADS: f64 = 13.9;

/// Particles of the convergence study, over its levels and configurations.
pub(super) fn work(levels: &[usize], degrees: &[usize], sigmas: &[f64]) -> f64 {
    let particles: f64 = levels.iter().map(|&n| (n * n) as f64).sum();
    particles * (degrees.len() * sigmas.len()) as f64
}

pub(super) fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![32, 64, 128],
        Size::Small | Size::Paper => vec![32, 64, 128, 256],
    }
}

pub(super) fn midpoint_quantities() -> Vec<QuantitySpec<2>> {
    vec![
        QuantitySpec {
            name: "u",
            quantity: Quantity::derivative(0),
            order: 0,
            min_degree: 1,
        },
        QuantitySpec {
            name: "grad u",
            quantity: Quantity::Gradient,
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "laplacian u",
            quantity: Quantity::laplacian(),
            order: 2,
            min_degree: 2,
        },
    ]
}

pub(super) fn particle_quantities() -> Vec<QuantitySpec<2>> {
    vec![
        QuantitySpec {
            name: "grad u",
            quantity: Quantity::Gradient,
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "laplacian u",
            quantity: Quantity::laplacian(),
            order: 2,
            min_degree: 2,
        },
        QuantitySpec {
            name: "u_xxx",
            quantity: Quantity::derivative(3),
            order: 3,
            min_degree: 3,
        },
    ]
}

/// Particle spacing at `n` particles per axis on [0, 4]².
pub(super) fn spacing(n: usize) -> f64 {
    4.0 / n as f64
}
