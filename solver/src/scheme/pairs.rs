//! The interaction pairs of eq. (10) and their area vectors: for each
//! particle i, every j != i with `A_ij` above round-off, j in i's support or
//! i in j's, with `A_ij = V_i g_ij - V_j g_ji` (eq. 7, [`AreaForm::Symmetric`]),
//! its collocation limit `2 V_i g_ij` ([`AreaForm::Strong`]), or the former
//! corrected onto `sum_j A_ij = 0` ([`conservative_area`]), `g_ij` the MLS
//! gradient weights. Each unordered pair becomes one [`Face`], whose Riemann
//! problem both particles share (pair form of DESIGN.md 2.2).

use super::conservative_area;
use super::options::{AreaForm, SchemeOptions};
pub(super) use super::reverse::{Reverse, NO_SLOT};
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::mls::MlsOperators;
use crate::neighbours::Neighbours;
use rayon::prelude::*;

/// The slot side of j on an antisymmetric face: `A_ji = -A_ij`, so j takes
/// minus i's flux and the face computes only one.
pub(super) const REVERSED: u8 = 2;

/// One unordered pair {i, j}: the midpoint Riemann problem is solved once and
/// its flux used by both particles (pair form of DESIGN.md 2.2). 72 bytes in
/// 3D: the j side's `n_ji`, `|A_ji|` are kept apart, in
/// [`Geometry`](super::Geometry)'s `far_sides`, only for the faces that are
/// not antisymmetric (none with the symmetric area).
#[derive(Clone, Copy, Debug)]
pub(super) struct Face<const D: usize> {
    pub(super) i: u32,
    pub(super) j: u32,
    /// `x_j - x_i`.
    pub(super) separation: Point<D>,
    /// `n_ij` and `|A_ij|` (zero when j does not act on i).
    pub(super) normal_i: Point<D>,
    pub(super) magnitude_i: f64,
    /// The j side: [`ANTISYMMETRIC`] (`A_ji = -A_ij` exactly, always so for
    /// the symmetric area: one flux serves both), [`ONE_SIDED`] (i does not
    /// act on j), or the index of its [`FarSide`].
    pub(super) far: u32,
}

/// [`Face::far`] of an antisymmetric face: `n_ji = -n_ij`, `|A_ji| = |A_ij|`.
pub(super) const ANTISYMMETRIC: u32 = u32::MAX;

/// [`Face::far`] of a face whose j side has no area (`|A_ji| = 0`).
pub(super) const ONE_SIDED: u32 = u32::MAX - 1;

/// `n_ji` and `|A_ji|` of a face that is not antisymmetric.
#[derive(Clone, Copy, Debug)]
pub(super) struct FarSide<const D: usize> {
    pub(super) normal: Point<D>,
    pub(super) magnitude: f64,
}

impl<const D: usize> Face<D> {
    /// `A_ji = -A_ij` exactly: j takes minus i's flux.
    #[inline(always)]
    pub(super) fn antisymmetric(&self) -> bool {
        self.far == ANTISYMMETRIC
    }

    /// `n_ji` and `|A_ji|`, from the far sides of its geometry.
    #[inline(always)]
    pub(super) fn far_side(&self, far_sides: &[FarSide<D>]) -> FarSide<D> {
        match self.far {
            ANTISYMMETRIC => FarSide {
                normal: std::array::from_fn(|d| -self.normal_i[d]),
                magnitude: self.magnitude_i,
            },
            ONE_SIDED => FarSide {
                normal: [0.0; D],
                magnitude: 0.0,
            },
            k => far_sides[k as usize],
        }
    }
}

/// Pairs with `|A_ij|` at most this fraction of `(V_i/h_i + V_j/h_j)/2` (the
/// scale of an area vector) are dropped: their area is the round-off of
/// gradient weights that cancel exactly. On a 3D lattice at sigma = 1.5, 12% of
/// the pairs have `|A_ij| ~ 1e-47 V/h`, the smallest genuine ones `1e-4 V/h`;
/// each would cost a Riemann problem and contribute nothing. The criterion is
/// symmetric in i and j, so the symmetric area keeps or drops both directions.
pub(super) const ROUND_OFF_AREA: f64 = 1e-13;

/// Particles per parallel task when the pairs are built.
const PAIR_BLOCK: usize = 256;

/// The candidate partners j != i of particle i in increasing j: those in i's
/// support (with their slot in i's list, and the slot of i in j's list if
/// any) and those only whose support holds i, merged.
struct Candidates<'a> {
    i: u32,
    first_slot: usize,
    direct: &'a [u32],
    reverse: &'a [u32],
    only: &'a [(u32, u32)],
    a: usize,
    b: usize,
}

impl<'a> Candidates<'a> {
    fn of<const D: usize>(nb: &'a Neighbours<D>, reverse: &'a Reverse, i: usize) -> Self {
        let slots = nb.slots(i);
        Self {
            i: i as u32,
            first_slot: slots.start,
            direct: nb.of(i),
            reverse: &reverse.slot[slots],
            only: reverse.only_of(i),
            a: 0,
            b: 0,
        }
    }
}

/// A candidate partner: `(j, slot of j in i's list, slot of i in j's list)`.
type Candidate = (u32, Option<usize>, Option<usize>);

/// The candidates of particle i where every support is matched by its
/// reverse ([`Reverse::symmetric`], as on every cloud of uniform h): i's own
/// list less i, each with both slots.
#[inline]
fn symmetric_candidates<'a, const D: usize>(
    nb: &'a Neighbours<D>,
    reverse: &'a Reverse,
    i: usize,
) -> impl Iterator<Item = Candidate> + 'a {
    let slots = nb.slots(i);
    nb.of(i)
        .iter()
        .zip(&reverse.slot[slots.clone()])
        .zip(slots)
        .filter(move |((&j, _), _)| j as usize != i)
        .map(|((&j, &r), k)| (j, Some(k), Some(r as usize)))
}

/// What [`PairSlices::fill`] reads besides the candidates.
#[derive(Clone, Copy)]
struct FillContext<'a, const D: usize> {
    cloud: &'a Cloud<D>,
    options: &'a SchemeOptions,
    operators: &'a MlsOperators<D>,
    /// Where each particle's pairs start, before the gaps are closed.
    bound: &'a [usize],
}

impl Iterator for Candidates<'_> {
    type Item = Candidate;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let only = self.only.get(self.b).copied();
            let item = match (self.direct.get(self.a).copied(), only) {
                (None, None) => return None,
                (Some(j), only) if only.is_none_or(|(jo, _)| j < jo) => {
                    let r = self.reverse[self.a];
                    self.a += 1;
                    let back = (r != NO_SLOT).then_some(r as usize);
                    (j, Some(self.first_slot + self.a - 1), back)
                }
                (_, Some((jo, r))) => {
                    self.b += 1;
                    (jo, None, Some(r as usize))
                }
                (_, None) => unreachable!("handled above"),
            };
            if item.0 != self.i {
                return Some(item);
            }
        }
    }
}

/// The interaction pairs of every particle in CSR form, from which
/// [`Pairs::faces`] makes the faces of [`Geometry`](super::Geometry); a
/// construction temporary, dropped once the faces are built.
pub(super) struct Pairs<const D: usize> {
    pub(super) offsets: Vec<usize>,
    pub(super) index: Vec<u32>,
    /// The neighbour slot each pair's separation is read from: j in i's
    /// list, or, where j is not in i's support, i in j's list.
    slot: Vec<u32>,
    pub(super) area: Vec<Point<D>>,
    pub(super) area_sum: Vec<Point<D>>,
}

/// `x_j - x_i` of a pair whose separation is read from neighbour slot
/// `slot`: as it is when the slot is in i's list, else negated from j's.
fn separation<const D: usize>(nb: &Neighbours<D>, i: usize, j: usize, slot: usize) -> Point<D> {
    let own = nb.slots(i);
    if own.contains(&slot) {
        nb.separations(i)[slot - own.start]
    } else {
        let s = nb.separations(j)[slot - nb.slots(j).start];
        std::array::from_fn(|d| -s[d])
    }
}

/// The faces, the far sides of those that are not antisymmetric, and the
/// packed face and side of every pair slot.
pub(super) type Faces<const D: usize> = (Vec<Face<D>>, Vec<FarSide<D>>, Vec<u32>);

/// Bits of a packed pair slot ([`Geometry`](super::Geometry)'s `pair_slot`)
/// below the face index: the side, 0, 1 or [`REVERSED`].
pub(super) const SIDE_BITS: u32 = 2;

/// Mask of the side in a packed pair slot.
pub(super) const SIDE_MASK: u32 = (1 << SIDE_BITS) - 1;

/// Most faces a packed pair slot can name.
pub(super) const MAX_FACES: usize = 1 << (32 - SIDE_BITS);

/// `n_ij = A_ij / |A_ij|` (zero where `A_ij` is) and `|A_ij|`, the formula
/// the pairs have always been normalised with.
#[inline]
fn normal_of<const D: usize>(area: &Point<D>) -> (Point<D>, f64) {
    let m = area.iter().map(|c| c * c).sum::<f64>().sqrt();
    let n = if m > 0.0 {
        std::array::from_fn(|d| area[d] / m)
    } else {
        [0.0; D]
    };
    (n, m)
}

/// The part of the pair arrays a block of particles fills.
struct PairSlices<'a, const D: usize> {
    index: &'a mut [u32],
    slot: &'a mut [u32],
    area: &'a mut [Point<D>],
    counts: &'a mut [usize],
    area_sum: &'a mut [Point<D>],
}

impl<const D: usize> Pairs<D> {
    /// The candidates with `A_ij` above round-off, written straight into arrays sized by
    /// the candidate counts, then closed up where a candidate was dropped.
    /// The offsets and the sums `sum_j A_ij` are written into the buffers
    /// `(offsets, area_sum)`, a previous build's, which keep their room.
    pub(super) fn build(
        cloud: &Cloud<D>,
        options: &SchemeOptions,
        nb: &Neighbours<D>,
        operators: &MlsOperators<D>,
        reverse: &Reverse,
        (mut offsets, mut area_sum): (Vec<usize>, Vec<Point<D>>),
    ) -> Self {
        let n = nb.len();
        let mut bound = vec![0usize; n + 1];
        bound[1..].par_iter_mut().enumerate().for_each(|(i, b)| {
            // i's own list less i itself, and those only j's support gives.
            let own = nb.of(i).binary_search(&(i as u32)).is_ok();
            *b = nb.count(i) - usize::from(own) + reverse.only_of(i).len();
        });
        for i in 0..n {
            bound[i + 1] += bound[i];
        }
        let room = bound[n];
        let mut index = vec![0u32; room];
        let mut slot = vec![0u32; room];
        let mut area = vec![[0.0; D]; room];
        let mut counts = vec![0usize; n];
        // Every particle's sum is overwritten.
        area_sum.truncate(n);
        area_sum.resize(n, [0.0; D]);
        let mut blocks = Vec::with_capacity(n.div_ceil(PAIR_BLOCK));
        {
            let mut rest = PairSlices {
                index: &mut index,
                slot: &mut slot,
                area: &mut area,
                counts: &mut counts,
                area_sum: &mut area_sum,
            };
            for start in (0..n).step_by(PAIR_BLOCK) {
                let end = n.min(start + PAIR_BLOCK);
                let (head, tail) = rest.split(bound[end] - bound[start], end - start);
                blocks.push((start, head));
                rest = tail;
            }
        }
        let context = FillContext {
            cloud,
            options,
            operators,
            bound: &bound,
        };
        if reverse.symmetric() {
            blocks.into_par_iter().for_each(|(start, block)| {
                block.fill(&context, start, |i| symmetric_candidates(nb, reverse, i));
            });
        } else {
            blocks.into_par_iter().for_each(|(start, block)| {
                block.fill(&context, start, |i| Candidates::of(nb, reverse, i));
            });
        }
        // Close the gaps left by dropped candidates (none on most clouds).
        offsets.clear();
        offsets.reserve(n + 1);
        offsets.push(0);
        for i in 0..n {
            let at = offsets[i];
            let from = bound[i];
            if at != from {
                let len = counts[i];
                index.copy_within(from..from + len, at);
                slot.copy_within(from..from + len, at);
                area.copy_within(from..from + len, at);
            }
            offsets.push(at + counts[i]);
        }
        let total = offsets[n];
        index.truncate(total);
        slot.truncate(total);
        area.truncate(total);
        Self {
            offsets,
            index,
            slot,
            area,
            area_sum,
        }
    }

    /// Replaces the paper's areas by the conservative ones of
    /// [`conservative_area`] (their normals and magnitudes follow in
    /// [`Pairs::faces`]); their sums
    /// `sum_j A_ij` vanish to the solve's tolerance and are set to zero, so
    /// that the pair form conserves exactly.
    pub(super) fn conserve(&mut self, cloud: &Cloud<D>) -> Result<()> {
        if let Some(d) = (0..D).find(|&d| !cloud.domain.periodic[d]) {
            return Err(SolverError::invalid(
                "area",
                "conservative",
                format!("the conservative area needs a domain periodic along every axis (axis {d} is bounded)"),
            ));
        }
        let graph = conservative_area::PairGraph {
            offsets: &self.offsets,
            partner: &self.index,
        };
        conservative_area::correct(&graph, &mut self.area)?;
        self.area_sum.iter_mut().for_each(|s| *s = [0.0; D]);
        Ok(())
    }

    /// Each unordered pair once, in the order of the particles and their
    /// pairs: the pair (i, j) makes a face from the side of min(i, j) when
    /// both sides have it. Also the far sides of the faces that are not
    /// antisymmetric, and the face and side of every pair slot, packed as
    /// `face << SIDE_BITS | side`: into `out`, a previous build's buffers,
    /// which keep their room.
    pub(super) fn faces_into(&self, nb: &Neighbours<D>, out: &mut Faces<D>) -> Result<()> {
        let n = self.area_sum.len();
        let total = self.index.len();
        let (faces, far_sides, slot_face) = out;
        faces.clear();
        faces.reserve(total / 2 + 1);
        far_sides.clear();
        slot_face.clear();
        slot_face.resize(total, u32::MAX);
        // `cursor[j]`: where the search for a lower index in j's pairs
        // resumes; the lower indices come in increasing order.
        let mut cursor: Vec<usize> = self.offsets[..n].to_vec();
        for i in 0..n {
            for k in self.offsets[i]..self.offsets[i + 1] {
                let j = self.index[k] as usize;
                let reverse = if j < i {
                    if slot_face[k] != u32::MAX {
                        continue; // created from j's side
                    }
                    None
                } else {
                    let end = self.offsets[j + 1];
                    let mut c = cursor[j];
                    while c < end && (self.index[c] as usize) < i {
                        c += 1;
                    }
                    cursor[j] = c;
                    (c < end && self.index[c] as usize == i).then_some(c)
                };
                if faces.len() >= MAX_FACES - 1 {
                    return Err(SolverError::invalid(
                        "particles",
                        n,
                        format!("at most 2^{} faces are supported", 32 - SIDE_BITS),
                    ));
                }
                let f = (faces.len() as u32) << SIDE_BITS;
                slot_face[k] = f;
                let far = match reverse {
                    Some(r) => {
                        let anti = (0..D).all(|d| self.area[r][d] == -self.area[k][d]);
                        slot_face[r] = f | u32::from(if anti { REVERSED } else { 1 });
                        let (normal, magnitude) = normal_of(&self.area[r]);
                        if anti {
                            ANTISYMMETRIC
                        } else if magnitude > 0.0 {
                            if far_sides.len() >= ONE_SIDED as usize {
                                return Err(SolverError::invalid(
                                    "particles",
                                    n,
                                    "at most 2^32 - 2 faces that are not antisymmetric are supported",
                                ));
                            }
                            far_sides.push(FarSide { normal, magnitude });
                            far_sides.len() as u32 - 1
                        } else {
                            ONE_SIDED
                        }
                    }
                    None => ONE_SIDED,
                };
                let (normal_i, magnitude_i) = normal_of(&self.area[k]);
                faces.push(Face {
                    i: i as u32,
                    j: j as u32,
                    separation: separation(nb, i, j, self.slot[k] as usize),
                    normal_i,
                    magnitude_i,
                    far,
                });
            }
        }
        Ok(())
    }
}

impl<'a, const D: usize> PairSlices<'a, D> {
    /// The first `room` pair entries and `particles` particles, and the rest.
    fn split(self, room: usize, particles: usize) -> (Self, Self) {
        let (index, index_rest) = self.index.split_at_mut(room);
        let (slot, slot_rest) = self.slot.split_at_mut(room);
        let (area, area_rest) = self.area.split_at_mut(room);
        let (counts, counts_rest) = self.counts.split_at_mut(particles);
        let (area_sum, area_sum_rest) = self.area_sum.split_at_mut(particles);
        (
            Self {
                index,
                slot,
                area,
                counts,
                area_sum,
            },
            Self {
                index: index_rest,
                slot: slot_rest,
                area: area_rest,
                counts: counts_rest,
                area_sum: area_sum_rest,
            },
        )
    }

    /// The pairs of the block's particles `start..`: for each, its candidates
    /// (`candidates(i)`, in increasing j) with `A_ij` above round-off, from
    /// `bound[i]` on (the faces take their separations from the neighbour
    /// lists).
    fn fill<I>(self, context: &FillContext<D>, start: usize, candidates: impl Fn(usize) -> I)
    where
        I: Iterator<Item = Candidate>,
    {
        let FillContext {
            cloud,
            options,
            operators,
            bound,
        } = *context;
        for (local, (count, sum_out)) in self
            .counts
            .iter_mut()
            .zip(self.area_sum.iter_mut())
            .enumerate()
        {
            let i = start + local;
            let mut at = bound[i] - bound[start];
            let first = at;
            let mut sum = [0.0; D];
            for (j, slot_ij, slot_ji) in candidates(i) {
                let ju = j as usize;
                let g_ij = slot_ij.map_or([0.0; D], |k| operators.gradient_weight(i, k));
                let area: Point<D> = match options.area {
                    AreaForm::Symmetric | AreaForm::Conservative => {
                        let g_ji = slot_ji.map_or([0.0; D], |r| operators.gradient_weight(ju, r));
                        std::array::from_fn(|d| {
                            cloud.volume[i] * g_ij[d] - cloud.volume[ju] * g_ji[d]
                        })
                    }
                    AreaForm::Strong => std::array::from_fn(|d| 2.0 * cloud.volume[i] * g_ij[d]),
                };
                let norm = area.iter().map(|c| c * c).sum::<f64>().sqrt();
                let scale = 0.5 * (cloud.volume[i] / cloud.h[i] + cloud.volume[ju] / cloud.h[ju]);
                if norm > ROUND_OFF_AREA * scale {
                    self.index[at] = j;
                    self.slot[at] = slot_ij
                        .or(slot_ji)
                        .expect("a pair comes from one list at least")
                        as u32;
                    self.area[at] = area;
                    for d in 0..D {
                        sum[d] += area[d];
                    }
                    at += 1;
                }
            }
            *count = at - first;
            *sum_out = sum;
        }
    }
}
