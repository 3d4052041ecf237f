//! The periodic cubic lattice of the 3D cases (Sections 4.6-4.7): the map
//! from its particles to its cells, the discrete Fourier transform on it,
//! the shell-summed energy spectrum E(k), the Helmholtz split, and seeded
//! random fields with the spectrum `E(k) ~ k^4 exp(-2 (k / k0)^2)` of
//! eq. (30). Re-exported by [`super::turbulence`].

use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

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
