//! The particles a rank needs besides its own: every particle within reach
//! of an owned one. Owned particle i's rate (eq. 10) reads its pairs' faces;
//! a pair (i, j) exists when j is in i's support or i in j's (2h of either,
//! periodic images included, as [`Neighbours`] finds them), and its face
//! reads the MLS fits of i and j (eq. 16, and the face gradients of eq. 17),
//! each fit reading the values on its own support. So the reach is two
//! steps: the pair partners of the owned particles, whose supports must be
//! complete ([`Halo::complete`]), and then their supports.

use crate::neighbours::Neighbours;

/// A rank's particles: its own and its halo copies, by global index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Halo {
    /// Global indices of the rank's particles, owned and halo, increasing:
    /// the local order keeps the global order, so that every neighbour list
    /// and every sum over one is taken in the single-process order.
    pub particles: Vec<usize>,
    /// Whether each of `particles` is owned.
    pub owned: Vec<bool>,
    /// Whether each of `particles` has its whole support on the rank: the
    /// owned ones and their pair partners, whose MLS operators and fits the
    /// owned rates read. The others are values only.
    pub complete: Vec<bool>,
}

impl Halo {
    /// The halo of the particles marked in `owned` (one flag per particle of
    /// the cloud `neighbours` were searched on).
    pub fn new<const D: usize>(neighbours: &Neighbours<D>, owned: &[bool]) -> Self {
        let n = neighbours.len();
        assert_eq!(owned.len(), n, "one owned flag per particle");
        // Step one: the owned particles and their pair partners, both ways.
        let mut complete = owned.to_vec();
        for j in 0..n {
            let partner = |&k: &u32| owned[k as usize];
            if owned[j] {
                for &k in neighbours.of(j) {
                    complete[k as usize] = true;
                }
            } else if neighbours.of(j).iter().any(partner) {
                complete[j] = true;
            }
        }
        // Step two: the supports of those.
        let mut local = complete.clone();
        for j in (0..n).filter(|&j| complete[j]) {
            for &k in neighbours.of(j) {
                local[k as usize] = true;
            }
        }
        let particles: Vec<usize> = (0..n).filter(|&i| local[i]).collect();
        Self {
            owned: particles.iter().map(|&i| owned[i]).collect(),
            complete: particles.iter().map(|&i| complete[i]).collect(),
            particles,
        }
    }

    /// Number of particles on the rank, owned and halo.
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// True when the rank has no particle.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// Number of halo copies: particles on the rank that it does not own.
    pub fn copies(&self) -> usize {
        self.owned.iter().filter(|&&o| !o).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::{Cloud, Domain, Point};
    use crate::neighbours::SUPPORT_RADIUS;
    use crate::parallel::Decomposition;

    /// Whether j is in i's support, by distance to the nearest image.
    fn supports<const D: usize>(c: &Cloud<D>, i: usize, j: usize) -> bool {
        let s: Point<D> = c.domain.separation(&c.x[i], &c.x[j]);
        let r = SUPPORT_RADIUS * c.h[i];
        s.iter().map(|v| v * v).sum::<f64>() <= r * r
    }

    /// The halo by brute force over all pairs of particles.
    fn brute_force<const D: usize>(c: &Cloud<D>, owned: &[bool]) -> (Vec<bool>, Vec<bool>) {
        let n = c.len();
        let complete: Vec<bool> = (0..n)
            .map(|j| (0..n).any(|i| owned[i] && (i == j || supports(c, i, j) || supports(c, j, i))))
            .collect();
        let local = (0..n)
            .map(|k| (0..n).any(|j| complete[j] && supports(c, j, k)))
            .collect();
        (complete, local)
    }

    /// Checks each rank's halo against the brute force; returns the largest
    /// number of particles a rank holds.
    fn check<const D: usize>(c: &Cloud<D>, ranks: usize) -> usize {
        let nb = Neighbours::search_cells(c).unwrap();
        let dec = Decomposition::new(c, &nb, ranks).unwrap();
        let mut largest = 0;
        for r in 0..ranks {
            let owned: Vec<bool> = (0..c.len()).map(|i| dec.owner(i) == r).collect();
            let halo = Halo::new(&nb, &owned);
            let (complete, local) = brute_force(c, &owned);
            let expected: Vec<usize> = (0..c.len()).filter(|&i| local[i]).collect();
            assert_eq!(halo.particles, expected, "rank {r} of {ranks}");
            for (k, &i) in halo.particles.iter().enumerate() {
                assert_eq!(halo.complete[k], complete[i], "particle {i}");
                assert_eq!(halo.owned[k], owned[i], "particle {i}");
            }
            assert!(halo.copies() > 0, "rank {r} of {ranks} has copies");
            largest = largest.max(halo.len());
        }
        largest
    }

    #[test]
    fn halo_is_exactly_what_is_within_reach_2d() {
        let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
        let c = Cloud::jittered(dom, [30, 30], 1.5, 0.4, 3).unwrap();
        // The reach, 4h = 0.2 each side, leaves part of the cloud off each rank.
        assert!(check(&c, 2) < c.len());
        assert!(check(&c, 5) < c.len());
    }

    #[test]
    fn halo_is_exactly_what_is_within_reach_3d_with_varying_h() {
        let dom = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
        let mut c = Cloud::jittered(dom, [12, 12, 12], 1.3, 0.3, 5).unwrap();
        // Volumes (so h) varying by ±20 %: supports differ, pairs are one-sided.
        for (i, v) in c.volume.iter_mut().enumerate() {
            *v *= 1.0 + 0.2 * (i as f64 * 0.37).sin();
        }
        c.update_smoothing_lengths();
        // The reach, 4h = 0.43 each side, spans most of the box at this
        // size: here the halo's members are checked, not its size.
        check(&c, 2);
        check(&c, 3);
    }

    #[test]
    fn one_rank_owns_everything_without_copies() {
        let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
        let c = Cloud::lattice(dom, [10, 10], 1.5).unwrap();
        let nb = Neighbours::search_cells(&c).unwrap();
        let halo = Halo::new(&nb, &vec![true; c.len()]);
        assert_eq!(halo.particles, (0..c.len()).collect::<Vec<_>>());
        assert_eq!(halo.copies(), 0);
    }
}
