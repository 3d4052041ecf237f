//! Every criterion of walls, on one page:
//!
//! - per start-up flow (Couette, Poiseuille) and flux: the fitted order of the
//!   L2 velocity error over all levels (two or more levels) and its order on
//!   the finest pair (three or more), each at least [`MIN_ORDER`];
//! - the steady Couette profile after `HOLD_STEPS` steps: max |u - U y/H| / U
//!   and max |v| / U at most [`EXACT`];
//! - a uniform inviscid stream between slip walls, and between a slip wall
//!   and a far field: the largest relative change at most [`EXACT`].

use super::plan::{Plan, HOLD_STEPS};
use super::run::Results;
use crate::convergence::convergence;
use crate::harness::{Criterion, Gate};

/// Least order of the L2 velocity error (the scheme is second order).
const MIN_ORDER: f64 = 1.8;
/// Largest deviation of a state the scheme reproduces exactly (round-off).
const EXACT: f64 = 1e-12;

/// The gates of the runs `results` of `plan`.
pub fn gates(plan: &Plan, results: &Results) -> Vec<Gate> {
    let mut gates = order_gates(plan, results);
    let (du, dv) = results.steady;
    gates.push(Gate::new(
        format!("steady Couette: max |u - U y/H| / U after {HOLD_STEPS} steps"),
        du,
        Criterion::AtMost(EXACT),
    ));
    gates.push(Gate::new(
        format!("steady Couette: max |v| / U after {HOLD_STEPS} steps"),
        dv,
        Criterion::AtMost(EXACT),
    ));
    gates.push(Gate::new(
        "uniform flow between slip walls: max relative change",
        results.slip[0],
        Criterion::AtMost(EXACT),
    ));
    gates.push(Gate::new(
        "uniform flow, slip wall and far field: max relative change",
        results.slip[1],
        Criterion::AtMost(EXACT),
    ));
    gates
}

/// The order gates of the start-up flows, per flow and flux.
fn order_gates(plan: &Plan, results: &Results) -> Vec<Gate> {
    let levels = plan.levels.len();
    let h = plan.spacings();
    let mut gates = Vec::new();
    for (flow, variants) in &results.flows {
        for (riemann, rs) in variants {
            let label = format!("{}, {}", flow.name(), riemann.label());
            let l2: Vec<f64> = rs.iter().map(|r| r.l2).collect();
            let c = convergence(&h, &l2, levels);
            if levels >= 2 {
                gates.push(Gate::new(
                    format!("{label}: fitted order of the L2 velocity error"),
                    c.fitted,
                    Criterion::AtLeast(MIN_ORDER),
                ));
            }
            if levels > 2 {
                gates.push(Gate::new(
                    format!("{label}: order of the L2 velocity error, finest pair"),
                    c.eoc.last().copied().unwrap_or(f64::NAN),
                    Criterion::AtLeast(MIN_ORDER),
                ));
            }
        }
    }
    gates
}
