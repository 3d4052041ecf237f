//! Moving particles between ranks (issue 25): in a run whose particles move
//! (Lagrangian), each rank owns a range of the Morton curve
//! ([`Splitters`]); after every step the particles that left it go to the
//! rank whose range they entered ([`migrate`]), and when the ranks' work
//! drifts apart by more than a threshold the curve is cut again
//! ([`Splitters::recut`]), without any rank holding the whole cloud.
//! Which rank owns a particle never changes its numbers: every owned rate
//! is summed in the single-process order whoever owns it.

use super::decomposition::Decomposition;
use super::morton;
use super::ranks::Ranks;
use crate::cloud::{Cloud, Domain, Point};
use crate::physics::State;

/// f64 values per particle in a message: position, volume, state, weight.
const fn per_particle<const D: usize>() -> usize {
    2 * D + 4
}

/// A rank's own particles, in increasing global index, with what a step
/// carries from one rank to another.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Owned<const D: usize> {
    /// Global indices, increasing.
    pub global: Vec<usize>,
    /// Positions.
    pub x: Vec<Point<D>>,
    /// Volumes.
    pub volume: Vec<f64>,
    /// Conservative states.
    pub states: Vec<State<D>>,
    /// Work weights (neighbours and one, as in [`Decomposition`]).
    pub weight: Vec<u64>,
}

impl<const D: usize> Owned<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.global.len()
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.global.is_empty()
    }

    /// The messages sending particles `lists[r]` (indices into `self`,
    /// increasing) to rank r: their global indices, and their values.
    pub fn pack(&self, lists: &[Vec<usize>]) -> (Vec<Vec<u64>>, Vec<Vec<f64>>) {
        let globals = lists
            .iter()
            .map(|l| l.iter().map(|&m| self.global[m] as u64).collect())
            .collect();
        let values = lists
            .iter()
            .map(|l| {
                let mut message = Vec::with_capacity(l.len() * per_particle::<D>());
                for &m in l {
                    message.extend_from_slice(&self.x[m]);
                    message.push(self.volume[m]);
                    message.extend(self.states[m].to_vec());
                    message.push(self.weight[m] as f64);
                }
                message
            })
            .collect();
        (globals, values)
    }

    /// The particles of received messages (each message's indices
    /// increasing, no index in two), merged in increasing global index.
    pub fn unpack(globals: &[Vec<u64>], values: &[Vec<f64>]) -> Self {
        let mut all: Vec<(u64, &[f64])> = globals
            .iter()
            .zip(values)
            .flat_map(|(g, v)| g.iter().copied().zip(v.chunks_exact(per_particle::<D>())))
            .collect();
        all.sort_unstable_by_key(|&(g, _)| g);
        let mut owned = Self::default();
        for (g, v) in all {
            owned.global.push(g as usize);
            owned.x.push(std::array::from_fn(|d| v[d]));
            owned.volume.push(v[D]);
            owned.states.push(State {
                rho: v[D + 1],
                mom: std::array::from_fn(|d| v[D + 2 + d]),
                energy: v[2 * D + 2],
            });
            owned.weight.push(v[2 * D + 3] as u64);
        }
        owned
    }
}

/// The Morton-key ranges of the ranks: rank r owns the keys from
/// `keys[r - 1]` (0 for rank 0) up to, not including, `keys[r]` (all the
/// rest for the last rank).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Splitters {
    keys: Vec<u64>,
}

impl Splitters {
    /// The ranges of `decomposition` of `cloud`: each rank's starts at the
    /// key of its first particle.
    pub fn of<const D: usize>(decomposition: &Decomposition, cloud: &Cloud<D>) -> Self {
        let keys = (1..decomposition.ranks())
            .map(|r| morton::key(&cloud.domain, &cloud.x[decomposition.first(r)]))
            .collect();
        Self { keys }
    }

    /// The rank owning Morton key `key`.
    pub fn owner(&self, key: u64) -> usize {
        self.keys.partition_point(|&s| s <= key)
    }

    /// The cut of [`Decomposition::new`] on the particles as the ranks own
    /// them now, each within its range (after [`migrate`]): along the curve
    /// (the ranks' own in rank order, each sorted by key and index), rank r
    /// starts at the particle whose weight interval holds `r W / ranks`.
    /// Each cut is found by the rank holding that particle and sent to all.
    pub fn recut<const D: usize>(
        owned: &Owned<D>,
        domain: &Domain<D>,
        ranks: &(impl Ranks + ?Sized),
    ) -> Self {
        let size = ranks.size();
        let mut along: Vec<(u64, usize)> = (0..owned.len())
            .map(|m| (morton::key(domain, &owned.x[m]), m))
            .collect();
        along.sort_unstable_by_key(|&(key, m)| (key, owned.global[m]));
        let weights = rank_totals(owned, ranks).0;
        let total: u64 = weights.iter().sum();
        let mut before: u64 = weights[..ranks.rank()].iter().sum();
        let mut claims = Vec::new();
        let size_u = size as u128;
        for &(key, m) in &along {
            let w = owned.weight[m];
            for t in 1..size {
                let target = t as u128 * total as u128;
                if before as u128 * size_u <= target && target < (before + w) as u128 * size_u {
                    claims.extend([t as u64, key]);
                }
            }
            before += w;
        }
        let mut keys = vec![0; size - 1];
        for message in ranks.all_to_all_u64(&vec![claims; size]) {
            for pair in message.chunks_exact(2) {
                keys[pair[0] as usize - 1] = pair[1];
            }
        }
        Self { keys }
    }
}

/// Each rank's total weight and particle count, on every rank (exact: sums
/// of integers below 2^53).
pub fn rank_totals<const D: usize>(
    owned: &Owned<D>,
    ranks: &(impl Ranks + ?Sized),
) -> (Vec<u64>, Vec<u64>) {
    let size = ranks.size();
    let mut share = vec![0.0; 2 * size];
    share[ranks.rank()] = owned.weight.iter().sum::<u64>() as f64;
    share[size + ranks.rank()] = owned.len() as f64;
    let all = ranks.sum(&share);
    let whole = |v: &[f64]| v.iter().map(|&x| x as u64).collect();
    (whole(&all[..size]), whole(&all[size..]))
}

/// The largest deviation of a rank's weight from the mean, relative to the
/// mean ([`Decomposition::imbalance`]); infinite when a rank owns nothing.
pub fn imbalance<const D: usize>(owned: &Owned<D>, ranks: &(impl Ranks + ?Sized)) -> f64 {
    let (weights, counts) = rank_totals(owned, ranks);
    if counts.contains(&0) {
        return f64::INFINITY;
    }
    let mean = weights.iter().sum::<u64>() as f64 / weights.len() as f64;
    weights
        .iter()
        .map(|&w| (w as f64 - mean).abs() / mean)
        .fold(0.0, f64::max)
}

/// Sends every particle of `owned` whose key is outside this rank's range
/// to its owner by `splitters`, and takes those that came in; returns the
/// rank's particles and how many left it.
pub fn migrate<const D: usize>(
    owned: Owned<D>,
    splitters: &Splitters,
    domain: &Domain<D>,
    ranks: &(impl Ranks + ?Sized),
) -> (Owned<D>, usize) {
    let mut lists = vec![Vec::new(); ranks.size()];
    for (m, x) in owned.x.iter().enumerate() {
        lists[splitters.owner(morton::key(domain, x))].push(m);
    }
    let left = owned.len() - lists[ranks.rank()].len();
    let (globals, values) = owned.pack(&lists);
    let globals = ranks.all_to_all_u64(&globals);
    let values = ranks.all_to_all_f64(&values);
    (Owned::unpack(&globals, &values), left)
}

/// Every rank's `owned` on rank 0, merged in global order (`None` on the
/// other ranks): for output and checkpoints, the one place a rank holds
/// every particle.
pub fn gather<const D: usize>(owned: Owned<D>, ranks: &(impl Ranks + ?Sized)) -> Option<Owned<D>> {
    let mut lists = vec![Vec::new(); ranks.size()];
    lists[0] = (0..owned.len()).collect();
    let (globals, values) = owned.pack(&lists);
    let globals = ranks.all_to_all_u64(&globals);
    let values = ranks.all_to_all_f64(&values);
    (ranks.rank() == 0).then(|| Owned::unpack(&globals, &values))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::Neighbours;
    use crate::parallel::Alone;

    #[test]
    fn splitters_own_what_the_decomposition_gives_each_rank() {
        let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
        let c = Cloud::jittered(dom, [20, 20], 1.5, 0.4, 9).unwrap();
        let nb = Neighbours::search_cells(&c).unwrap();
        let dec = Decomposition::new(&c, &nb, 5).unwrap();
        let splitters = Splitters::of(&dec, &c);
        for i in 0..c.len() {
            let key = morton::key(&c.domain, &c.x[i]);
            assert_eq!(splitters.owner(key), dec.owner(i), "particle {i}");
        }
    }

    #[test]
    fn pack_and_unpack_keep_every_value_and_sort_by_index() {
        let owned = Owned::<2> {
            global: vec![3, 8],
            x: vec![[0.1, 0.2], [0.3, 0.4]],
            volume: vec![0.5, 0.25],
            states: vec![
                State {
                    rho: 1.0,
                    mom: [2.0, 3.0],
                    energy: 4.0,
                },
                State {
                    rho: 5.0,
                    mom: [6.0, 7.0],
                    energy: 8.0,
                },
            ],
            weight: vec![13, 21],
        };
        // Particle 8 in the first message, 3 in the second.
        let (g, v) = owned.pack(&[vec![1], vec![0]]);
        assert_eq!(Owned::unpack(&g, &v), owned);
        let (moved, left) = migrate(owned.clone(), &Splitters { keys: vec![] }, &dom(), &Alone);
        assert_eq!((moved, left), (owned, 0));
    }

    fn dom() -> Domain<2> {
        Domain::periodic([0.0; 2], [1.0; 2]).unwrap()
    }
}
