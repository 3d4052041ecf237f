//! The semi-discrete SPH-MLS scheme of eq. (10) for the Euler part:
//! area vectors `A_ij`, MLS-reconstructed Riemann states at the midpoints
//! (eq. 16), the numerical flux (eqs. 14-15), and the volume rate of the ALE
//! transport (DESIGN.md 2.3).

use super::conservative_area;
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::mls::{depends_on_axis, Basis, MlsOperators, MAX_TERMS};
use crate::neighbours::Neighbours;
use crate::physics::{
    normal_flux, viscous_normal_flux, IdealGas, Primitive, RiemannSolver, State, ThermalState,
    Viscosity,
};
use crate::simd;
use rayon::prelude::*;
use std::mem::MaybeUninit;

use super::options::{AreaForm, FaceGradient, JumpResidual, Reconstruction, SchemeOptions};

/// Everything that depends on the particle positions only: neighbour lists,
/// MLS operators, and the interaction pairs with their area vectors.
#[derive(Clone, Debug)]
pub struct Geometry<const D: usize> {
    pub neighbours: Neighbours<D>,
    pub operators: MlsOperators<D>,
    /// `pair_offsets[i]..pair_offsets[i + 1]`: the pairs of particle i (j != i
    /// with `A_ij` above round-off, [`ROUND_OFF_AREA`]: j in i's support or i in j's, sorted by j).
    pair_offsets: Vec<usize>,
    pair_index: Vec<u32>,
    pair_separation: Vec<Point<D>>,
    pair_area: Vec<Point<D>>,
    /// `n_ij = A_ij / |A_ij|` and `|A_ij|`.
    pair_normal: Vec<Point<D>>,
    pair_magnitude: Vec<f64>,
    /// `sum_j A_ij`, zero on a lattice; multiplies `F_H(U_i, w_i)` in eq. (10).
    area_sum: Vec<Point<D>>,
    /// Each unordered pair once, with the Riemann problem both sides share.
    faces: Vec<Face<D>>,
    /// For each pair slot: its face and which of the face's two fluxes this
    /// particle takes (0 or 1, or [`REVERSED`]: minus flux 0).
    slot_face: Vec<(u32, u8)>,
}

/// The slot side of j on an antisymmetric face: `A_ji = -A_ij`, so j takes
/// minus i's flux and the face computes only one.
const REVERSED: u8 = 2;

/// One unordered pair {i, j}: the midpoint Riemann problem is solved once and
/// its flux used by both particles (pair form of DESIGN.md 2.2).
#[derive(Clone, Copy, Debug)]
struct Face<const D: usize> {
    i: u32,
    j: u32,
    /// `x_j - x_i`.
    separation: Point<D>,
    /// `n_ij` and `|A_ij|` (zero when j does not act on i).
    normal_i: Point<D>,
    magnitude_i: f64,
    /// `n_ji` and `|A_ji|` (zero when i does not act on j).
    normal_j: Point<D>,
    magnitude_j: f64,
    /// `A_ji = -A_ij` exactly (always for the symmetric area): one flux serves both.
    antisymmetric: bool,
}

impl<const D: usize> Geometry<D> {
    /// Searches neighbours, builds the MLS operators and the area vectors.
    pub fn build(cloud: &Cloud<D>, options: &SchemeOptions) -> Result<Self> {
        let neighbours = Neighbours::search_cells(cloud)?;
        let operators = MlsOperators::build(
            cloud,
            &neighbours,
            Basis::new(options.degree)?,
            options.weight,
        )?;
        if neighbours.total() >= NO_SLOT as usize {
            return Err(SolverError::invalid(
                "particles",
                neighbours.total(),
                "at most 2^32 - 2 neighbour slots in all are supported",
            ));
        }
        let reverse = Reverse::of(&neighbours);
        let mut pairs = Pairs::build(cloud, options, &neighbours, &operators, &reverse);
        if options.area == AreaForm::Conservative {
            pairs.conserve(cloud)?;
        }
        let (faces, slot_face) = pairs.faces();
        let Pairs {
            offsets: pair_offsets,
            index: pair_index,
            separation: pair_separation,
            area: pair_area,
            normal: pair_normal,
            magnitude: pair_magnitude,
            area_sum,
        } = pairs;
        Ok(Self {
            neighbours,
            operators,
            pair_offsets,
            pair_index,
            pair_separation,
            pair_area,
            pair_normal,
            pair_magnitude,
            area_sum,
            faces,
            slot_face,
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.area_sum.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.area_sum.is_empty()
    }

    /// The interaction partners j of particle i.
    pub fn pairs(&self, i: usize) -> &[u32] {
        &self.pair_index[self.pair_offsets[i]..self.pair_offsets[i + 1]]
    }

    /// `A_ij` for each partner of particle i, in the order of [`Geometry::pairs`].
    pub fn areas(&self, i: usize) -> &[Point<D>] {
        &self.pair_area[self.pair_offsets[i]..self.pair_offsets[i + 1]]
    }

    /// `x_j - x_i` for each partner of particle i.
    pub fn separations(&self, i: usize) -> &[Point<D>] {
        &self.pair_separation[self.pair_offsets[i]..self.pair_offsets[i + 1]]
    }

    /// `sum_j A_ij` of particle i.
    pub fn area_sum(&self, i: usize) -> Point<D> {
        self.area_sum[i]
    }

    /// Total number of directed pairs.
    pub fn pair_count(&self) -> usize {
        self.pair_index.len()
    }
}

/// Pairs with `|A_ij|` at most this fraction of `(V_i/h_i + V_j/h_j)/2` (the
/// scale of an area vector) are dropped: their area is the round-off of
/// gradient weights that cancel exactly. On a 3D lattice at sigma = 1.5, 12% of
/// the pairs have `|A_ij| ~ 1e-47 V/h`, the smallest genuine ones `1e-4 V/h`;
/// each would cost a Riemann problem and contribute nothing. The criterion is
/// symmetric in i and j, so the symmetric area keeps or drops both directions.
const ROUND_OFF_AREA: f64 = 1e-13;

/// Particles per parallel task when the pairs are built.
const PAIR_BLOCK: usize = 256;

/// Slot markers of [`Reverse`]: no such slot.
const NO_SLOT: u32 = u32::MAX;

/// The neighbour lists seen from the other side: for every slot (i, j), the
/// slot of i in j's list if j's support holds i; and for each particle i the
/// particles j (in increasing j) whose support holds i while i's does not
/// hold j, with the slot of i in j's list.
struct Reverse {
    slot: Vec<u32>,
    only_offsets: Vec<usize>,
    only: Vec<(u32, u32)>,
}

impl Reverse {
    /// One pass over the lists in increasing i: the i looked up in j's list
    /// come in increasing order, so a cursor per list finds each in turn.
    /// The slots must fit in u32 (checked by the caller).
    fn of<const D: usize>(nb: &Neighbours<D>) -> Self {
        let n = nb.len();
        let mut cursor: Vec<usize> = (0..n).map(|j| nb.slots(j).start).collect();
        let mut slot = vec![NO_SLOT; nb.total()];
        let mut lonely = 0;
        for i in 0..n {
            for (k, &j) in nb.slots(i).zip(nb.of(i)) {
                let j = j as usize;
                let list = nb.of(j);
                let start = nb.slots(j).start;
                let mut c = cursor[j];
                while c - start < list.len() && (list[c - start] as usize) < i {
                    c += 1;
                }
                cursor[j] = c;
                if c - start < list.len() && list[c - start] as usize == i {
                    slot[k] = c as u32;
                } else {
                    lonely += 1;
                }
            }
        }
        // The slots (j, i) without a reverse, bucketed by i.
        let mut only_offsets = vec![0usize; n + 1];
        let mut only = Vec::new();
        if lonely > 0 {
            for j in 0..n {
                for (k, &i) in nb.slots(j).zip(nb.of(j)) {
                    if slot[k] == NO_SLOT {
                        only_offsets[i as usize + 1] += 1;
                    }
                }
            }
            for i in 0..n {
                only_offsets[i + 1] += only_offsets[i];
            }
            let mut fill = only_offsets[..n].to_vec();
            only = vec![(0u32, 0u32); only_offsets[n]];
            for j in 0..n {
                for (k, &i) in nb.slots(j).zip(nb.of(j)) {
                    if slot[k] == NO_SLOT {
                        let i = i as usize;
                        only[fill[i]] = (j as u32, k as u32);
                        fill[i] += 1;
                    }
                }
            }
        }
        Self {
            slot,
            only_offsets,
            only,
        }
    }

    /// The particles j whose support holds i but not i's support j.
    #[inline]
    fn only_of(&self, i: usize) -> &[(u32, u32)] {
        if self.only.is_empty() {
            &[]
        } else {
            &self.only[self.only_offsets[i]..self.only_offsets[i + 1]]
        }
    }
}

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

impl Iterator for Candidates<'_> {
    /// `(j, slot of j in i's list, slot of i in j's list)`.
    type Item = (u32, Option<usize>, Option<usize>);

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

/// The interaction pairs of every particle in CSR form: the pair arrays of
/// [`Geometry`].
struct Pairs<const D: usize> {
    offsets: Vec<usize>,
    index: Vec<u32>,
    separation: Vec<Point<D>>,
    area: Vec<Point<D>>,
    normal: Vec<Point<D>>,
    magnitude: Vec<f64>,
    area_sum: Vec<Point<D>>,
}

/// The part of the pair arrays a block of particles fills.
struct PairSlices<'a, const D: usize> {
    index: &'a mut [u32],
    separation: &'a mut [Point<D>],
    area: &'a mut [Point<D>],
    normal: &'a mut [Point<D>],
    magnitude: &'a mut [f64],
    counts: &'a mut [usize],
    area_sum: &'a mut [Point<D>],
}

impl<const D: usize> Pairs<D> {
    /// The candidates with `A_ij` above round-off, written straight into arrays sized by
    /// the candidate counts, then closed up where a candidate was dropped.
    fn build(
        cloud: &Cloud<D>,
        options: &SchemeOptions,
        nb: &Neighbours<D>,
        operators: &MlsOperators<D>,
        reverse: &Reverse,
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
        let mut separation = vec![[0.0; D]; room];
        let mut area = vec![[0.0; D]; room];
        let mut normal = vec![[0.0; D]; room];
        let mut magnitude = vec![0.0; room];
        let mut counts = vec![0usize; n];
        let mut area_sum = vec![[0.0; D]; n];
        let mut blocks = Vec::with_capacity(n.div_ceil(PAIR_BLOCK));
        {
            let mut rest = PairSlices {
                index: &mut index,
                separation: &mut separation,
                area: &mut area,
                normal: &mut normal,
                magnitude: &mut magnitude,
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
        blocks.into_par_iter().for_each(|(start, block)| {
            block.fill(cloud, options, nb, operators, reverse, start, &bound);
        });
        // Close the gaps left by dropped candidates (none on most clouds).
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        for i in 0..n {
            let at = offsets[i];
            let from = bound[i];
            if at != from {
                let len = counts[i];
                index.copy_within(from..from + len, at);
                separation.copy_within(from..from + len, at);
                area.copy_within(from..from + len, at);
                normal.copy_within(from..from + len, at);
                magnitude.copy_within(from..from + len, at);
            }
            offsets.push(at + counts[i]);
        }
        let total = offsets[n];
        index.truncate(total);
        separation.truncate(total);
        area.truncate(total);
        normal.truncate(total);
        magnitude.truncate(total);
        Self {
            offsets,
            index,
            separation,
            area,
            normal,
            magnitude,
            area_sum,
        }
    }

    /// Replaces the paper's areas by the conservative ones of
    /// [`conservative_area`], with their normals and magnitudes; their sums
    /// `sum_j A_ij` vanish to the solve's tolerance and are set to zero, so
    /// that the pair form conserves exactly.
    fn conserve(&mut self, cloud: &Cloud<D>) -> Result<()> {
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
        for ((a, n), m) in self
            .area
            .iter()
            .zip(&mut self.normal)
            .zip(&mut self.magnitude)
        {
            *m = a.iter().map(|c| c * c).sum::<f64>().sqrt();
            *n = if *m > 0.0 {
                std::array::from_fn(|d| a[d] / *m)
            } else {
                [0.0; D]
            };
        }
        self.area_sum.iter_mut().for_each(|s| *s = [0.0; D]);
        Ok(())
    }

    /// Each unordered pair once, in the order of the particles and their
    /// pairs: the pair (i, j) makes a face from the side of min(i, j) when
    /// both sides have it. Also the face and side of every pair slot.
    fn faces(&self) -> (Vec<Face<D>>, Vec<(u32, u8)>) {
        let n = self.area_sum.len();
        let total = self.index.len();
        let mut faces = Vec::with_capacity(total / 2 + 1);
        let mut slot_face = vec![(u32::MAX, 0u8); total];
        // `cursor[j]`: where the search for a lower index in j's pairs
        // resumes; the lower indices come in increasing order.
        let mut cursor: Vec<usize> = self.offsets[..n].to_vec();
        for i in 0..n {
            for k in self.offsets[i]..self.offsets[i + 1] {
                let j = self.index[k] as usize;
                let reverse = if j < i {
                    if slot_face[k].0 != u32::MAX {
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
                let f = faces.len() as u32;
                slot_face[k] = (f, 0);
                let (normal_j, magnitude_j, antisymmetric) = match reverse {
                    Some(r) => {
                        let anti = (0..D).all(|d| self.area[r][d] == -self.area[k][d]);
                        slot_face[r] = (f, if anti { REVERSED } else { 1 });
                        (self.normal[r], self.magnitude[r], anti)
                    }
                    None => ([0.0; D], 0.0, false),
                };
                faces.push(Face {
                    i: i as u32,
                    j: j as u32,
                    separation: self.separation[k],
                    normal_i: self.normal[k],
                    magnitude_i: self.magnitude[k],
                    normal_j,
                    magnitude_j,
                    antisymmetric,
                });
            }
        }
        (faces, slot_face)
    }
}

impl<'a, const D: usize> PairSlices<'a, D> {
    /// The first `room` pair entries and `particles` particles, and the rest.
    fn split(self, room: usize, particles: usize) -> (Self, Self) {
        let (index, index_rest) = self.index.split_at_mut(room);
        let (separation, separation_rest) = self.separation.split_at_mut(room);
        let (area, area_rest) = self.area.split_at_mut(room);
        let (normal, normal_rest) = self.normal.split_at_mut(room);
        let (magnitude, magnitude_rest) = self.magnitude.split_at_mut(room);
        let (counts, counts_rest) = self.counts.split_at_mut(particles);
        let (area_sum, area_sum_rest) = self.area_sum.split_at_mut(particles);
        (
            Self {
                index,
                separation,
                area,
                normal,
                magnitude,
                counts,
                area_sum,
            },
            Self {
                index: index_rest,
                separation: separation_rest,
                area: area_rest,
                normal: normal_rest,
                magnitude: magnitude_rest,
                counts: counts_rest,
                area_sum: area_sum_rest,
            },
        )
    }

    /// The pairs of the block's particles `start..`: for each, its candidates
    /// with `A_ij` above round-off in increasing j from `bound[i]` on (the separation from
    /// i's list, or negated from j's when j is not in i's support).
    #[allow(clippy::too_many_arguments)]
    fn fill(
        self,
        cloud: &Cloud<D>,
        options: &SchemeOptions,
        nb: &Neighbours<D>,
        operators: &MlsOperators<D>,
        reverse: &Reverse,
        start: usize,
        bound: &[usize],
    ) {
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
            for (j, slot_ij, slot_ji) in Candidates::of(nb, reverse, i) {
                let ju = j as usize;
                let s: Point<D> = match (slot_ij, slot_ji) {
                    (Some(k), _) => nb.separations(i)[k - nb.slots(i).start],
                    (None, Some(r)) => {
                        let s = nb.separations(ju)[r - nb.slots(ju).start];
                        std::array::from_fn(|d| -s[d])
                    }
                    (None, None) => unreachable!("a candidate comes from one side at least"),
                };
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
                    self.separation[at] = s;
                    self.area[at] = area;
                    self.normal[at] = std::array::from_fn(|d| area[d] / norm);
                    self.magnitude[at] = norm;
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

/// Time derivatives of the evolved quantities of every particle, and the
/// work buffers of the [`residual`] that computed them: a `Rates` kept from
/// one evaluation to the next is refilled without allocating.
#[derive(Clone, Debug, Default)]
pub struct Rates<const D: usize> {
    /// `d(V_i U_i)/dt`.
    pub conserved: Vec<State<D>>,
    /// `dV_i/dt`.
    pub volume: Vec<f64>,
    workspace: Workspace<D>,
}

impl<const D: usize> Rates<D> {
    /// Zero rates for n particles (any `Rates` will do for [`residual`],
    /// which sizes them to its cloud).
    pub fn zeros(n: usize) -> Self {
        Self {
            conserved: vec![State::zero(); n],
            volume: vec![0.0; n],
            workspace: Workspace::default(),
        }
    }
}

/// The buffers of one residual evaluation, kept between calls: at 32³ the
/// face fluxes alone take 136 MB, and allocating them anew every call cost a
/// page fault per 4 KB, the kernel's zeroing of every page, and the unmapping
/// of all of it, on every stage of every step.
#[derive(Default)]
struct Workspace<const D: usize> {
    fits: FitBuffers<D>,
    /// Each face's flux on its two sides.
    face_flux: Vec<[State<D>; 2]>,
}

/// The MLS fits of one evaluation, M coefficients per particle.
#[derive(Default)]
struct FitBuffers<const D: usize> {
    /// Fits of U, or of (rho, u, p) and those values, whichever is reconstructed.
    conservative: Vec<State<D>>,
    primitive: Vec<Primitive<D>>,
    primitive_values: Vec<Primitive<D>>,
    /// Velocity and temperature of every particle and their fits (eq. 17).
    thermal: Vec<ThermalState<D>>,
    thermal_fits: Vec<ThermalState<D>>,
}

/// A clone starts empty: the buffers hold nothing from one call to the next.
impl<const D: usize> Clone for Workspace<D> {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<const D: usize> std::fmt::Debug for Workspace<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Workspace {{ {} face fluxes }}", self.face_flux.len())
    }
}

/// Evaluates eq. (10) without source terms:
/// `d(V_i U_i)/dt = - sum_j [G_ij - F_H(U_i, w_i)] . A_ij`, less the viscous
/// flux `sum_j [F_E,ij - F_E,i] . A_ij` (eq. 17) when `options.viscosity` is set, and
/// `dV_i/dt = sum_j (w_ij - w_i) . A_ij`, with `w_ij = (w_i + w_j)/2`.
/// Pair form: each face's Riemann flux is computed once, then every particle
/// gathers its faces in a fixed order, so the result does not depend on the
/// number of threads.
pub fn residual<const D: usize>(
    options: &SchemeOptions,
    geometry: &Geometry<D>,
    cloud: &Cloud<D>,
    states: &[State<D>],
    transport: &[Point<D>],
    rates: &mut Rates<D>,
) {
    rates.conserved.resize(cloud.len(), State::zero());
    rates.volume.resize(cloud.len(), 0.0);
    // Fixed-size fits for every basis size, so the hot loop has no dynamic bounds.
    match geometry.operators.terms() {
        2 => residual_sized::<D, 2>(options, geometry, cloud, states, transport, rates),
        3 => residual_sized::<D, 3>(options, geometry, cloud, states, transport, rates),
        4 => residual_sized::<D, 4>(options, geometry, cloud, states, transport, rates),
        6 => residual_sized::<D, 6>(options, geometry, cloud, states, transport, rates),
        10 => residual_sized::<D, 10>(options, geometry, cloud, states, transport, rates),
        _ => residual_sized::<D, MAX_TERMS>(options, geometry, cloud, states, transport, rates),
    }
}

/// [`residual`] for a basis of M terms: a separate loop for fixed particles
/// (w = 0, Eulerian), which skips every transport term, exactly zero there.
fn residual_sized<const D: usize, const M: usize>(
    options: &SchemeOptions,
    geometry: &Geometry<D>,
    cloud: &Cloud<D>,
    states: &[State<D>],
    transport: &[Point<D>],
    rates: &mut Rates<D>,
) {
    if transport.iter().flatten().any(|&w| w != 0.0) {
        residual_fixed::<D, M, true>(options, geometry, cloud, states, transport, rates)
    } else {
        residual_fixed::<D, M, false>(options, geometry, cloud, states, transport, rates)
    }
}

/// Particles or faces per parallel task: enough that the dispatch to the
/// vector path ([`simd::dispatch`]) costs nothing, few enough to balance.
const CHUNK: usize = 256;

/// Fills `buffer` with the MLS fit coefficients of every particle for
/// `values`, M per particle, and returns them as one array per particle.
fn fits<'b, const D: usize, const M: usize, T: Linear>(
    geometry: &Geometry<D>,
    values: &[T],
    buffer: &'b mut Vec<T>,
) -> &'b [[T; M]] {
    fill(buffer, values.len() * M, CHUNK * M, |first, out| {
        simd::dispatch(FitChunk {
            geometry,
            values,
            first: first / M,
            out: out.as_chunks_mut::<M>().0,
        })
    });
    buffer.as_chunks::<M>().0
}

/// Sets `buffer` to `len` values written chunk by chunk in parallel by
/// `fill(first, chunk)`, which must write every element of its chunk. The
/// buffer's memory is reused, and neither zeroing nor the first touch of a
/// new buffer is left to one thread.
fn fill<T: Copy + Send>(
    buffer: &mut Vec<T>,
    len: usize,
    chunk: usize,
    fill: impl Fn(usize, &mut [MaybeUninit<T>]) + Sync,
) {
    buffer.clear();
    buffer.reserve(len);
    buffer.spare_capacity_mut()[..len]
        .par_chunks_mut(chunk)
        .enumerate()
        .for_each(|(c, part)| fill(c * chunk, part));
    // SAFETY: the capacity is at least `len`, and `fill` has written each of
    // the first `len` elements (every `Work` below writes its whole chunk).
    unsafe { buffer.set_len(len) };
}

/// The fits of particles `first..first + out.len()`.
struct FitChunk<'a, const D: usize, const M: usize, T> {
    geometry: &'a Geometry<D>,
    values: &'a [T],
    first: usize,
    out: &'a mut [[MaybeUninit<T>; M]],
}

impl<const D: usize, const M: usize, T: Linear> simd::Work for FitChunk<'_, D, M, T> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let (operators, neighbours) = (&self.geometry.operators, &self.geometry.neighbours);
        for (k, slots) in self.out.iter_mut().enumerate() {
            let a: [T; M] = operators.coefficients_fixed(neighbours, self.first + k, self.values);
            for (slot, v) in slots.iter_mut().zip(a) {
                slot.write(v);
            }
        }
    }
}

fn residual_fixed<const D: usize, const M: usize, const MOVING: bool>(
    options: &SchemeOptions,
    geometry: &Geometry<D>,
    cloud: &Cloud<D>,
    states: &[State<D>],
    transport: &[Point<D>],
    rates: &mut Rates<D>,
) {
    let Rates {
        conserved,
        volume,
        workspace,
    } = rates;
    let kernel = Kernel::<D, M, MOVING>::new(
        options,
        geometry,
        cloud,
        states,
        transport,
        &mut workspace.fits,
    );
    // Phase 1: one Riemann problem per face, its flux for each side.
    let faces = &geometry.faces;
    let face_flux = &mut workspace.face_flux;
    fill(face_flux, faces.len(), CHUNK, |first, out| {
        simd::dispatch(FaceChunk {
            kernel: &kernel,
            faces: &faces[first..first + out.len()],
            out,
        })
    });
    // Phase 2: each particle gathers its faces in a fixed order.
    conserved
        .par_chunks_mut(CHUNK)
        .zip(volume.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, (conserved, volume))| {
            simd::dispatch(GatherChunk {
                kernel: &kernel,
                face_flux,
                first: c * CHUNK,
                conserved,
                volume,
            })
        });
}

/// The fluxes of a run of faces.
struct FaceChunk<'a, const D: usize, const M: usize, const MOVING: bool> {
    kernel: &'a Kernel<'a, D, M, MOVING>,
    faces: &'a [Face<D>],
    out: &'a mut [MaybeUninit<[State<D>; 2]>],
}

impl<const D: usize, const M: usize, const MOVING: bool> simd::Work
    for FaceChunk<'_, D, M, MOVING>
{
    type Output = ();
    #[inline(always)]
    fn run(self) {
        for (o, face) in self.out.iter_mut().zip(self.faces) {
            o.write(self.kernel.face_flux(face));
        }
    }
}

/// The rates of particles `first..first + conserved.len()`.
struct GatherChunk<'a, const D: usize, const M: usize, const MOVING: bool> {
    kernel: &'a Kernel<'a, D, M, MOVING>,
    face_flux: &'a [[State<D>; 2]],
    first: usize,
    conserved: &'a mut [State<D>],
    volume: &'a mut [f64],
}

impl<const D: usize, const M: usize, const MOVING: bool> simd::Work
    for GatherChunk<'_, D, M, MOVING>
{
    type Output = ();
    #[inline(always)]
    fn run(self) {
        for (k, (r, v)) in self
            .conserved
            .iter_mut()
            .zip(self.volume.iter_mut())
            .enumerate()
        {
            (*r, *v) = self.kernel.gather(self.first + k, self.face_flux);
        }
    }
}

/// What the face and gather loops of one residual evaluation read: the
/// inputs, and the MLS fits of the reconstructed and the viscous variables.
/// Its methods are the loop bodies, `#[inline(always)]` so that
/// [`simd::dispatch`] compiles them whole into its vector copy.
struct Kernel<'a, const D: usize, const M: usize, const MOVING: bool> {
    options: &'a SchemeOptions,
    geometry: &'a Geometry<D>,
    cloud: &'a Cloud<D>,
    states: &'a [State<D>],
    transport: &'a [Point<D>],
    /// `(-1)^degree` of each basis term: `p(-xi) = parity * p(xi)`.
    parity: [f64; M],
    /// The basis's xi-gradient at xi = 0, a fit's gradient at its particle.
    gradient_at_particle: [[f64; M]; D],
    /// 1 for the basis terms of degree 2, 0 for the others.
    quadratic: [f64; M],
    /// Fit coefficients of U or of (rho, u, p), whichever is reconstructed.
    conservative: &'a [[State<D>; M]],
    primitive: &'a [[Primitive<D>; M]],
    /// The primitive variables of every particle (empty unless reconstructed).
    primitive_values: &'a [Primitive<D>],
    /// Velocity and temperature of every particle and their fits (eq. 17),
    /// empty without viscosity.
    thermal: &'a [ThermalState<D>],
    thermal_fits: &'a [[ThermalState<D>; M]],
}

/// The basis of both sides at a face's midpoint: its values (p for i's
/// fit, q for j's) and their derivatives along `x_j - x_i`.
struct BasisAtMidpoint<const M: usize> {
    p: [f64; M],
    q: [f64; M],
    dp_along: [f64; M],
    dq_along: [f64; M],
}

/// One side of a face for the viscous flux: the velocity-temperature fit's
/// value and x-gradient at the midpoint.
type ThermalSide<const D: usize> = (ThermalState<D>, [ThermalState<D>; D]);

impl<'a, const D: usize, const M: usize, const MOVING: bool> Kernel<'a, D, M, MOVING> {
    fn new(
        options: &'a SchemeOptions,
        geometry: &'a Geometry<D>,
        cloud: &'a Cloud<D>,
        states: &'a [State<D>],
        transport: &'a [Point<D>],
        buffers: &'a mut FitBuffers<D>,
    ) -> Self {
        let gas = options.gas;
        let basis = geometry.operators.basis();
        debug_assert!(basis.len() == M);
        let mut parity = [1.0; M];
        parity.copy_from_slice(&basis.parity());
        let gradient_at_particle = basis.gradient_fixed(&[0.0; D]);
        let quadratic = std::array::from_fn(|t| {
            let degree: u8 = basis.exponents()[t].iter().sum();
            if degree == 2 {
                1.0
            } else {
                0.0
            }
        });
        let FitBuffers {
            conservative,
            primitive,
            primitive_values,
            thermal,
            thermal_fits,
        } = buffers;
        let n = states.len();
        let (conservative, primitive, primitive_values) = match options.reconstruction {
            Reconstruction::Conservative => {
                (fits(geometry, states, conservative), &[][..], &[][..])
            }
            Reconstruction::Primitive => {
                fill(primitive_values, n, CHUNK, |first, out| {
                    for (w, u) in out.iter_mut().zip(&states[first..]) {
                        w.write(gas.primitive(u));
                    }
                });
                let values = &primitive_values[..];
                (&[][..], fits(geometry, values, primitive), values)
            }
        };
        let (thermal, thermal_fits) = match options.viscosity {
            Some(_) => {
                fill(thermal, n, CHUNK, |first, out| {
                    for (w, u) in out.iter_mut().zip(&states[first..]) {
                        let prim = gas.primitive(u);
                        w.write(ThermalState {
                            u: prim.u,
                            t: gas.temperature(&prim),
                        });
                    }
                });
                (&thermal[..], fits(geometry, thermal, thermal_fits))
            }
            None => (&[][..], &[][..]),
        };
        Self {
            options,
            geometry,
            cloud,
            states,
            transport,
            parity,
            gradient_at_particle,
            quadratic,
            conservative,
            primitive,
            primitive_values,
            thermal,
            thermal_fits,
        }
    }

    /// The two sides' states at the midpoint (eq. 16): particle i's fit where
    /// the basis takes the values p (its gradient dp), j's where it takes q
    /// (dq), with the odd-even damping of [`SchemeOptions::jump_damping`].
    #[inline(always)]
    fn reconstruct(&self, i: usize, j: usize, sides: &BasisAtMidpoint<M>) -> [State<D>; 2] {
        match self.options.reconstruction {
            Reconstruction::Conservative => {
                self.damped(self.conservative, self.states, i, j, sides)
            }
            Reconstruction::Primitive => {
                let [l, r] = self.damped(self.primitive, self.primitive_values, i, j, sides);
                [
                    self.options.gas.conservative(&l),
                    self.options.gas.conservative(&r),
                ]
            }
        }
    }

    /// The fits of i and j at the midpoint, each moved by `-+ alpha r / 2`
    /// (see [`SchemeOptions::jump_damping`]).
    #[inline(always)]
    fn damped<T: Linear>(
        &self,
        fits: &[[T; M]],
        values: &[T],
        i: usize,
        j: usize,
        sides: &BasisAtMidpoint<M>,
    ) -> [T; 2] {
        let mut left = combine(&sides.p, &fits[i]);
        let mut right = combine(&sides.q, &fits[j]);
        let alpha = self.options.jump_damping;
        if alpha > 0.0 {
            let mut r = T::zero();
            r.axpy(1.0, &values[j]);
            r.axpy(-1.0, &values[i]);
            for t in 0..M {
                r.axpy(-0.5 * sides.dp_along[t], &fits[i][t]);
                r.axpy(-0.5 * sides.dq_along[t], &fits[j][t]);
            }
            left.axpy(-0.5 * alpha, &r);
            right.axpy(0.5 * alpha, &r);
        }
        [left, right]
    }

    /// The value and gradient of particle k's velocity-temperature fit where
    /// the basis takes the values p and its xi-gradient dp, for smoothing length h.
    #[inline(always)]
    fn thermal_from(&self, k: usize, p: &[f64; M], dp: &[[f64; M]; D], h: f64) -> ThermalSide<D> {
        let a = &self.thermal_fits[k];
        let value = combine(p, a);
        // A loop, not `array::from_fn`, whose closure the compiler leaves out
        // of line (and so out of the vector path) at this size.
        let inv_h = 1.0 / h;
        let mut grad = [ThermalState::zero(); D];
        for (d, g) in grad.iter_mut().enumerate() {
            *g = combine_axis::<_, D, M>(d, &dp[d], a);
            g.u.iter_mut().for_each(|v| *v *= inv_h);
            g.t *= inv_h;
        }
        (value, grad)
    }

    /// `w_ij . n` with `w_ij = (w_i + w_j)/2`, zero for fixed particles.
    #[inline(always)]
    fn face_speed(&self, i: usize, j: usize, n: &Point<D>) -> f64 {
        if MOVING {
            (0..D)
                .map(|d| 0.5 * (self.transport[i][d] + self.transport[j][d]) * n[d])
                .sum()
        } else {
            0.0
        }
    }

    /// [`FaceGradient::Corrected`]: adds `(delta - mean . e) e` to both
    /// sides' gradients, with `e = s / |s|`, `delta = (phi_j - phi_i) / |s|`
    /// from the particle values and `mean` the two sides' mean gradient, so
    /// that the mean's component along e becomes delta.
    #[inline(always)]
    fn correct_along_separation(
        &self,
        i: usize,
        j: usize,
        s: &Point<D>,
        grad_i: &mut [ThermalState<D>; D],
        grad_j: &mut [ThermalState<D>; D],
    ) {
        let length = s.iter().map(|c| c * c).sum::<f64>().sqrt();
        let e: Point<D> = std::array::from_fn(|d| s[d] / length);
        let mut correction = ThermalState::zero();
        correction.axpy(1.0 / length, &self.thermal[j]);
        correction.axpy(-1.0 / length, &self.thermal[i]);
        for d in 0..D {
            correction.axpy(-0.5 * e[d], &grad_i[d]);
            correction.axpy(-0.5 * e[d], &grad_j[d]);
        }
        for d in 0..D {
            grad_i[d].axpy(e[d], &correction);
            grad_j[d].axpy(e[d], &correction);
        }
    }

    /// `F_E,ij . n = (F_E(U⁻, grad⁻) + F_E(U⁺, grad⁺)) . n / 2` (eq. 17).
    #[inline(always)]
    fn viscous_flux(
        &self,
        sides: &Option<(&Viscosity, ThermalSide<D>, ThermalSide<D>)>,
        n: &Point<D>,
    ) -> Option<State<D>> {
        // No closure (`Option::map`): it would be compiled out of line.
        let (visc, side_i, side_j) = sides.as_ref()?;
        let gas = &self.options.gas;
        let mut f = viscous_normal_flux(visc, gas, &side_i.0, &side_i.1, n);
        f.axpy(
            1.0,
            &viscous_normal_flux(visc, gas, &side_j.0, &side_j.1, n),
        );
        Some(f.scaled(0.5))
    }

    /// The face's flux for each side, `-(G_ij - F_E,ij) . n |A|` (eq. 10). An
    /// antisymmetric face leaves the second unused: j gathers minus the first
    /// (slot side [`REVERSED`]).
    #[inline(always)]
    fn face_flux(&self, face: &Face<D>) -> [State<D>; 2] {
        let (i, j) = (face.i as usize, face.j as usize);
        let s = &face.separation;
        let (hi, hj) = (self.cloud.h[i], self.cloud.h[j]);
        let basis = self.geometry.operators.basis();
        // Basis at the midpoint in i's scaled coordinates; j's are the
        // mirror image when h_j = h_i (eq. 16).
        let xi: Point<D> = std::array::from_fn(|d| 0.5 * s[d] / hi);
        let p: [f64; M] = basis.eval_fixed(&xi);
        let q: [f64; M] = if hj == hi {
            std::array::from_fn(|t| self.parity[t] * p[t])
        } else {
            let xj: Point<D> = std::array::from_fn(|d| -0.5 * s[d] / hj);
            basis.eval_fixed(&xj)
        };
        let needs_gradient = self.options.viscosity.is_some() || self.options.jump_damping > 0.0;
        let (dp, dq): ([[f64; M]; D], [[f64; M]; D]) = if needs_gradient {
            let dp = basis.gradient_fixed(&xi);
            let dq = if hj == hi {
                std::array::from_fn(|d| std::array::from_fn(|t| -self.parity[t] * dp[d][t]))
            } else {
                let xj: Point<D> = std::array::from_fn(|d| -0.5 * s[d] / hj);
                basis.gradient_fixed(&xj)
            };
            (dp, dq)
        } else {
            ([[0.0; M]; D], [[0.0; M]; D])
        };
        let mut dp_along = [0.0; M];
        let mut dq_along = [0.0; M];
        if self.options.jump_damping > 0.0 {
            let residual = self.options.jump_residual;
            let (gp, gq) = match residual {
                JumpResidual::Midpoint => (&dp, &dq),
                _ => (&self.gradient_at_particle, &self.gradient_at_particle),
            };
            for d in 0..D {
                for t in 0..M {
                    dp_along[t] += gp[d][t] * s[d] / hi;
                    dq_along[t] += gq[d][t] * s[d] / hj;
                }
            }
            if residual == JumpResidual::Hermite {
                // A quadratic term at s / h is 4 times its value at the
                // midpoint, s / 2h: (H_j - H_i)[s, s] / 12 in the units of
                // the gradient terms, which enter r with the factor -1/2.
                for t in 0..M {
                    dp_along[t] += 4.0 / 3.0 * self.quadratic[t] * p[t];
                    dq_along[t] -= 4.0 / 3.0 * self.quadratic[t] * q[t];
                }
            }
        }
        let sides = BasisAtMidpoint {
            p,
            q,
            dp_along,
            dq_along,
        };
        let [left, right] = self.reconstruct(i, j, &sides);
        let viscous_sides = self.options.viscosity.as_ref().map(|visc| {
            let mut side_i = self.thermal_from(i, &p, &dp, hi);
            let mut side_j = self.thermal_from(j, &q, &dq, hj);
            if self.options.face_gradient == FaceGradient::Corrected {
                self.correct_along_separation(i, j, s, &mut side_i.1, &mut side_j.1);
            }
            (visc, side_i, side_j)
        });
        let (riemann, gas) = (self.options.riemann, &self.options.gas);
        let mut out = [State::zero(); 2];
        if face.magnitude_i > 0.0 {
            let n = &face.normal_i;
            let fe = self.viscous_flux(&viscous_sides, n);
            let w_n = self.face_speed(i, j, n);
            out[0] = side_flux(riemann, gas, &left, &right, n, w_n, fe, face.magnitude_i);
        }
        if !face.antisymmetric && face.magnitude_j > 0.0 {
            let n = &face.normal_j;
            let fe = self.viscous_flux(&viscous_sides, n);
            let w_n = self.face_speed(i, j, n);
            out[1] = side_flux(riemann, gas, &right, &left, n, w_n, fe, face.magnitude_j);
        }
        out
    }

    /// Particle i's rates `d(V_i U_i)/dt` and `dV_i/dt`: its faces' fluxes in
    /// a fixed order, plus `F_H(U_i, w_i) . sum_j A_ij` and, with viscosity,
    /// `-F_E,i . sum_j A_ij` from i's own values and its fit's gradient at x_i.
    #[inline(always)]
    fn gather(&self, i: usize, face_flux: &[[State<D>; 2]]) -> (State<D>, f64) {
        let geometry = self.geometry;
        let gas = &self.options.gas;
        let wi = self.transport[i];
        let mut acc = State::zero();
        let mut dv = 0.0;
        for k in geometry.pair_offsets[i]..geometry.pair_offsets[i + 1] {
            let (f, side) = geometry.slot_face[k];
            let flux = &face_flux[f as usize];
            match side {
                REVERSED => acc.axpy(-1.0, &flux[0]),
                _ => acc.axpy(1.0, &flux[side as usize]),
            }
            if MOVING {
                let wj = &self.transport[geometry.pair_index[k] as usize];
                let n = &geometry.pair_normal[k];
                let dw_n: f64 = (0..D).map(|d| (0.5 * (wi[d] + wj[d]) - wi[d]) * n[d]).sum();
                dv += geometry.pair_magnitude[k] * dw_n;
            }
        }
        let sum = geometry.area_sum[i];
        let w_sum: f64 = if MOVING {
            (0..D).map(|d| wi[d] * sum[d]).sum()
        } else {
            0.0
        };
        let own = normal_flux(
            &self.states[i],
            &gas.primitive(&self.states[i]),
            &sum,
            w_sum,
        );
        acc.axpy(1.0, &own);
        if let Some(visc) = &self.options.viscosity {
            let a = &self.thermal_fits[i];
            let inv_h = 1.0 / self.cloud.h[i];
            let grad: [ThermalState<D>; D] = std::array::from_fn(|d| {
                let mut g = a[1 + d];
                g.u.iter_mut().for_each(|v| *v *= inv_h);
                g.t *= inv_h;
                g
            });
            acc.axpy(
                -1.0,
                &viscous_normal_flux(visc, gas, &self.thermal[i], &grad, &sum),
            );
        }
        (acc, dv)
    }
}

/// One side's share of a face in eq. (10): `-(G - F_E) . n |A|`, from the
/// Riemann flux `G(U⁻, U⁺; n, w . n)` and the viscous flux `F_E . n` if any.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn side_flux<const D: usize>(
    riemann: RiemannSolver,
    gas: &IdealGas,
    left: &State<D>,
    right: &State<D>,
    n: &Point<D>,
    w_n: f64,
    viscous: Option<State<D>>,
    magnitude: f64,
) -> State<D> {
    let mut f = riemann.flux(gas, left, right, n, w_n).scaled(-1.0);
    if let Some(fe) = viscous {
        f.axpy(1.0, &fe);
    }
    f.scaled(magnitude)
}

/// `sum_t dp_t a_t` for `dp = ∂p/∂xi_d`, over the terms that depend on
/// xi_d only ([`depends_on_axis`]): the same value as [`combine`] with the
/// structural zeros left out.
#[inline(always)]
fn combine_axis<T: Linear, const D: usize, const M: usize>(
    d: usize,
    dp: &[f64; M],
    coeffs: &[T; M],
) -> T {
    let depends = const { depends_on_axis(D) };
    let mut v = T::zero();
    for t in 0..M {
        if depends[d][t] {
            v.axpy(dp[t], &coeffs[t]);
        }
    }
    v
}

#[inline(always)]
fn combine<T: Linear, const M: usize>(p: &[f64; M], coeffs: &[T; M]) -> T {
    let mut v = T::zero();
    for t in 0..M {
        v.axpy(p[t], &coeffs[t]);
    }
    v
}

/// Checks a state for the physical range; the error names the particle.
pub fn check_state<const D: usize>(
    gas: &IdealGas,
    cloud: &Cloud<D>,
    states: &[State<D>],
    step: usize,
    time: f64,
) -> Result<()> {
    for (i, u) in states.iter().enumerate() {
        let bad = |field: &'static str, value: f64| SolverError::NonPhysicalState {
            step,
            time,
            particle: i,
            position: cloud.x[i].to_vec(),
            field,
            value,
            state: u.to_vec(),
        };
        if !u.is_finite() {
            let value = u
                .to_vec()
                .into_iter()
                .find(|v| !v.is_finite())
                .unwrap_or(f64::NAN);
            return Err(bad("state", value));
        }
        if !(u.rho > 0.0) {
            return Err(bad("density", u.rho));
        }
        let p = gas.pressure(u);
        if !(p > 0.0) {
            return Err(bad("pressure", p));
        }
        if !(cloud.volume[i] > 0.0 && cloud.volume[i].is_finite()) {
            return Err(bad("volume", cloud.volume[i]));
        }
    }
    Ok(())
}
