//! Every criterion of mls-1d, on one page:
//!
//! - per quantity, degree k, cloud and sigma of the convergence study: the
//!   least-squares order over all levels at least the expected k + 1 - r (r
//!   the derivative order) less [`ORDER_MARGIN`];
//! - per degree and cloud, when the study runs both sigmas: the midpoint
//!   reconstruction of u at sigma = 1.5 more accurate than at sigma = 2.0 at
//!   every resolution (the paper's statement);
//! - the smallest working sigma on a random cloud, the largest of the main
//!   seed's and the threshold seeds', at most [`MAX_WORKING_SIGMA`] (the paper
//!   reads 1.37).
//!
//! The order and sigma gates are built by the shared builders of
//! [`mls_accuracy`](super::super::mls_accuracy), also mls-2d's.

use super::super::mls_accuracy::{order_gates, sigma_gates, Curve};
use super::plan::spacing;
use super::run::SigmaSweep;
use crate::harness::{Criterion, Gate};

/// Margin around the expected order k + 1 - r: below `expected - ORDER_MARGIN`
/// a gate fails, above `expected + ORDER_MARGIN` the report marks the order
/// superconvergent.
pub(super) const ORDER_MARGIN: f64 = 0.3;
/// Largest smallest working sigma on a random cloud: with +-V/2 jitter and
/// support 2h, sigma >= 1 guarantees three weighted points per particle, so
/// the threshold cannot exceed 1.
const MAX_WORKING_SIGMA: f64 = 1.0;

/// The gates of the convergence study's `curves` at `levels` and of the sigma `sweep`.
pub(super) fn gates(curves: &[Curve], levels: &[usize], sweep: &SigmaSweep) -> Vec<Gate> {
    let h: Vec<f64> = levels.iter().map(|&n| spacing(n)).collect();
    let mut gates = order_gates(curves, &h, ORDER_MARGIN);
    gates.extend(sigma_gates(curves, levels));
    gates.push(threshold_gate(sweep));
    gates
}

/// The smallest working sigma on a random cloud, over the main seed and the threshold seeds.
fn threshold_gate(sweep: &SigmaSweep) -> Gate {
    Gate::new(
        "smallest working sigma, random cloud (paper 1.37; at most 1 by construction)",
        sweep.spread.2.max(sweep.main),
        Criterion::AtMost(MAX_WORKING_SIGMA),
    )
}
