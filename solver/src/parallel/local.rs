//! A rank's particles and the geometry on them ([`Local`]): cut from the
//! whole initial cloud, or, when the particles have moved, gathered again
//! around the rank's own from the ranks owning them ([`Local::around`]):
//! every particle within two supports of an owned one is sent, found by a
//! grid of cells of that size, and the exact [`Halo`] taken out of them.

use super::decomposition::Decomposition;
use super::halo::Halo;
use super::migration::Owned;
use super::ranks::Ranks;
use crate::cloud::{smoothing_length, Cloud, Domain, Point};
use crate::error::{Result, SolverError};
use crate::neighbours::{Neighbours, SUPPORT_RADIUS};
use crate::physics::State;
use crate::scheme::{Geometry, SchemeOptions};

/// A rank's particles, owned and halo copies, in global order, with their
/// states and the geometry built on them.
#[derive(Clone)]
pub(crate) struct Local<const D: usize> {
    pub cloud: Cloud<D>,
    pub states: Vec<State<D>>,
    pub halo: Halo,
    /// Local indices of the owned particles, increasing.
    pub owned: Vec<usize>,
    pub geometry: Geometry<D>,
}

/// Relative margin on the reach of [`Local::around`], above the round-off
/// of the support radius (1e-10 in the neighbour search).
const REACH_MARGIN: f64 = 1e-6;

impl<const D: usize> Local<D> {
    /// The part of rank `rank` of the whole `cloud` and `states` cut by
    /// `decomposition` (whose neighbours are `neighbours`), and the owner of
    /// each of its particles.
    pub fn cut(
        (cloud, states): (&Cloud<D>, &[State<D>]),
        (neighbours, decomposition): (&Neighbours<D>, &Decomposition),
        options: &SchemeOptions,
        rank: usize,
    ) -> Result<(Self, Vec<usize>)> {
        let owned: Vec<bool> = (0..cloud.len())
            .map(|i| decomposition.owner(i) == rank)
            .collect();
        let halo = Halo::new(neighbours, &owned);
        let owner = halo
            .particles
            .iter()
            .map(|&g| decomposition.owner(g))
            .collect();
        let local = cloud.subset(&halo.particles);
        let geometry = Geometry::build_partial(&local, options, &halo.complete)?;
        let part = Self {
            states: halo.particles.iter().map(|&g| states[g]).collect(),
            cloud: local,
            owned: (0..halo.len()).filter(|&k| halo.owned[k]).collect(),
            halo,
            geometry,
        };
        Ok((part, owner))
    }

    /// The owned particles, their work weights from the current geometry.
    pub fn owned_part(&self) -> Owned<D> {
        let nb = &self.geometry.neighbours;
        Owned {
            global: self.owned.iter().map(|&k| self.halo.particles[k]).collect(),
            x: self.owned.iter().map(|&k| self.cloud.x[k]).collect(),
            volume: self.owned.iter().map(|&k| self.cloud.volume[k]).collect(),
            states: self.owned.iter().map(|&k| self.states[k]).collect(),
            weight: self.owned.iter().map(|&k| nb.count(k) as u64 + 1).collect(),
        }
    }

    /// The rank's part around its own particles `owned` (sigma `sigma` in
    /// the periodic `domain`): every rank sends the particles in the cells
    /// next to another's, the rank keeps the [`Halo`] of its own among them
    /// and builds the geometry. A failure on any rank fails every rank.
    pub fn around(
        owned: &Owned<D>,
        (domain, sigma): (&Domain<D>, f64),
        options: &SchemeOptions,
        ranks: &(impl Ranks + ?Sized),
    ) -> Result<Self> {
        let h = |v: f64| smoothing_length::<D>(sigma, v);
        let h_max = -ranks.min(-owned.volume.iter().map(|&v| h(v)).fold(0.0, f64::max));
        let cells = Cells::new(domain, 2.0 * SUPPORT_RADIUS * h_max * (1.0 + REACH_MARGIN));
        let (globals, values) = owned.pack(&cells.recipients(&owned.x, ranks));
        let nearby = Owned::unpack(
            &ranks.all_to_all_u64(&globals),
            &ranks.all_to_all_f64(&values),
        );
        let mine = |g: &usize| owned.global.binary_search(g).is_ok();
        let candidates = Cloud {
            domain: domain.clone(),
            h: nearby.volume.iter().map(|&v| h(v)).collect(),
            x: nearby.x,
            volume: nearby.volume,
            sigma,
        };
        let built = Neighbours::search_cells(&candidates).and_then(|nb| {
            let flags: Vec<bool> = nearby.global.iter().map(mine).collect();
            let halo = Halo::new(&nb, &flags);
            let cloud = candidates.subset(&halo.particles);
            let geometry = Geometry::build_partial(&cloud, options, &halo.complete)?;
            let states = halo.particles.iter().map(|&c| nearby.states[c]).collect();
            let halo = Halo {
                particles: halo.particles.iter().map(|&c| nearby.global[c]).collect(),
                ..halo
            };
            Ok(Self {
                states,
                owned: (0..halo.len()).filter(|&k| halo.owned[k]).collect(),
                cloud,
                halo,
                geometry,
            })
        });
        agree(built, ranks)
    }
}

/// `result` if every rank has succeeded; otherwise an error on every rank
/// (the failing ones return their own).
fn agree<T>(result: Result<T>, ranks: &(impl Ranks + ?Sized)) -> Result<T> {
    let all_ok = ranks.min(if result.is_ok() { 1.0 } else { 0.0 }) == 1.0;
    match result {
        Ok(_) if !all_ok => Err(SolverError::invalid(
            "geometry",
            "another rank",
            "could not be built there on the moved particles (its own error names why)",
        )),
        r => r,
    }
}

/// A grid of cells of side `reach` at least over a periodic domain: two
/// particles within `reach` of each other lie in neighbouring cells.
struct Cells<const D: usize> {
    lo: Point<D>,
    lengths: Point<D>,
    /// Cells along each axis.
    n: [usize; D],
}

impl<const D: usize> Cells<D> {
    fn new(domain: &Domain<D>, reach: f64) -> Self {
        let lengths = domain.lengths();
        Self {
            lo: domain.lo,
            lengths,
            n: std::array::from_fn(|d| ((lengths[d] / reach).floor() as usize).max(1)),
        }
    }

    /// The cell of x, along each axis.
    fn cell(&self, x: &Point<D>) -> [usize; D] {
        std::array::from_fn(|d| {
            let t = (x[d] - self.lo[d]) / self.lengths[d];
            ((t * self.n[d] as f64).floor().max(0.0) as usize).min(self.n[d] - 1)
        })
    }

    /// The number of a cell.
    fn id(&self, c: &[usize; D]) -> u64 {
        (0..D)
            .rev()
            .fold(0u64, |id, d| id * self.n[d] as u64 + c[d] as u64)
    }

    /// The cells next to c (c included, periodic), sorted, each once.
    fn next_to(&self, c: &[usize; D]) -> Vec<u64> {
        let mut ids = Vec::with_capacity(3usize.pow(D as u32));
        for offset in 0..3usize.pow(D as u32) {
            let shifted: [usize; D] = std::array::from_fn(|d| {
                let step = (offset / 3usize.pow(d as u32)) % 3;
                (c[d] + self.n[d] + step - 1) % self.n[d]
            });
            ids.push(self.id(&shifted));
        }
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// For each rank, the particles at `x` (a rank's own) that lie next to
    /// a cell holding that rank's own particles: everything another rank
    /// might need (this rank's own included, sent to itself). One
    /// all-to-all of the ranks' occupied cells.
    fn recipients(&self, x: &[Point<D>], ranks: &(impl Ranks + ?Sized)) -> Vec<Vec<usize>> {
        let cells: Vec<[usize; D]> = x.iter().map(|p| self.cell(p)).collect();
        let mut occupied: Vec<u64> = cells.iter().map(|c| self.id(c)).collect();
        occupied.sort_unstable();
        occupied.dedup();
        let theirs = ranks.all_to_all_u64(&vec![occupied; ranks.size()]);
        let mut lists = vec![Vec::new(); ranks.size()];
        for (m, c) in cells.iter().enumerate() {
            let near = self.next_to(c);
            for (r, list) in lists.iter_mut().enumerate() {
                if near.iter().any(|id| theirs[r].binary_search(id).is_ok()) {
                    list.push(m);
                }
            }
        }
        lists
    }
}
