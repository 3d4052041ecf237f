//! Neighbour search: for each particle i, every particle j with
//! `|x_j - x_i| <= 2 h_i` (its MLS support, self included), found with a kiddo
//! k-d tree and periodic images, stored as compact CSR lists.

use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use rayon::prelude::*;

mod cell_grid;
use cell_grid::CellGrid;

/// Relative slack on the support radius so that lattice points lying exactly
/// on the circle `r = 2h` are counted whatever the rounding of `h`.
const RADIUS_SLACK: f64 = 1e-10;

/// Support radius of particle i in units of `h_i` (the weight vanishes at q = 2).
pub const SUPPORT_RADIUS: f64 = 2.0;

/// Gather lists of neighbours in CSR form, each list sorted by particle index.
#[derive(Clone, Debug, PartialEq)]
pub struct Neighbours<const D: usize> {
    /// `offsets[i]..offsets[i + 1]` are the slots of particle i.
    offsets: Vec<usize>,
    /// Neighbour index of each slot.
    index: Vec<u32>,
    /// `x_j - x_i` of each slot, with the periodic image of j taken.
    separation: Vec<Point<D>>,
}

impl<const D: usize> Neighbours<D> {
    /// Finds every particle's support with a k-d tree (kiddo), querying the
    /// periodic images of each particle near a periodic face. The reference
    /// search: [`Neighbours::search_cells`] gives the same lists, bit for bit.
    pub fn search(cloud: &Cloud<D>) -> Result<Self> {
        check_cloud(cloud)?;
        let tree: ImmutableKdTree<f64, u32, D, 32> = ImmutableKdTree::new_from_slice(&cloud.x);
        let lengths = cloud.domain.lengths();
        let mut lists = Self::empty();
        lists.gather_into(cloud.len(), |i, found| {
            let xi = cloud.x[i];
            let r = support_radius(cloud, i);
            for_each_image(cloud, &xi, r, &lengths, |shift| {
                let q: Point<D> = std::array::from_fn(|d| xi[d] + shift[d]);
                for hit in tree.within_unsorted::<SquaredEuclidean>(&q, r * r) {
                    let j = hit.item as usize;
                    let s: Point<D> = std::array::from_fn(|d| cloud.x[j][d] - q[d]);
                    found.push((hit.item, s));
                }
            });
        });
        Ok(lists)
    }

    /// The lists of [`Neighbours::search`], found with a uniform grid of cells
    /// (a cell list): faster on the nearly uniform clouds of the scheme. The
    /// periodic images, the distance test and the separations are those of
    /// the k-d tree search, so the result is identical.
    pub fn search_cells(cloud: &Cloud<D>) -> Result<Self> {
        let mut lists = Self::empty();
        lists.search_cells_into(cloud)?;
        Ok(lists)
    }

    /// No particles: the lists [`Neighbours::search_cells_into`] fills.
    pub fn empty() -> Self {
        Self {
            offsets: vec![0],
            index: Vec::new(),
            separation: Vec::new(),
        }
    }

    /// [`Neighbours::search_cells`] on a (moved) cloud into these lists'
    /// buffers, which keep their room: a Lagrangian stage's lists take the
    /// memory of the previous stage's, nothing allocated where they did not
    /// grow. The same lists, bit for bit.
    pub fn search_cells_into(&mut self, cloud: &Cloud<D>) -> Result<()> {
        check_cloud(cloud)?;
        let grid = CellGrid::new(cloud);
        let lengths = cloud.domain.lengths();
        self.gather_into(cloud.len(), |i, found| {
            let xi = cloud.x[i];
            let r = support_radius(cloud, i);
            for_each_image(cloud, &xi, r, &lengths, |shift| {
                let q: Point<D> = std::array::from_fn(|d| xi[d] + shift[d]);
                grid.within(&q, r, found);
            });
        });
        Ok(())
    }

    /// The same lists by testing every pair: O(n²), for tests and tiny clouds.
    pub fn brute_force(cloud: &Cloud<D>) -> Result<Self> {
        check_box(cloud)?;
        let lists = (0..cloud.len())
            .map(|i| {
                let r = support_radius(cloud, i);
                (0..cloud.len())
                    .filter_map(|j| {
                        let s = cloud.domain.separation(&cloud.x[i], &cloud.x[j]);
                        (norm2(&s) <= r * r).then_some((j as u32, s))
                    })
                    .collect()
            })
            .collect();
        Ok(Self::from_lists(lists))
    }

    fn from_lists(lists: Vec<Vec<(u32, Point<D>)>>) -> Self {
        let mut offsets = Vec::with_capacity(lists.len() + 1);
        offsets.push(0);
        let total = lists.iter().map(Vec::len).sum();
        let mut index = Vec::with_capacity(total);
        let mut separation = Vec::with_capacity(total);
        for list in lists {
            for (j, s) in list {
                index.push(j);
                separation.push(s);
            }
            offsets.push(index.len());
        }
        Self {
            offsets,
            index,
            separation,
        }
    }

    /// The CSR lists of n particles, into these lists' buffers, from
    /// `query(i, found)`, which appends the neighbours of i (each once, in
    /// any order) to the empty `found`. Runs over fixed blocks of particles
    /// in parallel; each list is sorted by index.
    fn gather_into<F>(&mut self, n: usize, query: F)
    where
        F: Fn(usize, &mut Vec<(u32, Point<D>)>) + Sync,
    {
        let blocks: Vec<(Vec<usize>, Vec<u32>, Vec<Point<D>>)> = (0..n.div_ceil(GATHER_BLOCK))
            .into_par_iter()
            .map(|b| {
                let range = b * GATHER_BLOCK..n.min((b + 1) * GATHER_BLOCK);
                let mut found = Vec::new();
                let mut order: Vec<u64> = Vec::new();
                let range_len = range.len();
                let mut counts = Vec::with_capacity(range_len);
                let mut index = Vec::new();
                let mut separation = Vec::new();
                for i in range {
                    found.clear();
                    query(i, &mut found);
                    // Sort (index, position) keys: the indices are distinct, so
                    // this is the one order by index, and cheaper than moving
                    // the separations around.
                    order.clear();
                    order.extend(
                        found
                            .iter()
                            .enumerate()
                            .map(|(k, (j, _))| (u64::from(*j) << 32) | k as u64),
                    );
                    sort_keys(&mut order);
                    if counts.is_empty() {
                        // Room for the block, sized on its first particle.
                        let estimate = (found.len() + 4) * range_len;
                        index.reserve(estimate);
                        separation.reserve(estimate);
                    }
                    counts.push(found.len());
                    for &key in &order {
                        let (j, s) = found[(key & u64::from(u32::MAX)) as usize];
                        index.push(j);
                        separation.push(s);
                    }
                }
                (counts, index, separation)
            })
            .collect();
        let total = blocks.iter().map(|b| b.1.len()).sum();
        let Self {
            offsets,
            index,
            separation,
        } = self;
        offsets.clear();
        offsets.reserve(n + 1);
        offsets.push(0);
        index.clear();
        index.reserve(total);
        separation.clear();
        separation.reserve(total);
        for (counts, block_index, block_separation) in blocks {
            for c in counts {
                offsets.push(offsets[offsets.len() - 1] + c);
            }
            index.extend_from_slice(&block_index);
            separation.extend_from_slice(&block_separation);
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Heap bytes held: `8 (n + 1) + (4 + 8 D)` per slot.
    pub fn heap_bytes(&self) -> usize {
        self.offsets.capacity() * std::mem::size_of::<usize>()
            + self.index.capacity() * std::mem::size_of::<u32>()
            + self.separation.capacity() * std::mem::size_of::<Point<D>>()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of slots (directed pairs, self pairs included).
    pub fn total(&self) -> usize {
        self.index.len()
    }

    /// The slot range of particle i.
    #[inline]
    pub fn slots(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Number of neighbours of particle i, itself included.
    #[inline]
    pub fn count(&self, i: usize) -> usize {
        self.offsets[i + 1] - self.offsets[i]
    }

    /// Neighbour indices of particle i.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.slots(i)]
    }

    /// `x_j - x_i` for each neighbour of particle i.
    #[inline]
    pub fn separations(&self, i: usize) -> &[Point<D>] {
        &self.separation[self.slots(i)]
    }

    /// The neighbours j of particle i below index `below`, with `x_j - x`
    /// for a point `x` given by `offset = x_i - x`: the stencil of a fit
    /// centred on x over i's support (one-sided fits at a wall, whose
    /// particles below `n_fluid` are the fluid ones).
    pub fn seen_from(
        &self,
        i: usize,
        offset: &Point<D>,
        below: usize,
    ) -> (Vec<usize>, Vec<Point<D>>) {
        self.of(i)
            .iter()
            .zip(self.separations(i))
            .filter(|(&j, _)| (j as usize) < below)
            .map(|(&j, s)| (j as usize, std::array::from_fn(|d| s[d] + offset[d])))
            .unzip()
    }

    /// Slot of particle j in i's list, if j is in i's support.
    pub fn find(&self, i: usize, j: usize) -> Option<usize> {
        let list = self.of(i);
        list.binary_search(&(j as u32))
            .ok()
            .map(|k| self.offsets[i] + k)
    }
}

/// Sorts a short list that is nearly sorted (the cell scan meets the indices
/// almost in order on spatially ordered clouds) by insertion, falling back
/// to a general sort when the list turns out far from sorted.
#[inline]
fn sort_keys(v: &mut [u64]) {
    let mut moves = 0;
    for k in 1..v.len() {
        let x = v[k];
        let mut m = k;
        while m > 0 && v[m - 1] > x {
            v[m] = v[m - 1];
            m -= 1;
        }
        v[m] = x;
        moves += k - m;
        if moves > 4 * v.len() {
            v.sort_unstable();
            return;
        }
    }
}

/// Particles per parallel task of [`Neighbours::gather`].
const GATHER_BLOCK: usize = 256;

/// The support radius `2 h_i` (with the slack) of particle i.
#[inline]
fn support_radius<const D: usize>(cloud: &Cloud<D>, i: usize) -> f64 {
    SUPPORT_RADIUS * cloud.h[i] * (1.0 + RADIUS_SLACK)
}

#[inline]
fn norm2<const D: usize>(v: &Point<D>) -> f64 {
    v.iter().map(|c| c * c).sum()
}

/// The checks of both searches: the box and the u32 indices.
fn check_cloud<const D: usize>(cloud: &Cloud<D>) -> Result<()> {
    check_box(cloud)?;
    let n = cloud.len();
    if n > u32::MAX as usize {
        return Err(SolverError::invalid(
            "particles",
            n,
            "at most 2^32 - 1 are supported",
        ));
    }
    Ok(())
}

/// A support must not wrap onto itself: `2h` must stay below half the box on
/// every periodic axis, or a neighbour would be seen through two images.
fn check_box<const D: usize>(cloud: &Cloud<D>) -> Result<()> {
    let lengths = cloud.domain.lengths();
    for d in 0..D {
        if !cloud.domain.periodic[d] {
            continue;
        }
        if let Some(i) = (0..cloud.len()).find(|&i| SUPPORT_RADIUS * cloud.h[i] >= 0.5 * lengths[d])
        {
            return Err(SolverError::invalid(
                "h",
                cloud.h[i],
                format!(
                    "particle {i}: the support 2h must be smaller than half the periodic box \
                     (length {} along axis {d}); use more particles or a smaller sigma",
                    lengths[d]
                ),
            ));
        }
    }
    Ok(())
}

/// Calls `visit` with each shift of the query point that can reach a periodic
/// image of a neighbour: zero, and `±L_d` along the periodic axes whose faces
/// lie within r of x (and their combinations).
#[inline]
fn for_each_image<const D: usize>(
    cloud: &Cloud<D>,
    x: &Point<D>,
    r: f64,
    lengths: &Point<D>,
    mut visit: impl FnMut(&Point<D>),
) {
    // Up to three shifts per axis: 0, +L and -L.
    let mut options = [[0.0; 3]; D];
    let mut counts = [1usize; D];
    let mut images = 1;
    for d in 0..D {
        if !cloud.domain.periodic[d] {
            continue;
        }
        if x[d] - cloud.domain.lo[d] < r {
            options[d][counts[d]] = lengths[d];
            counts[d] += 1;
        }
        if cloud.domain.hi[d] - x[d] < r {
            options[d][counts[d]] = -lengths[d];
            counts[d] += 1;
        }
        images *= counts[d];
    }
    if images == 1 {
        visit(&[0.0; D]);
        return;
    }
    let mut choice = [0usize; D];
    for _ in 0..images {
        let shift: Point<D> = std::array::from_fn(|d| options[d][choice[d]]);
        visit(&shift);
        for d in 0..D {
            choice[d] += 1;
            if choice[d] < counts[d] {
                break;
            }
            choice[d] = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::Domain;

    fn assert_same<const D: usize>(a: &Neighbours<D>, b: &Neighbours<D>) {
        assert_eq!(a.len(), b.len());
        for i in 0..a.len() {
            assert_eq!(a.of(i), b.of(i), "particle {i}");
            for (sa, sb) in a.separations(i).iter().zip(b.separations(i)) {
                for d in 0..D {
                    assert!((sa[d] - sb[d]).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn kd_tree_matches_brute_force_periodic_and_bounded() {
        for periodic in [true, false] {
            let d1 = Domain::new([0.0], [4.0], [periodic]).unwrap();
            let c1 = Cloud::jittered(d1, [50], 1.5, 0.5, 1).unwrap();
            assert_same(
                &Neighbours::search(&c1).unwrap(),
                &Neighbours::brute_force(&c1).unwrap(),
            );
            let d2 = Domain::new([0.0, 0.0], [1.0, 2.0], [periodic, true]).unwrap();
            let c2 = Cloud::jittered(d2, [12, 20], 1.7, 0.5, 2).unwrap();
            assert_same(
                &Neighbours::search(&c2).unwrap(),
                &Neighbours::brute_force(&c2).unwrap(),
            );
            let d3 = Domain::new([0.0; 3], [1.0; 3], [periodic, false, true]).unwrap();
            let c3 = Cloud::jittered(d3, [8, 8, 8], 1.5, 0.3, 3).unwrap();
            assert_same(
                &Neighbours::search(&c3).unwrap(),
                &Neighbours::brute_force(&c3).unwrap(),
            );
        }
    }

    /// The cell list must give the k-d tree's lists exactly: same indices in
    /// the same order, same separations bit for bit.
    fn assert_identical<const D: usize>(cloud: &Cloud<D>) {
        let a = Neighbours::search(cloud).unwrap();
        let b = Neighbours::search_cells(cloud).unwrap();
        assert_eq!(a.offsets, b.offsets);
        assert_eq!(a.index, b.index);
        for (sa, sb) in a.separation.iter().zip(&b.separation) {
            assert_eq!(sa.map(f64::to_bits), sb.map(f64::to_bits));
        }
    }

    #[test]
    fn cell_list_matches_kd_tree_exactly() {
        for periodic in [true, false] {
            let d1 = Domain::new([0.0], [4.0], [periodic]).unwrap();
            assert_identical(&Cloud::jittered(d1.clone(), [50], 1.5, 0.5, 1).unwrap());
            assert_identical(&Cloud::lattice(d1, [64], 2.0).unwrap());
            let d2 = Domain::new([0.0, 0.0], [1.0, 2.0], [periodic, true]).unwrap();
            assert_identical(&Cloud::jittered(d2.clone(), [12, 20], 1.7, 0.5, 2).unwrap());
            // Lattice points exactly on the support circle.
            assert_identical(&Cloud::lattice(d2.clone(), [16, 32], 1.5).unwrap());
            assert_identical(&Cloud::lattice(d2.clone(), [16, 32], 2.0).unwrap());
            // Unequal supports, and particles outside the box on a bounded axis.
            let mut c = Cloud::jittered(d2, [16, 30], 1.5, 0.5, 4).unwrap();
            for (i, v) in c.volume.iter_mut().enumerate() {
                *v *= 1.0 + 0.4 * ((i * 7919) % 13) as f64 / 13.0;
            }
            c.update_smoothing_lengths();
            if !periodic {
                c.x[3][0] -= 0.2;
                c.x[40][0] += 1.3;
            }
            assert_identical(&c);
            let d3 = Domain::new([0.0; 3], [1.0; 3], [periodic, false, true]).unwrap();
            assert_identical(&Cloud::jittered(d3.clone(), [8, 8, 8], 1.5, 0.3, 3).unwrap());
            assert_identical(&Cloud::lattice(d3, [10, 9, 8], 1.5).unwrap());
        }
        // A shifted box far from the origin, and a single particle.
        let d2 = Domain::periodic([1e3, -2e3], [1e3 + 1.0, -2e3 + 1.0]).unwrap();
        assert_identical(&Cloud::jittered(d2, [24, 24], 1.5, 0.5, 5).unwrap());
        let d1 = Domain::new([0.0], [1.0], [false]).unwrap();
        assert_identical(&Cloud::lattice(d1, [1], 1.5).unwrap());
    }

    #[test]
    fn variable_smoothing_length_uses_own_radius() {
        let dom = Domain::new([0.0], [10.0], [false]).unwrap();
        let mut c = Cloud::lattice(dom, [10], 1.0).unwrap();
        c.h[3] = 3.0;
        let nb = Neighbours::search(&c).unwrap();
        assert_same(&nb, &Neighbours::brute_force(&c).unwrap());
        assert_eq!(nb.count(3), 10); // r <= 6 reaches x = 0.5..9.5 from 3.5
        assert_eq!(nb.count(4), 5); // r <= 2 from 4.5
        assert!(nb.find(3, 9).is_some() && nb.find(9, 3).is_none());
    }

    #[test]
    fn lattice_neighbour_counts_match_design() {
        // DESIGN.md 2: 7 / 9 in 1D, 29 / 49 in 2D, 123 / 257 in 3D (self included).
        let expect = [(1.5, 7, 29, 123), (2.0, 9, 49, 257)];
        for (sigma, n1, n2, n3) in expect {
            let c1 = Cloud::lattice(Domain::periodic([0.0], [1.0]).unwrap(), [32], sigma).unwrap();
            assert_eq!(Neighbours::search(&c1).unwrap().count(5), n1);
            let c2 = Cloud::lattice(
                Domain::periodic([0.0; 2], [1.0; 2]).unwrap(),
                [16; 2],
                sigma,
            )
            .unwrap();
            assert_eq!(Neighbours::search(&c2).unwrap().count(5), n2);
            let c3 = Cloud::lattice(
                Domain::periodic([0.0; 3], [1.0; 3]).unwrap(),
                [12; 3],
                sigma,
            )
            .unwrap();
            assert_eq!(Neighbours::search(&c3).unwrap().count(5), n3);
        }
    }

    #[test]
    fn too_small_periodic_box_is_refused() {
        let c = Cloud::lattice(Domain::periodic([0.0], [1.0]).unwrap(), [4], 1.5).unwrap();
        let e = Neighbours::search(&c).unwrap_err();
        assert!(e.to_string().contains("half the periodic box"));
    }
}
