//! The particle cloud: positions, volumes and smoothing lengths (eq. 8), its
//! box, and generators for uniform lattices, seeded jittered clouds and polar
//! (O-type) clouds around a circular body.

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

    /// An irregular cloud by construction: `prod_d n_d` particles drawn
    /// uniformly at random in a periodic box (seeded ChaCha8), then relaxed by
    /// `sweeps` Jacobi sweeps of a soft pair repulsion of reach 2 dx, each
    /// displacement at most 0.1 dx, so that no two particles stay closer than
    /// a fraction of the spacing while the cloud keeps no lattice order (a
    /// blue-noise cloud). Every particle gets the mean volume.
    pub fn relaxed_random(
        domain: Domain<D>,
        n: [usize; D],
        sigma: f64,
        sweeps: usize,
        seed: u64,
    ) -> Result<Self> {
        if let Some(d) = (0..D).find(|&d| !domain.periodic[d]) {
            return Err(SolverError::invalid(
                "domain",
                format!("axis {d}"),
                "a relaxed random cloud needs a periodic box",
            ));
        }
        let total: usize = n.iter().product();
        if total < 2 {
            return Err(SolverError::invalid(
                "n",
                total,
                "at least 2 particles are needed",
            ));
        }
        let lengths = domain.lengths();
        let volume = lengths.iter().product::<f64>() / total as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<Point<D>> = (0..total)
            .map(|_| std::array::from_fn(|d| domain.lo[d] + rng.random_range(0.0..lengths[d])))
            .collect();
        // sigma = 1: the support 2h reaches 2 dx, the repulsion's reach.
        let mut cloud = Self::new(domain, x, vec![volume; total], 1.0)?;
        let dx = volume.powf(1.0 / D as f64);
        for _ in 0..sweeps {
            cloud.repel(dx)?;
        }
        cloud.sigma = sigma;
        cloud.update_smoothing_lengths();
        Ok(cloud)
    }

    /// One sweep of the repulsion of [`Cloud::relaxed_random`].
    fn repel(&mut self, dx: f64) -> Result<()> {
        let neighbours = crate::neighbours::Neighbours::search_cells(self)?;
        let reach = 2.0 * dx;
        let moves: Vec<Point<D>> = (0..self.len())
            .map(|i| {
                let mut push = [0.0; D];
                for s in neighbours.separations(i) {
                    let r = s.iter().map(|c| c * c).sum::<f64>().sqrt();
                    if r > 0.0 && r < reach {
                        let f = 0.5 * dx * (1.0 - r / reach).powi(2) / r;
                        for d in 0..D {
                            push[d] -= f * s[d];
                        }
                    }
                }
                let size = push.iter().map(|c| c * c).sum::<f64>().sqrt();
                let cap = (0.1 * dx / size).min(1.0);
                std::array::from_fn(|d| push[d] * if size > 0.0 { cap } else { 0.0 })
            })
            .collect();
        for (x, m) in self.x.iter_mut().zip(moves) {
            let moved: Point<D> = std::array::from_fn(|d| x[d] + m[d]);
            *x = self.domain.wrap(&moved);
        }
        Ok(())
    }

    /// The smallest distance between two particles, over the spacing of the
    /// first (`r_min / dx`), found within the supports.
    pub fn closest_pair(&self) -> Result<f64> {
        let neighbours = crate::neighbours::Neighbours::search_cells(self)?;
        let mut closest = f64::INFINITY;
        for i in 0..self.len() {
            for s in neighbours.separations(i) {
                let r = s.iter().map(|c| c * c).sum::<f64>().sqrt();
                if r > 0.0 {
                    closest = closest.min(r / self.spacing(i));
                }
            }
        }
        Ok(closest)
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
            .map(|&v| smoothing_length::<D>(sigma, v))
            .collect();
    }

    /// The particles `picked` of this cloud, in that order, on its domain.
    pub fn subset(&self, picked: &[usize]) -> Self {
        let pick = |v: &[f64]| picked.iter().map(|&i| v[i]).collect();
        Cloud {
            domain: self.domain.clone(),
            x: picked.iter().map(|&i| self.x[i]).collect(),
            volume: pick(&self.volume),
            h: pick(&self.h),
            sigma: self.sigma,
        }
    }
}

/// The smoothing length `h = sigma V^(1/D)` (eq. 8) of a particle of volume `volume`.
pub fn smoothing_length<const D: usize>(sigma: f64, volume: f64) -> f64 {
    sigma * volume.powf(1.0 / D as f64)
}

/// An O-type (polar) cloud around a circle of radius `radius` centred at the
/// origin, out to `outer_radius` (the body of Sections 4.4-4.5): `n_theta`
/// particles on each ring at the angles `2 pi k / n_theta` (k = 0 on the
/// positive x axis, so the rear and front stagnation points of a flow along x
/// carry particles), and rings between the radii `r_m = radius q^m`,
/// `m = 0..=n_rings`, growing geometrically by `q`. A particle sits at the
/// geometric mean `sqrt(r_m r_(m+1))` of its ring and has the area of its
/// annular sector, `V = (r_(m+1)² - r_m²) pi / n_theta`, so the volumes tile
/// the annulus exactly and `h = sigma V^(1/2)` (eq. 8) follows the local
/// spacing as on a lattice. `aspect` is the ratio of the radial to the
/// circumferential spacing, `ln q / dtheta`: 1 gives square cells everywhere
/// (the conformal log-polar cloud), which the isotropic MLS supports prefer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarCloud {
    pub n_theta: usize,
    pub n_rings: usize,
    pub radius: f64,
    /// Growth factor q of the ring radii.
    pub growth: f64,
}

impl PolarCloud {
    /// The cloud with `n_theta` particles around, the outer radius, and the
    /// rings as near the given `aspect` as a whole number of rings between
    /// `radius` and `outer_radius` allows (q is then set so the last ring
    /// ends exactly at `outer_radius`).
    pub fn new(n_theta: usize, radius: f64, outer_radius: f64, aspect: f64) -> Result<Self> {
        if !(aspect > 0.0 && aspect.is_finite()) {
            return Err(SolverError::invalid("aspect", aspect, "must be positive"));
        }
        let dtheta = 2.0 * std::f64::consts::PI / n_theta as f64;
        let span = (outer_radius / radius).ln();
        let n_rings = ((span / (aspect * dtheta)).round() as usize).max(1);
        Self::with_rings(n_theta, radius, outer_radius, n_rings)
    }

    /// The cloud with `n_theta` particles around and `n_rings` rings between
    /// `radius` and `outer_radius` (the growth q follows; so does the aspect).
    pub fn with_rings(
        n_theta: usize,
        radius: f64,
        outer_radius: f64,
        n_rings: usize,
    ) -> Result<Self> {
        if n_theta < 8 {
            return Err(SolverError::invalid(
                "n_theta",
                n_theta,
                "a polar cloud needs at least 8 particles around",
            ));
        }
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(SolverError::invalid("radius", radius, "must be positive"));
        }
        if !(outer_radius > radius && outer_radius.is_finite()) {
            return Err(SolverError::invalid(
                "outer_radius",
                outer_radius,
                format!("must be finite and exceed the body radius {radius}"),
            ));
        }
        if n_rings == 0 {
            return Err(SolverError::invalid(
                "n_rings",
                n_rings,
                "must be at least 1",
            ));
        }
        let span = (outer_radius / radius).ln();
        Ok(Self {
            n_theta,
            n_rings,
            radius,
            growth: (span / n_rings as f64).exp(),
        })
    }

    /// Ratio of the radial to the circumferential spacing, `ln q / dtheta`.
    pub fn aspect(&self) -> f64 {
        self.growth.ln() * self.n_theta as f64 / (2.0 * std::f64::consts::PI)
    }

    /// Radius of the outermost ring face.
    pub fn outer_radius(&self) -> f64 {
        self.radius * self.growth.powi(self.n_rings as i32)
    }

    /// Number of particles, `n_theta n_rings`.
    pub fn len(&self) -> usize {
        self.n_theta * self.n_rings
    }

    /// True when the cloud has no particles (never, for a valid cloud).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cloud, ring by ring from the body outwards, in a bounded box just
    /// holding the outer ring.
    pub fn build(&self, sigma: f64) -> Result<Cloud<2>> {
        let dtheta = 2.0 * std::f64::consts::PI / self.n_theta as f64;
        let mut x = Vec::with_capacity(self.len());
        let mut volume = Vec::with_capacity(self.len());
        for m in 0..self.n_rings {
            let (r0, r1) = (
                self.radius * self.growth.powi(m as i32),
                self.radius * self.growth.powi(m as i32 + 1),
            );
            let r = (r0 * r1).sqrt();
            let v = 0.5 * (r1 * r1 - r0 * r0) * dtheta;
            for k in 0..self.n_theta {
                let theta = k as f64 * dtheta;
                x.push([r * theta.cos(), r * theta.sin()]);
                volume.push(v);
            }
        }
        let outer = self.outer_radius();
        let domain = Domain::new([-outer, -outer], [outer, outer], [false, false])?;
        Cloud::new(domain, x, volume, sigma)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polar_cloud_tiles_the_annulus_with_square_cells() {
        let polar =
            PolarCloud::new(120, 0.5, 0.5 * (1.5 * std::f64::consts::PI).exp(), 1.0).unwrap();
        // The paper's count: 120 around, 10800 in all (Section 4.4).
        assert_eq!((polar.n_rings, polar.len()), (90, 10800));
        let c = polar.build(1.5).unwrap();
        assert_eq!(c.len(), 10800);
        let total: f64 = c.volume.iter().sum();
        let annulus = std::f64::consts::PI * (polar.outer_radius().powi(2) - 0.25);
        assert!(
            (total / annulus - 1.0).abs() < 1e-12,
            "{total} vs {annulus}"
        );
        // First ring: radial spacing over arc spacing is 1 (square cells).
        let dtheta = 2.0 * std::f64::consts::PI / 120.0;
        let (r0, r1) = (c.x[0][0], c.x[120][0]);
        assert!(((r1 - r0) / (r0 * dtheta) - 1.0).abs() < 0.03);
        assert!(
            c.x[60][0] < 0.0 && c.x[60][1].abs() < 1e-15,
            "a particle at theta = pi"
        );
        assert!(PolarCloud::new(120, 0.5, 0.4, 1.0).is_err());
        assert!(PolarCloud::new(4, 0.5, 5.0, 1.0).is_err());
    }

    #[test]
    fn polar_cloud_with_given_rings_ends_at_the_outer_radius() {
        let polar = PolarCloud::with_rings(120, 0.5, 20.0, 90).unwrap();
        assert_eq!(polar.len(), 10800);
        assert!((polar.outer_radius() / 20.0 - 1.0).abs() < 1e-13);
        // Aspect ln(40) / (90 * 2 pi / 120) = 0.783; `new` at that aspect gives the same cloud.
        assert!(
            (polar.aspect() - 40f64.ln() * 120.0 / (180.0 * std::f64::consts::PI)).abs() < 1e-12
        );
        assert_eq!(
            PolarCloud::new(120, 0.5, 20.0, polar.aspect()).unwrap(),
            polar
        );
        assert!(PolarCloud::with_rings(120, 0.5, 20.0, 0).is_err());
        assert!(PolarCloud::with_rings(120, 0.5, 0.4, 90).is_err());
    }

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
