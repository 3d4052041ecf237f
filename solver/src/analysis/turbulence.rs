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
//! - [`Lattice`]: the map from the particles of a periodic cubic lattice to
//!   its cells, the discrete Fourier transform on it, the shell-summed energy
//!   spectrum E(k), the Helmholtz split, and seeded random fields with the
//!   spectrum `E(k) ~ k^4 exp(-2 (k / k0)^2)` of eq. (30).

use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::parallel::{Alone, Ranks};
use crate::physics::State;
use crate::scheme::{Geometry, SchemeOptions};
use crate::time::Simulation;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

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

/// The energy spectrum of a field on a periodic lattice: `energy[K]` is the
/// energy per unit wavenumber of the shell of wavenumber `wavenumber[K] = K dk`,
/// `dk = 2 pi / L`, holding the modes with `round(|k| / dk) = K`, so that
/// `sum_K energy[K] dk = <|f|²> / 2` (Parseval).
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    pub wavenumber: Vec<f64>,
    pub energy: Vec<f64>,
}

/// A periodic cube of `n³` particles on a cell-centred lattice, as
/// [`Cloud::lattice`] makes it: the cell of each particle, and Fourier
/// transforms over the cells.
#[derive(Clone, Debug)]
pub struct Lattice {
    n: usize,
    length: f64,
    /// Cell index `q_0 + n (q_1 + n q_2)` of each particle.
    cell: Vec<usize>,
}

impl Lattice {
    /// The lattice of `cloud`, which must fill a periodic cube with one
    /// particle at the centre of each of its `n³` cells (Eulerian runs keep it so).
    pub fn cube(cloud: &Cloud<3>, n: usize) -> Result<Self> {
        let domain = &cloud.domain;
        let lengths = domain.lengths();
        if n < 2 || cloud.len() != n * n * n {
            return Err(SolverError::invalid(
                "lattice",
                n,
                format!(
                    "a cube of n³ particles is needed (the cloud has {})",
                    cloud.len()
                ),
            ));
        }
        if !domain.periodic.iter().all(|&p| p)
            || lengths
                .iter()
                .any(|&l| (l - lengths[0]).abs() > 1e-12 * lengths[0])
        {
            return Err(SolverError::invalid(
                "domain",
                format!("{lengths:?}"),
                "spectra need a periodic cube",
            ));
        }
        let dx = lengths[0] / n as f64;
        let mut cell = Vec::with_capacity(cloud.len());
        let mut taken = vec![false; cloud.len()];
        for (i, x) in cloud.x.iter().enumerate() {
            let mut flat = 0;
            for d in (0..3).rev() {
                let s = (x[d] - domain.lo[d]) / dx - 0.5;
                let q = s.round();
                if (s - q).abs() > 1e-6 || q < 0.0 || q >= n as f64 {
                    return Err(SolverError::invalid(
                        "lattice",
                        format!("particle {i} at {x:?}"),
                        "is not at a cell centre of the lattice",
                    ));
                }
                flat = flat * n + q as usize;
            }
            if std::mem::replace(&mut taken[flat], true) {
                return Err(SolverError::invalid(
                    "lattice",
                    format!("particle {i} at {x:?}"),
                    "shares its lattice cell with another particle",
                ));
            }
            cell.push(flat);
        }
        Ok(Self {
            n,
            length: lengths[0],
            cell,
        })
    }

    /// Particles per axis.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The lattice cell of particle i.
    pub fn cell(&self, i: usize) -> usize {
        self.cell[i]
    }

    /// The fundamental wavenumber `dk = 2 pi / L`.
    pub fn dk(&self) -> f64 {
        2.0 * PI / self.length
    }

    /// The signed integer wavenumber (in units of dk) along one axis of
    /// index q, and whether it is the Nyquist mode `-n/2` of an even n.
    fn signed(&self, q: usize) -> (i64, bool) {
        let n = self.n as i64;
        let q = q as i64;
        let m = if q < (n + 1) / 2 { q } else { q - n };
        (m, n % 2 == 0 && m == -n / 2)
    }

    /// The integer wavevector of a cell index, and whether it has a Nyquist component.
    fn wavevector(&self, flat: usize) -> ([i64; 3], bool) {
        let n = self.n;
        let (a, na) = self.signed(flat % n);
        let (b, nb) = self.signed((flat / n) % n);
        let (c, nc) = self.signed(flat / (n * n));
        ([a, b, c], na || nb || nc)
    }

    /// The shell `round(|m|)` of an integer wavevector.
    fn shell(m: &[i64; 3]) -> usize {
        ((m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) as f64)
            .sqrt()
            .round() as usize
    }

    /// Number of shells: the largest shell of the cube, plus one.
    fn shells(&self) -> usize {
        Self::shell(&[(self.n / 2) as i64; 3]) + 1
    }

    /// The unnormalised 3D DFT `sum_x f(x) exp(-+ i k . x)` of cell-ordered
    /// data, in place, one axis at a time.
    fn transform(&self, data: &mut [Complex64], inverse: bool) {
        let n = self.n;
        let mut planner = FftPlanner::<f64>::new();
        let fft = if inverse {
            planner.plan_fft_inverse(n)
        } else {
            planner.plan_fft_forward(n)
        };
        // Axis 0 is contiguous.
        fft.process(data);
        let mut line = vec![Complex64::new(0.0, 0.0); n];
        for stride in [n, n * n] {
            for base in 0..n * n * n {
                // Lines start where the index along this axis is zero.
                if (base / stride) % n != 0 {
                    continue;
                }
                for (k, l) in line.iter_mut().enumerate() {
                    *l = data[base + k * stride];
                }
                fft.process(&mut line);
                for (k, l) in line.iter().enumerate() {
                    data[base + k * stride] = *l;
                }
            }
        }
    }

    /// The normalised Fourier coefficients `f^(k) = DFT(f) / n³` of each
    /// component of a particle-ordered vector field, cell-ordered.
    fn coefficients(&self, field: &[Point<3>]) -> [Vec<Complex64>; 3] {
        let total = self.cell.len();
        let scale = 1.0 / total as f64;
        std::array::from_fn(|d| {
            let mut data = vec![Complex64::new(0.0, 0.0); total];
            for (i, f) in field.iter().enumerate() {
                data[self.cell[i]] = Complex64::new(f[d] * scale, 0.0);
            }
            self.transform(&mut data, false);
            data
        })
    }

    /// The shell-summed spectrum of a particle-ordered vector field f:
    /// `E(K) = sum_{round(|k|/dk) = K} |f^(k)|² / 2 / dk`. With
    /// `f = sqrt(rho) u` it is the kinetic-energy spectrum of the paper's
    /// Fig. 20 b.
    pub fn spectrum(&self, field: &[Point<3>]) -> Result<Spectrum> {
        self.check_len(field.len())?;
        let coeffs = self.coefficients(field);
        let mut energy = vec![0.0; self.shells()];
        for flat in 0..self.cell.len() {
            let (m, _) = self.wavevector(flat);
            let e: f64 = coeffs.iter().map(|c| c[flat].norm_sqr()).sum();
            energy[Self::shell(&m)] += 0.5 * e / self.dk();
        }
        Ok(Spectrum {
            wavenumber: (0..energy.len()).map(|k| k as f64 * self.dk()).collect(),
            energy,
        })
    }

    /// The share of the fluctuating energy of a vector field in its
    /// dilatational (curl-free) part, `sum |k . f^|² / |k|² / sum |f^|²` over
    /// k != 0 (the Helmholtz split).
    pub fn dilatational_fraction(&self, field: &[Point<3>]) -> Result<f64> {
        self.check_len(field.len())?;
        let coeffs = self.coefficients(field);
        let (mut dil, mut all) = (0.0, 0.0);
        for flat in 1..self.cell.len() {
            let (m, _) = self.wavevector(flat);
            let k2 = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) as f64;
            let dot: Complex64 = (0..3).map(|d| coeffs[d][flat] * m[d] as f64).sum();
            dil += dot.norm_sqr() / k2;
            all += coeffs.iter().map(|c| c[flat].norm_sqr()).sum::<f64>();
        }
        Ok(dil / all)
    }

    fn check_len(&self, len: usize) -> Result<()> {
        if len != self.cell.len() {
            return Err(SolverError::invalid(
                "field",
                len,
                format!("one value per particle is needed ({})", self.cell.len()),
            ));
        }
        Ok(())
    }

    /// A seeded random velocity field (particle order) whose shell spectrum is
    /// `E(k) ~ k^4 exp(-2 (k / k0)^2)` (eq. 30) at every shell, with zero mean,
    /// `<|u|²> = 1`, and the share `chi` of its energy in the dilatational
    /// part (Sarkar et al. 1991, the paper's ref. [67]).
    ///
    /// Each mode of shell K gets the amplitude `sqrt(E(K) / N_K)` (N_K the
    /// modes in the shell) in a random direction: normal to k for the
    /// solenoidal part, along k for the dilatational part, with random
    /// phases; `u^(-k) = conj(u^(k))` makes the field real. Modes with a
    /// Nyquist component are left empty.
    pub fn isotropic_velocity(&self, k0: f64, chi: f64, seed: u64) -> Result<Vec<Point<3>>> {
        if !(k0 > 0.0 && k0.is_finite()) {
            return Err(SolverError::invalid("k0", k0, "must be positive"));
        }
        if !(0.0..=1.0).contains(&chi) {
            return Err(SolverError::invalid(
                "dilatational_fraction",
                chi,
                "must lie in [0, 1]",
            ));
        }
        let total = self.cell.len();
        let zero = Complex64::new(0.0, 0.0);
        let mut sol = vec![[zero; 3]; total];
        let mut dil = vec![[zero; 3]; total];
        let amplitude = self.shell_amplitudes(k0);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for flat in 0..total {
            let Some((m, mirror)) = self.canonical(flat) else {
                continue;
            };
            let a = amplitude[Self::shell(&m)];
            let norm = ((m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) as f64).sqrt();
            let khat: [f64; 3] = std::array::from_fn(|d| m[d] as f64 / norm);
            // Solenoidal: a Gaussian complex vector projected normal to k.
            let g: [Complex64; 3] = std::array::from_fn(|_| complex_gaussian(&mut rng));
            let dot: Complex64 = (0..3).map(|d| g[d] * khat[d]).sum();
            let s: [Complex64; 3] = std::array::from_fn(|d| g[d] - dot * khat[d]);
            let s_norm = s.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            let phase = Complex64::from_polar(1.0, 2.0 * PI * rng.random::<f64>());
            sol[flat] = s.map(|c| c * (a / s_norm));
            dil[flat] = khat.map(|k| phase * (a * k));
            sol[mirror] = sol[flat].map(|c| c.conj());
            dil[mirror] = dil[flat].map(|c| c.conj());
        }
        let energy = |f: &[[Complex64; 3]]| -> f64 {
            f.iter()
                .map(|v| v.iter().map(|c| c.norm_sqr()).sum::<f64>())
                .sum()
        };
        let (es, ed) = (energy(&sol), energy(&dil));
        let ws = if chi < 1.0 {
            ((1.0 - chi) / es).sqrt()
        } else {
            0.0
        };
        let wd = if chi > 0.0 { (chi / ed).sqrt() } else { 0.0 };
        let mut out = vec![[0.0; 3]; total];
        for d in 0..3 {
            let mut data: Vec<Complex64> = (0..total)
                .map(|f| sol[f][d] * ws + dil[f][d] * wd)
                .collect();
            self.transform(&mut data, true);
            for (i, o) in out.iter_mut().enumerate() {
                o[d] = data[self.cell[i]].re;
            }
        }
        Ok(out)
    }

    /// A seeded random scalar field (particle order) with the shell spectrum
    /// `k^4 exp(-2 (k / k0)^2)`, zero mean and unit rms.
    pub fn isotropic_scalar(&self, k0: f64, seed: u64) -> Result<Vec<f64>> {
        if !(k0 > 0.0 && k0.is_finite()) {
            return Err(SolverError::invalid("k0", k0, "must be positive"));
        }
        let total = self.cell.len();
        let mut data = vec![Complex64::new(0.0, 0.0); total];
        let amplitude = self.shell_amplitudes(k0);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for flat in 0..total {
            let Some((m, mirror)) = self.canonical(flat) else {
                continue;
            };
            let phase = Complex64::from_polar(1.0, 2.0 * PI * rng.random::<f64>());
            data[flat] = phase * amplitude[Self::shell(&m)];
            data[mirror] = data[flat].conj();
        }
        let e: f64 = data.iter().map(|c| c.norm_sqr()).sum();
        data.iter_mut().for_each(|c| *c /= e.sqrt());
        self.transform(&mut data, true);
        Ok((0..total).map(|i| data[self.cell[i]].re).collect())
    }

    /// `sqrt(E(K) / N_K)` per shell for `E(k) = k^4 exp(-2 (k / k0)^2)` (k in
    /// units of dk), over the modes [`Lattice::canonical`] fills and their mirrors.
    fn shell_amplitudes(&self, k0: f64) -> Vec<f64> {
        let mut count = vec![0usize; self.shells()];
        for flat in 1..self.cell.len() {
            let (m, nyquist) = self.wavevector(flat);
            if !nyquist {
                count[Self::shell(&m)] += 1;
            }
        }
        count
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let k = k as f64;
                let e = k.powi(4) * (-2.0 * (k / k0).powi(2)).exp();
                if c > 0 {
                    (e / c as f64).sqrt()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// For a mode that is filled at random (nonzero, no Nyquist component,
    /// and first of its pair {k, -k}): its wavevector and the cell of -k.
    fn canonical(&self, flat: usize) -> Option<([i64; 3], usize)> {
        let (m, nyquist) = self.wavevector(flat);
        let first = m[2] > 0 || (m[2] == 0 && (m[1] > 0 || (m[1] == 0 && m[0] > 0)));
        if nyquist || !first {
            return None;
        }
        let n = self.n as i64;
        let q = m.map(|c| c.rem_euclid(n) as usize);
        let mq = m.map(|c| (-c).rem_euclid(n) as usize);
        debug_assert_eq!(q[0] + self.n * (q[1] + self.n * q[2]), flat);
        Some((m, mq[0] + self.n * (mq[1] + self.n * mq[2])))
    }
}

/// A standard complex Gaussian number (Box-Muller).
fn complex_gaussian(rng: &mut ChaCha8Rng) -> Complex64 {
    let r = (-2.0 * (1.0 - rng.random::<f64>()).ln()).sqrt();
    Complex64::from_polar(r, 2.0 * PI * rng.random::<f64>())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::Domain;
    use crate::physics::{IdealGas, Primitive, Viscosity};
    use crate::{SchemeOptions, Transport};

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
