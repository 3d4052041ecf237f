//! Every criterion of tgv-2d, on one page. The gates hold for the default
//! physics and scheme settings with every transport and reading of the size.

use super::plan::{size_readings, Fix, Plan, Reading, Variant, DEFAULT, MATCH_PERCENT};
use super::run::Run;
use crate::harness::{Criterion, Gate, Size};

/// The paper's resolution, which the gates read (2 500 particles).
pub const MAIN: usize = 50;
/// Small size: |Ek error| of the default reading at t = 1, 50² (%).
const SMALL_ENERGY_PERCENT: f64 = 2.0;
/// Lagrangian runs: the closest pair over the mean spacing, 50².
const MIN_DISTANCE: f64 = 0.5;

/// The gates of the runs `runs` of `plan` at size `size`; none where the plan
/// changed the physics, the scheme, the transports or the size's readings.
pub fn gates(plan: &Plan, size: Size, runs: &[(Variant, String, Vec<Run>)]) -> Vec<Gate> {
    let gated =
        plan.is_default() && plan.lagrangian.is_none() && plan.readings == size_readings(size);
    if !gated {
        return Vec::new();
    }
    let mut gates = Vec::new();
    for (v, label, rs) in runs {
        if size == Size::Quick {
            if v.reading == DEFAULT {
                gates.push(beats_the_paper(plan, runs, v, label));
            }
            continue;
        }
        let Some(r) = rs.iter().find(|r| r.n == MAIN) else {
            continue;
        };
        if v.reading == DEFAULT {
            gates.push(match size {
                Size::Paper => Gate::new(
                    format!(
                        "{label}: max |Ek error| over t in [0, {}], {MAIN}² (%)",
                        plan.t_end
                    ),
                    100.0 * r.max_energy_error(),
                    Criterion::AtMost(MATCH_PERCENT),
                ),
                _ => Gate::new(
                    format!("{label}: |Ek error| at t = {}, {MAIN}² (%)", plan.t_end),
                    100.0 * r.energy_error(plan.t_end).abs(),
                    Criterion::AtMost(SMALL_ENERGY_PERCENT),
                ),
            });
            if let [.., coarse, fine] = rs.as_slice() {
                gates.push(Gate::new(
                    format!("{label}: Ek error ratio {}²/{}² at t = 1", fine.n, coarse.n),
                    fine.energy_error(1.0).abs() / coarse.energy_error(1.0).abs(),
                    Criterion::AtMost(1.0),
                ));
            }
        }
        if v.lagrangian {
            gates.push(Gate::new(
                format!("{label}: min neighbour distance / spacing, {MAIN}²"),
                r.min_distance(),
                Criterion::AtLeast(MIN_DISTANCE),
            ));
        }
    }
    gates
}

/// Quick size: the default reading's |Ek error| at the end over the paper
/// reading's (k = 2), same transport: the fixes must beat the paper's scheme.
fn beats_the_paper(
    plan: &Plan,
    runs: &[(Variant, String, Vec<Run>)],
    v: &Variant,
    label: &str,
) -> Gate {
    let paper = Reading {
        degree: 2,
        fix: Fix::None,
    };
    let error = |reading: Reading| {
        runs.iter()
            .find(|(w, _, _)| w.lagrangian == v.lagrangian && w.reading == reading)
            .and_then(|(_, _, rs)| rs.last())
            .map_or(f64::NAN, |r| r.energy_error(plan.t_end).abs())
    };
    Gate::new(
        format!(
            "{label}: |Ek error| over paper (k = 2)'s at t = {}",
            plan.t_end
        ),
        error(DEFAULT) / error(paper),
        Criterion::AtMost(1.0),
    )
}
