//! Every criterion of vortex, on one page:
//!
//! - quick size: the Eulerian symmetric-area L2(rho) at 32², stationary and
//!   convected, at most [`NUMPY_FACTOR`] times the NumPy check of the same
//!   scheme (default settings only);
//! - small and paper sizes: the Eulerian symmetric-area order between the two
//!   finest levels, stationary and convected, at least [`MIN_ORDER`];
//! - the convected Eulerian L2(rho) at 64² at most [`CONVECTED_64`] (default
//!   settings only);
//! - the strong area on the jittered cloud: its error over the lattice's at
//!   32² and 64² at most [`MAX_JITTER_RATIO`].
//!
//! A configuration that `ale` or `area` left out has no errors and no gates.

use super::analysis::{finest_order, Results};
use super::plan::{Config, Plan};
use crate::harness::{Criterion, Gate, Size};
use sphmls::AreaForm;

/// NumPy check of the same scheme at 32², stationary vortex.
const NUMPY_STATIONARY: f64 = 1.5e-2;
/// NumPy check of the same scheme at 32², convected vortex.
const NUMPY_CONVECTED: f64 = 2.5e-2;
/// Margin of the quick gates over the NumPy check.
const NUMPY_FACTOR: f64 = 1.5;
/// Least Eulerian order on the two finest levels (the scheme is second order).
const MIN_ORDER: f64 = 1.8;
/// Largest convected Eulerian L2(rho) at 64².
const CONVECTED_64: f64 = 1e-2;
/// Largest jittered / lattice error of the strong area.
const MAX_JITTER_RATIO: f64 = 1.5;
/// The resolutions of the jitter gates.
const JITTER_LEVELS: [usize; 2] = [32, 64];

/// The gates of `results` of `plan` at size `size`.
pub fn gates(plan: &Plan, size: Size, results: &Results) -> Vec<Gate> {
    let mut gates = eulerian_gates(plan, size, results);
    gates.extend(jitter_gates(results));
    gates
}

/// The Eulerian symmetric-area gates: the error at 32² (quick) or the order
/// (larger sizes), then the convected error at 64².
fn eulerian_gates(plan: &Plan, size: Size, results: &Results) -> Vec<Gate> {
    let h = results.spacings();
    let mut gates = Vec::new();
    // Gates on absolute errors hold for the default t_end and CFL at the
    // resolution they name; order gates need two levels.
    let at = |n: usize| results.level(n).filter(|_| plan.is_default());
    for convected in [false, true] {
        let e = results.errors(Config::eulerian(convected));
        if e.is_empty() {
            continue;
        }
        let name = if convected { "convected" } else { "stationary" };
        if size == Size::Quick {
            let reference = if convected {
                NUMPY_CONVECTED
            } else {
                NUMPY_STATIONARY
            };
            if let Some(k) = at(32) {
                gates.push(Gate::new(
                    format!(
                        "Eulerian {name} L2(rho) at 32² (NumPy check {reference:.1e}, x{NUMPY_FACTOR})"
                    ),
                    e[k],
                    Criterion::AtMost(NUMPY_FACTOR * reference),
                ));
            }
        } else if results.levels.len() >= 2 {
            gates.push(Gate::new(
                format!("Eulerian {name} order, two finest levels"),
                finest_order(&h, &e),
                Criterion::AtLeast(MIN_ORDER),
            ));
        }
    }
    let convected = Config::eulerian(true);
    if let (Some(k), Some(_)) = (at(64), results.find(convected).first()) {
        gates.push(Gate::new(
            "convected Eulerian L2(rho) at 64²",
            results.errors(convected)[k],
            Criterion::AtMost(CONVECTED_64),
        ));
    }
    gates
}

/// The strong area's jittered / lattice error ratios of the stationary
/// Eulerian vortex at [`JITTER_LEVELS`].
fn jitter_gates(results: &Results) -> Vec<Gate> {
    let area = AreaForm::Strong;
    let lattice = results.errors(Config::lattice(false, false, area));
    let jittered = results.errors(Config {
        jittered: true,
        ..Config::lattice(false, false, area)
    });
    if lattice.is_empty() || jittered.is_empty() {
        return Vec::new();
    }
    results
        .levels
        .iter()
        .enumerate()
        .filter(|(_, n)| JITTER_LEVELS.contains(n))
        .map(|(k, &n)| {
            Gate::new(
                format!("strong area, jittered / lattice error at {n}²"),
                jittered[k] / lattice[k],
                Criterion::AtMost(MAX_JITTER_RATIO),
            )
        })
        .collect()
}
