//! Neighbour search: for each particle i, every particle j with
//! `|x_j - x_i| <= 2 h_i` (its MLS support, self included), found with a kiddo
//! k-d tree and periodic images, stored as compact CSR lists.

use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use rayon::prelude::*;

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
    /// periodic images of each particle near a periodic face.
    pub fn search(cloud: &Cloud<D>) -> Result<Self> {
        check_box(cloud)?;
        let n = cloud.len();
        if n > u32::MAX as usize {
            return Err(SolverError::invalid(
                "particles",
                n,
                "at most 2^32 - 1 are supported",
            ));
        }
        let tree: ImmutableKdTree<f64, u32, D, 32> = ImmutableKdTree::new_from_slice(&cloud.x);
        let lengths = cloud.domain.lengths();
        let lists: Vec<Vec<(u32, Point<D>)>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let xi = cloud.x[i];
                let r = SUPPORT_RADIUS * cloud.h[i] * (1.0 + RADIUS_SLACK);
                let mut found = Vec::new();
                for shift in image_shifts(cloud, &xi, r, &lengths) {
                    let q: Point<D> = std::array::from_fn(|d| xi[d] + shift[d]);
                    for hit in tree.within_unsorted::<SquaredEuclidean>(&q, r * r) {
                        let j = hit.item as usize;
                        let s: Point<D> = std::array::from_fn(|d| cloud.x[j][d] - q[d]);
                        found.push((hit.item, s));
                    }
                }
                found.sort_by_key(|(j, _)| *j);
                found
            })
            .collect();
        Ok(Self::from_lists(lists))
    }

    /// The same lists by testing every pair: O(n²), for tests and tiny clouds.
    pub fn brute_force(cloud: &Cloud<D>) -> Result<Self> {
        check_box(cloud)?;
        let lists = (0..cloud.len())
            .map(|i| {
                let r = SUPPORT_RADIUS * cloud.h[i] * (1.0 + RADIUS_SLACK);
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

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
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

    /// Slot of particle j in i's list, if j is in i's support.
    pub fn find(&self, i: usize, j: usize) -> Option<usize> {
        let list = self.of(i);
        list.binary_search(&(j as u32))
            .ok()
            .map(|k| self.offsets[i] + k)
    }
}

#[inline]
fn norm2<const D: usize>(v: &Point<D>) -> f64 {
    v.iter().map(|c| c * c).sum()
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

/// The shifts of the query point that can reach a periodic image of a neighbour.
fn image_shifts<const D: usize>(
    cloud: &Cloud<D>,
    x: &Point<D>,
    r: f64,
    lengths: &Point<D>,
) -> Vec<Point<D>> {
    let mut shifts = vec![[0.0; D]];
    for d in 0..D {
        if !cloud.domain.periodic[d] {
            continue;
        }
        let mut extra = Vec::new();
        for s in &shifts {
            if x[d] - cloud.domain.lo[d] < r {
                let mut t = *s;
                t[d] = lengths[d];
                extra.push(t);
            }
            if cloud.domain.hi[d] - x[d] < r {
                let mut t = *s;
                t[d] = -lengths[d];
                extra.push(t);
            }
        }
        shifts.extend(extra);
    }
    shifts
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
