//! The particle cloud: positions, volumes and smoothing lengths (eq. 8), its
//! box, and generators for uniform lattices and seeded jittered clouds.

use crate::error::{Result, SolverError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A position or vector in D dimensions.
pub type Point<const D: usize> = [f64; D];

/// An axis-aligned box, periodic or bounded along each axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain<const D: usize> {
    pub lo: Point<D>,
    pub hi: Point<D>,
    pub periodic: [bool; D],
}

impl<const D: usize> Domain<D> {
    /// A box `[lo, hi]` with the given periodicity, checked for positive extent.
    pub fn new(lo: Point<D>, hi: Point<D>, periodic: [bool; D]) -> Result<Self> {
        for d in 0..D {
            if !(hi[d] > lo[d]) || !lo[d].is_finite() || !hi[d].is_finite() {
                return Err(SolverError::invalid(
                    "domain",
                    format!("[{}, {}] along axis {d}", lo[d], hi[d]),
                    "the upper bound must exceed the lower bound",
                ));
            }
        }
        Ok(Self { lo, hi, periodic })
    }

    /// A box periodic along every axis.
    pub fn periodic(lo: Point<D>, hi: Point<D>) -> Result<Self> {
        Self::new(lo, hi, [true; D])
    }

    /// Extent along each axis.
    pub fn lengths(&self) -> Point<D> {
        std::array::from_fn(|d| self.hi[d] - self.lo[d])
    }

    /// `to - from`, using the nearest periodic image along periodic axes.
    #[inline]
    pub fn separation(&self, from: &Point<D>, to: &Point<D>) -> Point<D> {
        std::array::from_fn(|d| {
            let mut s = to[d] - from[d];
            if self.periodic[d] {
                let l = self.hi[d] - self.lo[d];
                s -= l * (s / l).round();
            }
            s
        })
    }

    /// Maps a position back into the box along periodic axes.
    #[inline]
    pub fn wrap(&self, x: &Point<D>) -> Point<D> {
        std::array::from_fn(|d| {
            if self.periodic[d] {
                let l = self.hi[d] - self.lo[d];
                self.lo[d] + (x[d] - self.lo[d]).rem_euclid(l)
            } else {
                x[d]
            }
        })
    }
}

/// The particles: position `x_i`, volume `V_i` and smoothing length
/// `h_i = sigma V_i^(1/D)` (eq. 8).
#[derive(Clone, Debug, PartialEq)]
pub struct Cloud<const D: usize> {
    pub domain: Domain<D>,
    pub x: Vec<Point<D>>,
    pub volume: Vec<f64>,
    pub h: Vec<f64>,
    pub sigma: f64,
}

impl<const D: usize> Cloud<D> {
    /// A cloud from explicit positions and volumes; `h` follows eq. (8).
    pub fn new(domain: Domain<D>, x: Vec<Point<D>>, volume: Vec<f64>, sigma: f64) -> Result<Self> {
        if !(sigma > 0.0 && sigma.is_finite()) {
            return Err(SolverError::invalid("sigma", sigma, "must be positive"));
        }
        if x.len() != volume.len() {
            return Err(SolverError::invalid(
                "volume",
                volume.len(),
                format!("one volume per particle is needed ({} particles)", x.len()),
            ));
        }
        if let Some(i) = volume.iter().position(|v| !(*v > 0.0 && v.is_finite())) {
            return Err(SolverError::invalid(
                "volume",
                volume[i],
                format!("particle {i} must have a positive volume"),
            ));
        }
        let mut cloud = Self {
            domain,
            x,
            volume,
            h: Vec::new(),
            sigma,
        };
        cloud.update_smoothing_lengths();
        Ok(cloud)
    }

    /// A cell-centred uniform lattice of `n[d]` particles along axis d, each of
    /// volume `prod_d (L_d / n_d)`.
    pub fn lattice(domain: Domain<D>, n: [usize; D], sigma: f64) -> Result<Self> {
        Self::jittered(domain, n, sigma, 0.0, 0)
    }

    /// A lattice whose positions are perturbed by a uniform random offset in
    /// `[-amplitude, amplitude] * dx_d` per axis (seeded ChaCha8). The paper's
    /// random clouds (Section 4.1) use `amplitude = 0.5`: a perturbation in
    /// `[-V/2, V/2]`. Volumes stay those of the lattice.
    pub fn jittered(
        domain: Domain<D>,
        n: [usize; D],
        sigma: f64,
        amplitude: f64,
        seed: u64,
    ) -> Result<Self> {
        if let Some(d) = (0..D).find(|&d| n[d] == 0) {
            return Err(SolverError::invalid(
                "n",
                0,
                format!("the lattice needs at least one particle along axis {d}"),
            ));
        }
        if !(0.0..=1.0).contains(&amplitude) {
            return Err(SolverError::invalid(
                "jitter",
                amplitude,
                "the jitter amplitude, a fraction of the spacing, must lie in [0, 1]",
            ));
        }
        let lengths = domain.lengths();
        let dx: Point<D> = std::array::from_fn(|d| lengths[d] / n[d] as f64);
        let total: usize = n.iter().product();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = Vec::with_capacity(total);
        for flat in 0..total {
            let mut rest = flat;
            let mut p = [0.0; D];
            for d in 0..D {
                let k = rest % n[d];
                rest /= n[d];
                let shift = if amplitude > 0.0 {
                    rng.random_range(-amplitude..=amplitude)
                } else {
                    0.0
                };
                p[d] = domain.lo[d] + (k as f64 + 0.5 + shift) * dx[d];
            }
            x.push(domain.wrap(&p));
        }
        let v: f64 = dx.iter().product();
        Self::new(domain, x, vec![v; total], sigma)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the cloud has no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The mean inter-particle spacing `V_i^(1/D)` of particle i.
    pub fn spacing(&self, i: usize) -> f64 {
        self.volume[i].powf(1.0 / D as f64)
    }

    /// Recomputes `h_i = sigma V_i^(1/D)` (eq. 8) after the volumes changed.
    pub fn update_smoothing_lengths(&mut self) {
        let sigma = self.sigma;
        self.h = self
            .volume
            .iter()
            .map(|v| sigma * v.powf(1.0 / D as f64))
            .collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_is_cell_centred_with_equal_volumes() {
        let dom = Domain::periodic([0.0, 0.0], [4.0, 2.0]).unwrap();
        let c = Cloud::lattice(dom, [4, 2], 1.5).unwrap();
        assert_eq!(c.len(), 8);
        assert_eq!(c.x[0], [0.5, 0.5]);
        assert_eq!(c.x[7], [3.5, 1.5]);
        assert!(c.volume.iter().all(|&v| (v - 1.0).abs() < 1e-15));
        assert!((c.h[0] - 1.5).abs() < 1e-15);
    }

    #[test]
    fn jitter_is_seeded_and_bounded() {
        let dom = Domain::new([0.0], [4.0], [false]).unwrap();
        let a = Cloud::jittered(dom.clone(), [64], 1.5, 0.5, 7).unwrap();
        let b = Cloud::jittered(dom.clone(), [64], 1.5, 0.5, 7).unwrap();
        let c = Cloud::jittered(dom, [64], 1.5, 0.5, 8).unwrap();
        assert_eq!(a.x, b.x);
        assert_ne!(a.x, c.x);
        let dx = 4.0 / 64.0;
        for (k, p) in a.x.iter().enumerate() {
            let centre = (k as f64 + 0.5) * dx;
            assert!((p[0] - centre).abs() <= 0.5 * dx + 1e-14);
        }
    }

    #[test]
    fn periodic_separation_takes_nearest_image() {
        let dom = Domain::periodic([0.0, 0.0], [1.0, 1.0]).unwrap();
        let s = dom.separation(&[0.95, 0.5], &[0.05, 0.5]);
        assert!((s[0] - 0.1).abs() < 1e-14 && s[1].abs() < 1e-14);
        assert_eq!(dom.wrap(&[1.25, -0.25]), [0.25, 0.75]);
    }

    #[test]
    fn bad_parameters_are_named() {
        let dom = Domain::periodic([0.0], [1.0]).unwrap();
        let e = Cloud::lattice(dom.clone(), [8], -1.0).unwrap_err();
        assert!(e.to_string().contains("sigma"));
        let e = Cloud::lattice(dom, [0], 1.5).unwrap_err();
        assert!(e.to_string().contains("`n`"));
        assert!(Domain::new([1.0], [0.0], [false]).is_err());
    }
}
