//! Diagnostics and initial conditions of periodic three-dimensional flows:
//! the decay of compressible isotropic turbulence (Section 4.6) and the
//! Taylor-Green vortex (Section 4.7).
//!
//! - [`FlowStatistics`]: kinetic energy, enstrophy from the MLS vorticity,
//!   viscous dissipation (solenoidal and dilatational parts), pressure
//!   dilatation, rms fluctuations (eq. 29) and the turbulent Mach number
//!   (eq. 27).
//! - [`velocity_gradients`] and [`q_criterion`]: the MLS velocity gradient at
//!   each particle, `(grad u)_i = sum_j g_ij u_j` with the gradient weights of
//!   DESIGN.md 2.1, and the Q-criterion built on it.
//! - [`Lattice`] (in `analysis/lattice.rs`, re-exported here): the map from the particles of a periodic cubic lattice to
//!   its cells, the discrete Fourier transform on it, the shell-summed energy
//!   spectrum E(k), the Helmholtz split, and seeded random fields with the
//!   spectrum `E(k) ~ k^4 exp(-2 (k / k0)^2)` of eq. (30).

use crate::cloud::Point;
use crate::parallel::{Alone, Ranks};
use crate::physics::State;
use crate::scheme::{Geometry, SchemeOptions};
use crate::time::Simulation;
use rayon::prelude::*;

pub use super::lattice::{Lattice, Spectrum};

/// A velocity gradient: `grad[a][b] = d u_a / d x_b`.
pub type Tensor = [[f64; 3]; 3];

/// The velocity gradient at every particle from its MLS fit,
/// `(grad u)_i = sum_j g_ij u_j` (the first-derivative rows of `B_i`,
/// eqs. 19-21), with the velocities `u = rho u / rho` of the current state.
pub fn velocity_gradients(sim: &Simulation<3>) -> Vec<Tensor> {
    let all: Vec<usize> = (0..sim.cloud.len()).collect();
    gradients_at(sim.geometry(), &sim.states, &all)
}

/// [`velocity_gradients`] at the particles `at` of the cloud whose
/// geometry is `geometry` and states `states` (each of `at` with its whole
/// support there), in the order of `at`.
pub(crate) fn gradients_at(
    geometry: &Geometry<3>,
    states: &[State<3>],
    at: &[usize],
) -> Vec<Tensor> {
    let nb = &geometry.neighbours;
    let ops = &geometry.operators;
    let velocity: Vec<Point<3>> = states
        .iter()
        .map(|u| std::array::from_fn(|d| u.mom[d] / u.rho))
        .collect();
    at.par_iter()
        .map(|&i| {
            let mut grad = [[0.0; 3]; 3];
            for (slot, &j) in nb.slots(i).zip(nb.of(i)) {
                let g = ops.gradient_weight(i, slot);
                let u = &velocity[j as usize];
                for a in 0..3 {
                    for b in 0..3 {
                        grad[a][b] += g[b] * u[a];
                    }
                }
            }
            grad
        })
        .collect()
}

/// The vorticity `omega = curl u` of a velocity gradient.
pub fn vorticity(g: &Tensor) -> Point<3> {
    [g[2][1] - g[1][2], g[0][2] - g[2][0], g[1][0] - g[0][1]]
}

/// The Q-criterion `Q = (|W|² - |S|²) / 2`, with `S` and `W` the symmetric
/// and antisymmetric parts of the velocity gradient (Hunt, Wray and Moin
/// 1988; the paper's Figs. 21 and 24).
pub fn q_criterion(g: &Tensor) -> f64 {
    let mut q = 0.0;
    for a in 0..3 {
        for b in 0..3 {
            let s = 0.5 * (g[a][b] + g[b][a]);
            let w = 0.5 * (g[a][b] - g[b][a]);
            q += w * w - s * s;
        }
    }
    0.5 * q
}

/// Averages of a periodic 3D flow state. Mass averages divide by the total
/// mass `sum_i V_i rho_i` (the convention of the Taylor-Green reference data,
/// `1 / (rho_0 |Omega|) int ...`); volume averages `<f> = sum_i V_i f_i / sum_i V_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowStatistics {
    /// Kinetic energy per unit mass, `sum V rho |u|² / 2 / sum V rho`.
    pub kinetic_energy: f64,
    /// Enstrophy per unit mass, `sum V rho |omega|² / 2 / sum V rho`, with the
    /// MLS vorticity.
    pub enstrophy: f64,
    /// Viscous dissipation `sum V tau : grad u / sum V rho`, with
    /// `tau = mu (grad u + grad uᵀ) - 2/3 mu (div u) I` (eq. 5); zero without
    /// viscosity.
    pub viscous_dissipation: f64,
    /// Its solenoidal part `sum V mu |omega|² / sum V rho`.
    pub solenoidal_dissipation: f64,
    /// Its dilatational part `sum V (4/3) mu (div u)² / sum V rho`. On a
    /// periodic domain with constant mu the two parts add up to the total.
    pub dilatational_dissipation: f64,
    /// Pressure dilatation `sum V p div u / sum V rho`: the exchange with
    /// internal energy, so that `-dEk/dt = viscous_dissipation -
    /// pressure_dilatation` for the exact equations.
    pub pressure_dilatation: f64,
    /// `u_rms = sqrt(<u' . u'> / 3)` (eq. 29), `u' = u - <u>`.
    pub u_rms: f64,
    /// Turbulent Mach number `M_t = sqrt(<u' . u'>) / <c>` (eq. 27).
    pub turbulent_mach: f64,
    /// `rho'_rms / <rho>`.
    pub density_rms: f64,
    /// `T'_rms / <T>`.
    pub temperature_rms: f64,
    /// Largest `|u| / c` over the particles.
    pub max_mach: f64,
}

impl FlowStatistics {
    /// The statistics of the current state of `sim`, with the MLS velocity
    /// gradients of its geometry. Sums run in particle order (deterministic).
    pub fn of(sim: &Simulation<3>) -> Self {
        Self::with_gradients(sim, &velocity_gradients(sim))
    }

    /// The statistics with velocity gradients already computed by
    /// [`velocity_gradients`].
    pub fn with_gradients(sim: &Simulation<3>, grads: &[Tensor]) -> Self {
        let particles = (&sim.cloud.volume[..], &sim.states[..]);
        Self::over_ranks(&sim.options, particles, grads, &Alone)
    }

    /// The statistics of a cloud spread over `ranks`: each rank gives its
    /// own particles' volumes, states and velocity gradients, and the sums
    /// are reduced over the ranks (the same on every rank; equal to those
    /// of one process to round-off, the order of the sum differing, and bit
    /// for bit on one rank).
    pub fn over_ranks(
        options: &SchemeOptions,
        (volume, states): (&[f64], &[State<3>]),
        grads: &[Tensor],
        ranks: &(impl Ranks + ?Sized),
    ) -> Self {
        let gas = &options.gas;
        let visc = options.viscosity.as_ref();
        let (mut vol, mut mass) = (0.0, 0.0);
        let (mut ke, mut ens, mut eps, mut eps_s, mut eps_d, mut pdil) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut rho_m, mut t_m, mut c_m) = (0.0, 0.0, 0.0);
        let mut u_m = [0.0; 3];
        let mut max_mach: f64 = 0.0;
        let prims: Vec<_> = states.iter().map(|u| gas.primitive(u)).collect();
        for ((p, g), &v) in prims.iter().zip(grads).zip(volume) {
            let speed2: f64 = p.u.iter().map(|x| x * x).sum();
            let c = gas.sound_speed(p);
            let temperature = gas.temperature(p);
            vol += v;
            mass += v * p.rho;
            ke += v * 0.5 * p.rho * speed2;
            let w = vorticity(g);
            let w2: f64 = w.iter().map(|x| x * x).sum();
            ens += v * 0.5 * p.rho * w2;
            let div = g[0][0] + g[1][1] + g[2][2];
            pdil += v * p.p * div;
            if let Some(visc) = visc {
                let mu = visc.mu(temperature);
                let mut ss = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        let s = 0.5 * (g[a][b] + g[b][a]);
                        ss += s * s;
                    }
                }
                eps += v * mu * (2.0 * ss - 2.0 / 3.0 * div * div);
                eps_s += v * mu * w2;
                eps_d += v * 4.0 / 3.0 * mu * div * div;
            }
            rho_m += v * p.rho;
            t_m += v * temperature;
            c_m += v * c;
            for d in 0..3 {
                u_m[d] += v * p.u[d];
            }
            max_mach = max_mach.max(speed2.sqrt() / c);
        }
        let sums = [
            vol, mass, ke, ens, eps, eps_s, eps_d, pdil, rho_m, t_m, c_m, u_m[0], u_m[1], u_m[2],
        ];
        let [vol, mass, ke, ens, eps, eps_s, eps_d, pdil, rho_m, t_m, c_m, u0, u1, u2] =
            <[f64; 14]>::try_from(ranks.sum(&sums)).expect("one sum per value");
        let max_mach = -ranks.min(-max_mach);
        let (rho_m, t_m, c_m) = (rho_m / vol, t_m / vol, c_m / vol);
        let u_m = [u0, u1, u2].map(|x| x / vol);
        let (mut uu, mut rr, mut tt) = (0.0, 0.0, 0.0);
        for (p, &v) in prims.iter().zip(volume) {
            uu += v * (0..3).map(|d| (p.u[d] - u_m[d]).powi(2)).sum::<f64>();
            rr += v * (p.rho - rho_m).powi(2);
            tt += v * (gas.temperature(p) - t_m).powi(2);
        }
        let [uu, rr, tt] =
            <[f64; 3]>::try_from(ranks.sum(&[uu, rr, tt])).expect("one sum per value");
        let (uu, rr, tt) = (uu / vol, rr / vol, tt / vol);
        Self {
            kinetic_energy: ke / mass,
            enstrophy: ens / mass,
            viscous_dissipation: eps / mass,
            solenoidal_dissipation: eps_s / mass,
            dilatational_dissipation: eps_d / mass,
            pressure_dilatation: pdil / mass,
            u_rms: (uu / 3.0).sqrt(),
            turbulent_mach: uu.sqrt() / c_m,
            density_rms: rr.sqrt() / rho_m,
            temperature_rms: tt.sqrt() / t_m,
            max_mach,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::{Cloud, Domain};
    use crate::physics::{IdealGas, Primitive, Viscosity};
    use crate::{SchemeOptions, Transport};
    use std::f64::consts::PI;

    fn cube(n: usize) -> Cloud<3> {
        let domain = Domain::periodic([0.0; 3], [2.0 * PI; 3]).unwrap();
        Cloud::lattice(domain, [n; 3], 1.5).unwrap()
    }

    fn simulation(cloud: Cloud<3>, u: impl Fn(&Point<3>) -> Point<3>) -> Simulation<3> {
        let gas = IdealGas::default();
        let states = cloud
            .x
            .iter()
            .map(|x| {
                gas.conservative(&Primitive {
                    rho: 1.0,
                    u: u(x),
                    p: 10.0,
                })
            })
            .collect();
        let options = SchemeOptions {
            viscosity: Some(Viscosity::constant(0.01, 0.71).unwrap()),
            ..SchemeOptions::default()
        };
        Simulation::new(cloud, states, options, Transport::Eulerian).unwrap()
    }

    #[test]
    fn taylor_green_statistics_match_the_exact_integrals() {
        // u = (sin x cos y cos z, -cos x sin y cos z, 0): Ek = 1/8,
        // <|omega|²>/2 = 3/8, viscous dissipation 2 mu enstrophy.
        let tgv = |x: &Point<3>| {
            [
                x[0].sin() * x[1].cos() * x[2].cos(),
                -x[0].cos() * x[1].sin() * x[2].cos(),
                0.0,
            ]
        };
        let coarse = FlowStatistics::of(&simulation(cube(12), tgv));
        let s = FlowStatistics::of(&simulation(cube(24), tgv));
        assert!((s.kinetic_energy - 0.125).abs() < 1e-12, "{s:?}");
        // The quadratic MLS gradient is second order: the enstrophy error
        // (40% at 12³, 12% at 24³: a ratio of 3.4) falls by at least 3.
        let (e12, e24) = (1.0 - coarse.enstrophy / 0.375, 1.0 - s.enstrophy / 0.375);
        assert!(e24 > 0.0 && e24 < 0.15 && e12 / e24 > 3.0, "{e12} {e24}");
        assert!((s.viscous_dissipation / (2.0 * 0.01 * s.enstrophy) - 1.0).abs() < 1e-3);
        assert!(s.dilatational_dissipation.abs() < 1e-8 * s.solenoidal_dissipation);
        assert!((s.u_rms - (0.25f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(s.density_rms.abs() < 1e-14 && s.temperature_rms.abs() < 1e-11);
    }

    #[test]
    fn q_criterion_of_rotation_and_strain() {
        let rotation = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let strain = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 0.0]];
        assert!((q_criterion(&rotation) - 1.0).abs() < 1e-15);
        assert!((q_criterion(&strain) + 1.0).abs() < 1e-15);
        assert_eq!(vorticity(&rotation), [0.0, 0.0, 2.0]);
    }

    #[test]
    fn spectrum_of_a_single_mode_and_parseval() {
        let cloud = cube(8);
        let lattice = Lattice::cube(&cloud, 8).unwrap();
        // u = (cos(2 y), 0, sin(3 x + z)): shells 2 and round(sqrt 10) = 3.
        let field: Vec<Point<3>> = cloud
            .x
            .iter()
            .map(|x| [(2.0 * x[1]).cos(), 0.0, (3.0 * x[0] + x[2]).sin()])
            .collect();
        let s = lattice.spectrum(&field).unwrap();
        assert!((s.energy[2] - 0.25).abs() < 1e-13 && (s.energy[3] - 0.25).abs() < 1e-13);
        let total: f64 = s.energy.iter().sum();
        assert!((total - 0.5).abs() < 1e-13);
        let curl_free: Vec<Point<3>> = cloud.x.iter().map(|x| [x[0].cos(), 0.0, 0.0]).collect();
        assert!((lattice.dilatational_fraction(&curl_free).unwrap() - 1.0).abs() < 1e-13);
        assert!(lattice.dilatational_fraction(&field).unwrap() < 1e-13 + 0.5);
    }

    #[test]
    fn lattice_refuses_clouds_off_the_lattice() {
        let mut cloud = cube(4);
        assert!(Lattice::cube(&cloud, 5).is_err());
        cloud.x[3][0] += 0.1;
        let e = Lattice::cube(&cloud, 4).unwrap_err();
        assert!(e.to_string().contains("particle 3"), "{e}");
        let lattice = Lattice::cube(&cube(4), 4).unwrap();
        assert!(lattice.spectrum(&[[0.0; 3]]).is_err());
        assert!(lattice.isotropic_velocity(4.0, 1.5, 0).is_err());
    }

    #[test]
    fn isotropic_fields_are_seeded_real_and_normalised() {
        let cloud = cube(16);
        let lattice = Lattice::cube(&cloud, 16).unwrap();
        let u = lattice.isotropic_velocity(4.0, 0.2, 7).unwrap();
        assert_eq!(u, lattice.isotropic_velocity(4.0, 0.2, 7).unwrap());
        assert_ne!(u, lattice.isotropic_velocity(4.0, 0.2, 8).unwrap());
        let n = u.len() as f64;
        let mean: f64 = u.iter().map(|v| v[0] + v[1] + v[2]).sum::<f64>() / n;
        let energy: f64 = u
            .iter()
            .map(|v| v.iter().map(|c| c * c).sum::<f64>())
            .sum::<f64>()
            / n;
        assert!(mean.abs() < 1e-13 && (energy - 1.0).abs() < 1e-12);
        assert!((lattice.dilatational_fraction(&u).unwrap() - 0.2).abs() < 1e-12);
        let s = lattice.isotropic_scalar(4.0, 3).unwrap();
        let rms = (s.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        assert!((rms - 1.0).abs() < 1e-12 && s.iter().sum::<f64>().abs() < 1e-10);
    }
}
