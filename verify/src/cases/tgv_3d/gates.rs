//! Every criterion of tgv-3d on one page: conservation and monotonic decay
//! for every run; the default reading against the paper's k = 2 and the
//! low-Mach k = 2; convergence from the coarsest to the finest resolution.

use super::super::history;
use super::super::readings::{Fix, Reading};
use super::dns::DnsValues;
use super::plan::{Flow, Plan, DEFAULT};
use super::run::Run;
use crate::harness::{Criterion, Gate};

/// Largest rise of Ek between samples over Ek(0): the decay is monotonic.
pub const ENERGY_RISE: f64 = 1e-6;
/// Relative drift of total mass and energy: round-off on a periodic lattice.
const DRIFT: f64 = 1e-12;

pub fn gates(plan: &Plan, runs: &[Run], dns: &DnsValues) -> Vec<Gate> {
    let mut gates: Vec<Gate> = runs.iter().flat_map(run_gates).collect();
    if plan.is_default() {
        gates.extend(default_gates(plan, runs));
    }
    gates.extend(convergence_gates(plan, runs, dns));
    gates
}

fn run_gates(r: &Run) -> Vec<Gate> {
    let name = format!("{} {}³", r.label(), r.n);
    history::decay_gates(&name, &r.samples, ENERGY_RISE, DRIFT)
}

/// The run of `reading`, `flow` and `n`, if the plan ran it.
pub fn find(runs: &[Run], reading: Reading, flow: Flow, n: usize) -> Option<&Run> {
    runs.iter()
        .find(|r| r.variant.reading == reading && r.is_flow(flow) && r.n == n)
}

/// The inviscid vortex loses less energy with the default reading than with
/// the paper's k = 2, and keeps at least as much as with low-Mach k = 2.
fn default_gates(plan: &Plan, runs: &[Run]) -> Vec<Gate> {
    let mut gates = Vec::new();
    for &n in &plan.levels {
        let Some(d) = find(runs, DEFAULT, Flow::Inviscid, n) else {
            continue;
        };
        for fix in [Fix::None, Fix::LowMach] {
            let Some(other) = find(runs, Reading::new(2, fix), Flow::Inviscid, n) else {
                continue;
            };
            let (name, measured) = if fix == Fix::None {
                (
                    "Ek loss",
                    (1.0 - d.final_energy_ratio()) / (1.0 - other.final_energy_ratio()),
                )
            } else {
                (
                    "Ek kept",
                    d.final_energy_ratio() / other.final_energy_ratio(),
                )
            };
            let criterion = if fix == Fix::None {
                Criterion::AtMost(1.0)
            } else {
                Criterion::AtLeast(1.0)
            };
            gates.push(Gate::new(
                format!(
                    "inviscid {n}³: {name} at t = {}, {} / {}",
                    plan.t_end, d.reading, other.reading
                ),
                measured,
                criterion,
            ));
        }
    }
    gates
}

/// From the coarsest to the finest resolution, for every reading: the
/// Re = 1600 peak-dissipation error and the inviscid Ek loss do not grow.
fn convergence_gates(plan: &Plan, runs: &[Run], dns: &DnsValues) -> Vec<Gate> {
    let reaches_peak = plan.t_end >= super::plan::T_END - 1e-9;
    let (Some(&coarse), Some(&fine)) = (plan.levels.first(), plan.levels.last()) else {
        return Vec::new();
    };
    if !reaches_peak || coarse == fine {
        return Vec::new();
    }
    let mut gates = Vec::new();
    for &reading in &plan.readings {
        let pair = |flow| {
            Some((
                find(runs, reading, flow, coarse)?,
                find(runs, reading, flow, fine)?,
            ))
        };
        if let Some((c, f)) = pair(Flow::Re1600) {
            let err = |r: &Run| (r.peak_dissipation().1 / dns.peak - 1.0).abs();
            gates.push(Gate::new(
                format!(
                    "Re = 1600, {}: peak-dissipation error {fine}³ / {coarse}³",
                    c.reading
                ),
                err(f) / err(c),
                Criterion::AtMost(1.0),
            ));
        }
        if let Some((c, f)) = pair(Flow::Inviscid) {
            gates.push(Gate::new(
                format!(
                    "inviscid, {}: Ek loss at t = {}, {fine}³ / {coarse}³",
                    c.reading, plan.t_end
                ),
                (1.0 - f.final_energy_ratio()) / (1.0 - c.final_energy_ratio()),
                Criterion::AtMost(1.0),
            ));
        }
    }
    gates
}
