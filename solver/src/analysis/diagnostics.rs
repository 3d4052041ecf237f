//! Diagnostics of a flow state: conserved totals, extremes, and error norms.

use crate::cloud::Cloud;
use crate::physics::{IdealGas, State};

/// Totals over the cloud, sums in particle order (deterministic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Totals<const D: usize> {
    /// `sum_i V_i rho_i`.
    pub mass: f64,
    /// `sum_i V_i rho_i u_i`.
    pub momentum: [f64; D],
    /// `sum_i V_i rho_i E_i`.
    pub energy: f64,
    /// `sum_i V_i`.
    pub volume: f64,
}

/// Extremes of the flow state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    pub min_density: f64,
    pub min_pressure: f64,
    pub max_mach: f64,
}

/// Totals of mass, momentum, energy and volume.
pub fn totals<const D: usize>(cloud: &Cloud<D>, states: &[State<D>]) -> Totals<D> {
    let mut t = Totals {
        mass: 0.0,
        momentum: [0.0; D],
        energy: 0.0,
        volume: 0.0,
    };
    for (u, v) in states.iter().zip(&cloud.volume) {
        t.mass += v * u.rho;
        for d in 0..D {
            t.momentum[d] += v * u.mom[d];
        }
        t.energy += v * u.energy;
        t.volume += v;
    }
    t
}

/// Minimum density and pressure, maximum Mach number.
pub fn extremes<const D: usize>(gas: &IdealGas, states: &[State<D>]) -> Extremes {
    let mut e = Extremes {
        min_density: f64::INFINITY,
        min_pressure: f64::INFINITY,
        max_mach: 0.0,
    };
    for u in states {
        let p = gas.primitive(u);
        e.min_density = e.min_density.min(p.rho);
        e.min_pressure = e.min_pressure.min(p.p);
        let speed = p.u.iter().map(|v| v * v).sum::<f64>().sqrt();
        e.max_mach = e.max_mach.max(speed / gas.sound_speed(&p));
    }
    e
}

/// The L2^N norm `sqrt(mean_i e_i²)` of per-particle errors.
pub fn l2_norm(errors: impl IntoIterator<Item = f64>) -> f64 {
    let (sum, n) = errors
        .into_iter()
        .fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
    (sum / n.max(1) as f64).sqrt()
}
