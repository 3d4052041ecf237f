//! Every criterion of hit on one page: the initial conditions of eqs.
//! (27)-(31) per resolution; monotonic decay, no spectral pile-up and
//! conservation per run; the Ek loss falling from the coarsest to the
//! finest resolution per reading.

use super::super::history;
use super::plan::Plan;
use super::run::Run;
use super::setup::{CHI, MT0, RHO_VARIANCE, T_VARIANCE};
use crate::harness::{Criterion, Gate};

/// Tolerance of the initial statistics against their targets.
const INITIAL_RELATIVE: f64 = 0.02;
/// Largest rise of Ek between samples over Ek(0): the decay is monotonic.
const ENERGY_RISE: f64 = 1e-6;
/// Largest E(k+1)/E(k) over the upper shells: no pile-up.
const PILE_UP: f64 = 1.0;
/// Relative drift of total mass and energy: round-off on a periodic lattice.
const DRIFT: f64 = 1e-12;

pub fn gates(plan: &Plan, runs: &[Run]) -> Vec<Gate> {
    let mut gates = initial_gates(runs);
    gates.extend(runs.iter().flat_map(run_gates));
    gates.extend(convergence_gates(plan, runs));
    gates
}

/// The first run of each resolution: its initial state has the prescribed
/// statistics (the same for every reading).
pub fn first_per_resolution(runs: &[Run]) -> Vec<&Run> {
    let mut first: Vec<&Run> = Vec::new();
    for r in runs {
        if !first.iter().any(|f| f.variant.n == r.variant.n) {
            first.push(r);
        }
    }
    first
}

fn initial_gates(runs: &[Run]) -> Vec<Gate> {
    let mut gates = Vec::new();
    for r in first_per_resolution(runs) {
        let s = &r.samples[0].stats;
        for (what, measured, expected) in [
            ("M_t0", s.turbulent_mach, MT0),
            ("dilatational energy fraction", r.initial_dilatational, CHI),
            ("rho'_rms / <rho>", s.density_rms, RHO_VARIANCE.sqrt()),
            ("T'_rms / <T>", s.temperature_rms, T_VARIANCE.sqrt()),
        ] {
            gates.push(Gate::new(
                format!("{}³ initial {what}", r.variant.n),
                measured,
                Criterion::WithinRelative {
                    expected,
                    relative: INITIAL_RELATIVE,
                },
            ));
        }
    }
    gates
}

fn run_gates(r: &Run) -> Vec<Gate> {
    let name = r.label();
    let mut gates = history::decay_gates(&name, &r.samples, ENERGY_RISE, DRIFT);
    gates.push(Gate::new(
        format!(
            "{name}: largest E(k+1)/E(k), k0 <= k < N/2, at t/tau = {:.3} (no pile-up)",
            r.spectrum.0
        ),
        r.pile_up(),
        Criterion::AtMost(PILE_UP),
    ));
    gates
}

fn convergence_gates(plan: &Plan, runs: &[Run]) -> Vec<Gate> {
    let (Some(&coarse), Some(&fine)) = (plan.levels.first(), plan.levels.last()) else {
        return Vec::new();
    };
    if coarse == fine {
        return Vec::new();
    }
    let find = |reading, n| {
        runs.iter()
            .find(|r| r.variant.reading == reading && r.variant.n == n)
    };
    plan.readings
        .iter()
        .filter_map(|&reading| {
            let (c, f) = (find(reading, coarse)?, find(reading, fine)?);
            Some(Gate::new(
                format!("{}: Ek loss at the end, {fine}³ / {coarse}³", c.reading),
                (1.0 - f.final_energy_ratio()) / (1.0 - c.final_energy_ratio()),
                Criterion::AtMost(1.0),
            ))
        })
        .collect()
}
