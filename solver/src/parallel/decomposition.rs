//! The particles cut into one contiguous range of the Morton curve
//! ([`morton`](super::morton)) per rank, the ranges weighted by each
//! particle's neighbour count (the work of its fit and its faces), so that
//! every rank gets about the same work and a compact piece of the domain.

use super::morton;
use crate::cloud::Cloud;
use crate::error::{Result, SolverError};
use crate::neighbours::Neighbours;
use std::ops::Range;

/// Which rank owns each particle: rank r owns `order[ranges[r].clone()]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decomposition {
    /// The particle indices along the Morton curve.
    order: Vec<usize>,
    /// Rank r's range of `order`; the ranges are contiguous and in rank order.
    ranges: Vec<Range<usize>>,
    /// The owner of each particle.
    owner: Vec<usize>,
}

/// The work weight of particle i: its neighbours, and one for itself.
pub(crate) fn weight<const D: usize>(neighbours: &Neighbours<D>, i: usize) -> u64 {
    neighbours.count(i) as u64 + 1
}

impl Decomposition {
    /// Cuts the Morton order of `cloud` into `ranks` contiguous ranges of
    /// about equal weight ([`Decomposition::imbalance`] bounds the error):
    /// the range of rank r starts at the first particle whose preceding
    /// weight reaches `r W / ranks`, each range holding one particle at
    /// least. Errors: no rank, or more ranks than particles.
    pub fn new<const D: usize>(
        cloud: &Cloud<D>,
        neighbours: &Neighbours<D>,
        ranks: usize,
    ) -> Result<Self> {
        let n = cloud.len();
        if ranks == 0 || ranks > n {
            return Err(SolverError::invalid(
                "ranks",
                ranks,
                format!("one rank at least and at most one per particle ({n} particles)"),
            ));
        }
        let order = morton::order(&cloud.domain, &cloud.x);
        let weights: Vec<u64> = order.iter().map(|&i| weight(neighbours, i)).collect();
        let total: u64 = weights.iter().sum();
        // starts[r]: the first position whose preceding weight is >= r W / ranks.
        let mut starts = Vec::with_capacity(ranks + 1);
        let mut before = 0u64;
        let mut k = 0;
        for r in 0..ranks {
            while k < n && before * (ranks as u64) < r as u64 * total {
                before += weights[k];
                k += 1;
            }
            // Keep a particle for every rank on either side.
            let prev = starts.last().map_or(0, |&s: &usize| s + 1);
            starts.push(k.max(prev).min(n - (ranks - r)));
        }
        starts.push(n);
        let ranges: Vec<Range<usize>> = starts.windows(2).map(|w| w[0]..w[1]).collect();
        let mut owner = vec![0; n];
        for (r, range) in ranges.iter().enumerate() {
            for &i in &order[range.clone()] {
                owner[i] = r;
            }
        }
        Ok(Self {
            order,
            ranges,
            owner,
        })
    }

    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.ranges.len()
    }

    /// The rank that owns particle i.
    pub fn owner(&self, i: usize) -> usize {
        self.owner[i]
    }

    /// The particles rank r owns, in increasing index.
    pub fn owned(&self, rank: usize) -> Vec<usize> {
        let mut owned = self.order[self.ranges[rank].clone()].to_vec();
        owned.sort_unstable();
        owned
    }

    /// The first particle of rank r's range along the curve: the key of its
    /// position starts the rank's range of Morton keys
    /// ([`Splitters`](super::migration::Splitters)).
    pub fn first(&self, rank: usize) -> usize {
        self.order[self.ranges[rank].start]
    }

    /// The weight of each rank's range.
    pub fn weights<const D: usize>(&self, neighbours: &Neighbours<D>) -> Vec<u64> {
        self.ranges
            .iter()
            .map(|range| {
                self.order[range.clone()]
                    .iter()
                    .map(|&i| weight(neighbours, i))
                    .sum()
            })
            .collect()
    }

    /// The largest deviation of a rank's weight from the mean `W / ranks`,
    /// relative to the mean. The cut guarantees it at most
    /// `w_max ranks / W`, one particle's weight over the mean.
    pub fn imbalance<const D: usize>(&self, neighbours: &Neighbours<D>) -> f64 {
        let weights = self.weights(neighbours);
        let mean = weights.iter().sum::<u64>() as f64 / weights.len() as f64;
        weights
            .iter()
            .map(|&w| (w as f64 - mean).abs() / mean)
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::Domain;

    fn cloud(n: usize) -> Cloud<2> {
        let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
        Cloud::jittered(dom, [n, n], 1.5, 0.4, 7).unwrap()
    }

    #[test]
    fn ranges_cover_every_particle_once() {
        let c = cloud(16);
        let nb = Neighbours::search_cells(&c).unwrap();
        for ranks in [1, 2, 3, 7] {
            let dec = Decomposition::new(&c, &nb, ranks).unwrap();
            let mut seen = vec![0; c.len()];
            for r in 0..ranks {
                let owned = dec.owned(r);
                assert!(!owned.is_empty());
                for &i in &owned {
                    seen[i] += 1;
                    assert_eq!(dec.owner(i), r);
                }
            }
            assert!(seen.iter().all(|&s| s == 1), "{ranks} ranks");
        }
    }

    #[test]
    fn ranks_balance_within_one_particle_weight() {
        let c = cloud(24);
        let nb = Neighbours::search_cells(&c).unwrap();
        let w_max = (0..c.len()).map(|i| weight(&nb, i)).max().unwrap() as f64;
        let total: u64 = (0..c.len()).map(|i| weight(&nb, i)).sum();
        for ranks in [2, 3, 5, 8] {
            let dec = Decomposition::new(&c, &nb, ranks).unwrap();
            let bound = w_max * ranks as f64 / total as f64;
            let imbalance = dec.imbalance(&nb);
            assert!(imbalance <= bound, "{ranks} ranks: {imbalance} > {bound}");
            assert!(imbalance < 0.02, "{ranks} ranks: {imbalance}");
        }
    }

    #[test]
    fn deterministic() {
        let c = cloud(12);
        let nb = Neighbours::search_cells(&c).unwrap();
        let a = Decomposition::new(&c, &nb, 3).unwrap();
        assert_eq!(a, Decomposition::new(&c, &nb, 3).unwrap());
    }

    #[test]
    fn every_rank_gets_a_particle_with_one_rank_per_particle() {
        // One rank per particle: the cut by weight alone would leave ranks empty.
        let c = cloud(8);
        let nb = Neighbours::search_cells(&c).unwrap();
        let dec = Decomposition::new(&c, &nb, c.len()).unwrap();
        assert!((0..c.len()).all(|r| dec.owned(r).len() == 1));
    }

    #[test]
    fn more_ranks_than_particles_is_refused() {
        let c = cloud(8);
        let nb = Neighbours::search_cells(&c).unwrap();
        let err = Decomposition::new(&c, &nb, 65).unwrap_err().to_string();
        assert!(
            err.contains("ranks") && err.contains("64 particles") && !err.contains('\n'),
            "{err}"
        );
        assert!(Decomposition::new(&c, &nb, 0).is_err());
    }
}
