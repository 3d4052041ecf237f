//! One run of `clouds`: the convected or stationary vortex on one cloud with
//! one reading, its error, drift and closest pair.

use super::plan::{CloudKind, Key, Reading, CFL, T_END};
use crate::cases::common::Scheme;
use crate::cases::vortex::{exact, L};
use crate::drive::{CaseData, Driver, End, Outcome};
use crate::harness::Context;
use crate::problem::Problem;
use sphmls::diagnostics::{l2_norm, totals};
use sphmls::{Domain, IdealGas, Transport};

/// One run's outcome.
pub(super) struct Run {
    /// Why it stopped early, if it did.
    pub failure: Option<String>,
    pub error: f64,
    /// Largest relative drift of mass, momentum (over the mass) and energy.
    pub drift: f64,
    /// Smallest particle distance over dx seen during the run (Lagrangian).
    pub closest: f64,
}

pub(super) fn run_one(
    ctx: &Context,
    scheme: &Scheme,
    reading: Reading,
    cloud_kind: CloudKind,
    n: usize,
    lagrangian: bool,
) -> anyhow::Result<Run> {
    let gas = IdealGas::default();
    let u_inf = if lagrangian { [0.0, 0.0] } else { [2.0, 0.0] };
    let transport = if lagrangian {
        Transport::Lagrangian
    } else {
        Transport::Eulerian
    };
    let mut sim = Problem::new("clouds", Domain::periodic([0.0, 0.0], [L, L])?)
        .cloud(cloud_kind.spec(n))
        .sigma(scheme.sigma)
        .initial(move |x| exact(&gas, x, 0.0, u_inf))
        .scheme(reading.options(scheme))
        .transport(transport)
        .build()?;
    let start = totals(&sim.cloud, &sim.states);
    let motion = if lagrangian { "lagrangian" } else { "eulerian" };
    let stem = format!(
        "{}-{}-{}-{motion}-{n}",
        reading.area.name(),
        reading.damping,
        cloud_kind.label().replace([' ', '+'], "")
    );
    let label = format!(
        "clouds {stem} {} t_end={T_END} cfl={CFL}",
        scheme.describe()
    );
    let (mut driver, _) = Driver::start(ctx, "clouds", &stem, label, &mut sim, End::Time(T_END))?;
    let mut closest = f64::INFINITY;
    let outcome = driver.advance_observed(&mut sim, T_END, CFL, &CaseData::new, |sim| {
        if lagrangian && sim.steps % 10 == 0 {
            closest = closest.min(sim.cloud.closest_pair().unwrap_or(f64::NAN));
        }
    })?;
    if let Outcome::BlewUp(err) = outcome {
        return Ok(Run {
            failure: Some(format!("t = {:.3}: {err}", sim.time)),
            error: f64::NAN,
            drift: f64::NAN,
            closest,
        });
    }
    driver.finish(&sim, &CaseData::new())?;
    let end = totals(&sim.cloud, &sim.states);
    let error = l2_norm(
        sim.cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| u.rho - exact(&gas, x, T_END, u_inf).rho),
    );
    let drift = [
        (end.mass - start.mass) / start.mass,
        (end.momentum[0] - start.momentum[0]) / start.mass,
        (end.momentum[1] - start.momentum[1]) / start.mass,
        (end.energy - start.energy) / start.energy,
    ]
    .iter()
    .fold(0.0_f64, |m, d| m.max(d.abs()));
    Ok(Run {
        failure: None,
        error,
        drift,
        closest,
    })
}

/// The run of `key` in `results`, if it ran.
pub(super) fn find(results: &[(Key, Run)], key: Key) -> Option<&Run> {
    results.iter().find(|(k, _)| *k == key).map(|(_, r)| r)
}

/// The Eulerian errors of `reading` on `kind` at the `levels` that ran.
pub(super) fn errors(
    levels: &[usize],
    results: &[(Key, Run)],
    reading: Reading,
    kind: CloudKind,
) -> Vec<f64> {
    levels
        .iter()
        .filter_map(|&n| find(results, (reading, kind, n, false)).map(|r| r.error))
        .collect()
}
