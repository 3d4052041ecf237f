//! Every criterion of mls-2d, on one page:
//!
//! - per quantity, degree k, cloud and sigma of the convergence study: the
//!   least-squares order over all levels at least the expected k + 1 - r (r
//!   the derivative order) less [`ORDER_MARGIN`];
//! - per degree and cloud, when the study runs both sigmas: the midpoint
//!   reconstruction of u at sigma = 1.5 more accurate than at sigma = 2.0 at
//!   every resolution (the paper's statement).
//!
//! The gates are built by the shared builders of
//! [`mls_accuracy`](super::super::mls_accuracy), also mls-1d's.

use super::super::mls_accuracy::{order_gates, sigma_gates, Curve};
use super::plan::spacing;
use crate::harness::Gate;

/// Margin around the expected order k + 1 - r: below `expected - ORDER_MARGIN`
/// a gate fails, above `expected + ORDER_MARGIN` the report marks the order
/// superconvergent.
pub(super) const ORDER_MARGIN: f64 = 0.3;

/// The gates of the convergence study's `curves` at `levels`.
pub(super) fn gates(curves: &[Curve], levels: &[usize]) -> Vec<Gate> {
    let h: Vec<f64> = levels.iter().map(|&n| spacing(n)).collect();
    let mut gates = order_gates(curves, &h, ORDER_MARGIN);
    gates.extend(sigma_gates(curves, levels));
    gates
}
