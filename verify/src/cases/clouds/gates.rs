//! Every criterion of clouds, on one page:
//!
//! - the default scheme on every irregular cloud: its L2(rho) at the finest
//!   level over the lattice's at most [`MAX_LATTICE_RATIO`], and from
//!   [`ORDER_FROM`]² on its order on the two finest levels at least
//!   [`MIN_ORDER`];
//! - no run of the default scheme blows up (at most [`MAX_DEFAULT_FAILURES`]);
//! - the conservative area's largest relative drift of mass, momentum or
//!   energy over every run at most [`MAX_CONSERVATIVE_DRIFT`] (a run that
//!   stopped fails it);
//! - the stability audit: per table, the default reading's largest growth
//!   rate at most [`MAX_GROWTH_RATE`].

use super::audit::AuditTable;
use super::plan::{CloudKind, Key, Reading};
use super::run::{errors, Run};
use crate::cases::vortex::L;
use crate::convergence::convergence;
use crate::harness::{Criterion, Gate};
use sphmls::AreaForm;

/// Largest error of an irregular cloud over the lattice's, at the finest level.
const MAX_LATTICE_RATIO: f64 = 1.5;
/// Least order of an irregular cloud on the two finest levels (second order).
const MIN_ORDER: f64 = 1.8;
/// The finest level from which the order is gated: 16² to 32² is short of the
/// asymptotic range (the lattice's own order there is 1.1).
const ORDER_FROM: usize = 64;
/// Most runs of the default scheme that may blow up.
const MAX_DEFAULT_FAILURES: f64 = 0.0;
/// Largest relative drift of the conservative area.
const MAX_CONSERVATIVE_DRIFT: f64 = 1e-12;
/// Largest growth rate per unit time of the default reading in the audit.
const MAX_GROWTH_RATE: f64 = 1e-3;

/// The gates of the runs `results` at `levels` and of the stability `audit`.
pub(super) fn gates(levels: &[usize], results: &[(Key, Run)], audit: &[AuditTable]) -> Vec<Gate> {
    let mut gates = accuracy_gates(levels, results);
    gates.extend(robustness_gates(results));
    gates.extend(audit_gates(audit));
    gates
}

/// Per irregular cloud, the default scheme's error against the lattice's at
/// the finest level and its order on the two finest levels.
fn accuracy_gates(levels: &[usize], results: &[(Key, Run)]) -> Vec<Gate> {
    let h: Vec<f64> = levels.iter().map(|&n| L / n as f64).collect();
    let finest = *levels.last().unwrap_or(&0);
    let lattice = errors(levels, results, Reading::DEFAULT, CloudKind::Jittered(0.0));
    let mut gates = Vec::new();
    for kind in CloudKind::RUN {
        if kind == CloudKind::Jittered(0.0) {
            continue;
        }
        let e = errors(levels, results, Reading::DEFAULT, kind);
        let conv = convergence(&h, &e, 2);
        let ratio =
            e.last().copied().unwrap_or(f64::NAN) / lattice.last().copied().unwrap_or(f64::NAN);
        gates.push(Gate::new(
            format!(
                "default, {}: error at {finest}² over the lattice's",
                kind.label()
            ),
            ratio,
            Criterion::AtMost(MAX_LATTICE_RATIO),
        ));
        if finest >= ORDER_FROM {
            gates.push(Gate::new(
                format!("default, {}: order on the two finest levels", kind.label()),
                conv.eoc.last().copied().unwrap_or(f64::NAN),
                Criterion::AtLeast(MIN_ORDER),
            ));
        }
    }
    gates
}

/// Gates on the runs of the default scheme that blew up and on the conservative area's drift.
fn robustness_gates(results: &[(Key, Run)]) -> Vec<Gate> {
    let default_failures = results
        .iter()
        .filter(|((reading, ..), r)| *reading == Reading::DEFAULT && r.failure.is_some())
        .count();
    let failures = Gate::new(
        "runs of the default scheme that blew up",
        default_failures as f64,
        Criterion::AtMost(MAX_DEFAULT_FAILURES),
    );
    // NaN (a run that stopped) fails the gate.
    let conservative_drift = results
        .iter()
        .filter(|((reading, ..), _)| reading.area == AreaForm::Conservative)
        .map(|(_, r)| r.drift)
        .fold(0.0_f64, |m, d| {
            if m.is_nan() || d.is_nan() {
                f64::NAN
            } else {
                m.max(d)
            }
        });
    let drift = Gate::new(
        "conservative area: largest relative drift of mass, momentum or energy, every run",
        conservative_drift,
        Criterion::AtMost(MAX_CONSERVATIVE_DRIFT),
    );
    vec![failures, drift]
}

/// Per audit table, the default reading's largest growth rate.
fn audit_gates(audit: &[AuditTable]) -> Vec<Gate> {
    audit
        .iter()
        .filter_map(|table| {
            let (_, rates) = table.rows.iter().find(|(r, _)| *r == Reading::DEFAULT)?;
            Some(Gate::new(
                format!("default: largest growth rate, {}", table.title),
                rates.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                Criterion::AtMost(MAX_GROWTH_RATE),
            ))
        })
        .collect()
}
