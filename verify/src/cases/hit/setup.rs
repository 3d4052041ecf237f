//! The flow of the hit case: the gas, the scales of eqs. (27)-(31) and the
//! seeded random initial state.

use crate::problem::{CloudSpec, Problem};
use sphmls::turbulence::Lattice;
use sphmls::{Cloud, Domain, IdealGas, Primitive};
use std::f64::consts::PI;

/// Peak wavenumber of eq. (30).
pub const K0: f64 = 4.0;
/// Initial turbulent Mach number (eq. 27).
pub const MT0: f64 = 0.4;
/// Share of the initial kinetic energy in the dilatational velocity.
pub const CHI: f64 = 0.2;
/// Eq. (31): `rho'²/<rho>²` and `T'²/<T>²`.
pub const RHO_VARIANCE: f64 = 0.032;
pub const T_VARIANCE: f64 = 0.005;
/// Initial Taylor-microscale Reynolds number (eq. 28).
pub const RE_LAMBDA0: f64 = 2157.0;
/// Exponent of the power-law viscosity (DESIGN.md 1).
pub const MU_EXPONENT: f64 = 0.76;
pub const PRANDTL: f64 = 0.7;
pub const GAMMA: f64 = 1.4;

/// The gas: R = 1 / gamma, so that <c> is about 1 at <T> = 1.
pub fn gas() -> IdealGas {
    IdealGas {
        gamma: GAMMA,
        gas_constant: 1.0 / GAMMA,
    }
}

/// `lambda0 = 2 / k0`: the Taylor microscale `sqrt(5 int E / int k² E)` of eq. (30).
pub fn lambda0() -> f64 {
    2.0 / K0
}

/// `u_rms0 = M_t0 / sqrt 3` (eqs. 27, 29 with <c> = 1).
pub fn u_rms0() -> f64 {
    MT0 / 3f64.sqrt()
}

/// Eddy turnover time `tau = lambda0 / u_rms0`.
pub fn tau() -> f64 {
    lambda0() / u_rms0()
}

/// `mu0 = <rho> u_rms0 lambda0 / Re_lambda0` (eq. 28), at <T> = 1.
pub fn mu0() -> f64 {
    u_rms0() * lambda0() / RE_LAMBDA0
}

/// The flow at n³ particles with smoothing lengths `sigma V^(1/3)`, its
/// initial state the random fields of [`initial_field`].
pub fn problem(n: usize, sigma: f64, seed: u64) -> anyhow::Result<Problem<3>> {
    Ok(
        Problem::new("hit", Domain::periodic([0.0; 3], [2.0 * PI; 3])?)
            .cloud(CloudSpec::Lattice { n: [n; 3] })
            .sigma(sigma)
            .initial_field(move |cloud| initial_field(cloud, n, seed)),
    )
}

/// The initial state on the n³ lattice `cloud`: velocity, density and
/// temperature fields from independent seeds derived from `seed`.
pub fn initial_field(cloud: &Cloud<3>, n: usize, seed: u64) -> anyhow::Result<Vec<Primitive<3>>> {
    let lattice = Lattice::cube(cloud, n)?;
    let u = lattice.isotropic_velocity(K0, CHI, seed)?;
    let rho = lattice.isotropic_scalar(K0, seed.wrapping_add(1))?;
    let t = lattice.isotropic_scalar(K0, seed.wrapping_add(2))?;
    let gas = gas();
    let rho: Vec<f64> = rho.iter().map(|s| 1.0 + RHO_VARIANCE.sqrt() * s).collect();
    let t: Vec<f64> = t.iter().map(|s| 1.0 + T_VARIANCE.sqrt() * s).collect();
    if let Some(i) = (0..rho.len()).find(|&i| rho[i] <= 0.0 || t[i] <= 0.0) {
        anyhow::bail!("seed {seed}: the random fields give particle {i} a non-positive density or temperature");
    }
    // Scale the velocity (<|u|²> = 1) to M_t0 = sqrt(<|u|²>) / <c>.
    let mean_c = t
        .iter()
        .map(|t| (gas.gamma * gas.gas_constant * t).sqrt())
        .sum::<f64>()
        / t.len() as f64;
    let scale = MT0 * mean_c;
    Ok((0..cloud.len())
        .map(|i| Primitive {
            rho: rho[i],
            u: u[i].map(|c| c * scale),
            p: rho[i] * gas.gas_constant * t[i],
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cases::hit::plan::{SEED, SIGMA};
    use sphmls::turbulence::FlowStatistics;
    use sphmls::{Point, SchemeOptions, Simulation};

    /// The simulation at t = 0 of n³ particles and `seed`, in the case's gas.
    fn build(n: usize, seed: u64) -> Simulation<3> {
        let options = SchemeOptions {
            gas: gas(),
            ..SchemeOptions::default()
        };
        problem(n, SIGMA, seed)
            .unwrap()
            .scheme(options)
            .build()
            .unwrap()
    }

    /// The initial conditions: the spectrum shape of eq. (30) on every
    /// resolved shell, the dilatational fraction, M_t0 and the rms values of
    /// eq. (31), each within 2%.
    #[test]
    fn initial_conditions_have_the_prescribed_spectrum_and_fluctuations() {
        let n = 16;
        let sim = build(n, SEED);
        let lattice = Lattice::cube(&sim.cloud, n).unwrap();
        let velocity: Vec<Point<3>> = sim
            .states
            .iter()
            .map(|u| u.mom.map(|m| m / u.rho))
            .collect();
        let spectrum = lattice.spectrum(&velocity).unwrap();
        let shape = |k: f64| k.powi(4) * (-2.0 * (k / K0).powi(2)).exp();
        let peak = spectrum.energy[K0 as usize] / shape(K0);
        for k in 1..n / 2 {
            let ratio = spectrum.energy[k] / (peak * shape(k as f64));
            assert!((ratio - 1.0).abs() < 0.02, "shell {k}: {ratio}");
        }
        let chi = lattice.dilatational_fraction(&velocity).unwrap();
        assert!((chi / CHI - 1.0).abs() < 0.02, "{chi}");
        let s = FlowStatistics::of(&sim);
        assert!((s.turbulent_mach / MT0 - 1.0).abs() < 0.02, "{s:?}");
        assert!(
            (s.density_rms / RHO_VARIANCE.sqrt() - 1.0).abs() < 0.02,
            "{s:?}"
        );
        assert!(
            (s.temperature_rms / T_VARIANCE.sqrt() - 1.0).abs() < 0.02,
            "{s:?}"
        );
        // Seeded: the same seed gives the same state, another seed another one.
        assert_eq!(build(8, 5).states, build(8, 5).states);
        assert_ne!(build(8, 5).states, build(8, 6).states);
    }
}
