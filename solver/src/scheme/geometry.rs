//! What the scheme needs from the particle positions alone, built once per
//! cloud (and again whenever moving particles have moved): the neighbour
//! lists (the supports `|x_j - x_i| <= 2 h_i`), the MLS operators of
//! eqs. (11-13), and the interaction pairs with their area vectors `A_ij`
//! (eq. 7, [`pairs`](super::pairs)) and the faces on which eq. (10) solves
//! its Riemann problems.

use super::options::{AreaForm, SchemeOptions};
use super::pairs::{Face, FarSide, Pairs, Reverse, NO_SLOT, SIDE_BITS, SIDE_MASK};
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::mls::{Basis, MlsOperators};
use crate::neighbours::Neighbours;

/// Everything that depends on the particle positions only: neighbour lists,
/// MLS operators, and the interaction pairs with their area vectors.
///
/// The pairs are kept as faces: each unordered pair once, with its
/// separation and both sides' `n_ij`, `|A_ij|`, and for each directed pair
/// slot only which face and side it is (4 bytes); the partner, `n_ij` and
/// `|A_ij|` of a slot are read off its face ([`Geometry::memory`] counts
/// the bytes).
#[derive(Clone, Debug)]
pub struct Geometry<const D: usize> {
    pub neighbours: Neighbours<D>,
    pub operators: MlsOperators<D>,
    /// `pair_offsets[i]..pair_offsets[i + 1]`: the pair slots of particle i (j != i
    /// with `A_ij` above round-off, [`ROUND_OFF_AREA`](super::pairs::ROUND_OFF_AREA):
    /// j in i's support or i in j's, sorted by j).
    pub(super) pair_offsets: Vec<usize>,
    /// For each pair slot, `face << SIDE_BITS | side`: its face and which of
    /// the face's two fluxes this particle takes (0: it is the face's i; 1:
    /// its j; [`REVERSED`](super::pairs::REVERSED): its j, minus flux 0).
    pub(super) pair_slot: Vec<u32>,
    /// `sum_j A_ij`, zero on a lattice; multiplies `F_H(U_i, w_i)` in eq. (10).
    pub(super) area_sum: Vec<Point<D>>,
    /// Each unordered pair once, with the Riemann problem both sides share.
    pub(super) faces: Vec<Face<D>>,
    /// `n_ji`, `|A_ji|` of the faces that are not antisymmetric ([`Face::far`]).
    pub(super) far_sides: Vec<FarSide<D>>,
    /// Every face is antisymmetric (`A_ji = -A_ij`, always so for the
    /// symmetric area): one flux per face is kept.
    pub(super) antisymmetric: bool,
}

/// One directed pair (i, j) seen from i, read off its face.
#[derive(Clone, Copy, Debug)]
pub struct PairView<const D: usize> {
    /// The partner j.
    pub j: u32,
    /// `x_j - x_i`.
    pub separation: Point<D>,
    /// `n_ij = A_ij / |A_ij|`.
    pub normal: Point<D>,
    /// `|A_ij|`.
    pub magnitude: f64,
}

impl<const D: usize> PairView<D> {
    /// `A_ij = |A_ij| n_ij`: the area vector the pair was built with, to
    /// round-off (one rounding per component).
    pub fn area(&self) -> Point<D> {
        std::array::from_fn(|d| self.magnitude * self.normal[d])
    }
}

/// Heap bytes of a [`Geometry`], by structure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GeometryMemory {
    /// Neighbour lists: offsets, indices and separations.
    pub neighbours: usize,
    /// MLS operators `B_i`: one column of m terms per neighbour slot.
    pub operators: usize,
    /// Pair offsets and packed slots, and `sum_j A_ij`.
    pub pairs: usize,
    /// The faces and the far sides of those that are not antisymmetric.
    pub faces: usize,
}

impl GeometryMemory {
    /// All of it.
    pub fn total(&self) -> usize {
        self.neighbours + self.operators + self.pairs + self.faces
    }
}

/// Heap bytes of a vector's buffer.
pub(crate) fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

impl<const D: usize> Geometry<D> {
    /// Searches neighbours, builds the MLS operators and the area vectors.
    pub fn build(cloud: &Cloud<D>, options: &SchemeOptions) -> Result<Self> {
        let mut geometry = Self::empty(options)?;
        geometry.rebuild(cloud, options)?;
        Ok(geometry)
    }

    /// [`Geometry::build`] on a rank's particles, its own and its halo
    /// copies ([`Halo`](crate::parallel::Halo)): the MLS operators only of
    /// the particles marked `complete`, whose supports are whole; the pairs
    /// and faces of the owned particles are then those of the whole cloud.
    /// The conservative area, a solve over the whole cloud, is refused.
    pub fn build_partial(
        cloud: &Cloud<D>,
        options: &SchemeOptions,
        complete: &[bool],
    ) -> Result<Self> {
        if options.area == AreaForm::Conservative {
            return Err(SolverError::invalid(
                "area",
                options.area.name(),
                "the conservative area solves over the whole cloud: not available on several ranks",
            ));
        }
        let mut geometry = Self::empty(options)?;
        geometry.refill(cloud, options, |i| complete[i])?;
        Ok(geometry)
    }

    /// [`Geometry::build`] on a cloud whose particles have moved (a
    /// Lagrangian or ALE stage), into this geometry's buffers: the neighbour
    /// lists, the MLS operators `B_i` (eqs. 12-13), the pair offsets, the
    /// faces and the packed slots overwrite the previous stage's in place,
    /// nothing allocated nor zeroed where they did not grow. Every bit is
    /// that of [`Geometry::build`] on the same cloud and options, which is
    /// this on an empty geometry. On an error the geometry is left
    /// inconsistent: build it again before using it.
    pub fn rebuild(&mut self, cloud: &Cloud<D>, options: &SchemeOptions) -> Result<()> {
        self.refill(cloud, options, |_| true)
    }

    /// No particles, with the basis and weight of `options`.
    fn empty(options: &SchemeOptions) -> Result<Self> {
        Ok(Self {
            neighbours: Neighbours::empty(),
            operators: MlsOperators::empty(Basis::new(options.degree)?, options.weight),
            pair_offsets: Vec::new(),
            pair_slot: Vec::new(),
            area_sum: Vec::new(),
            faces: Vec::new(),
            far_sides: Vec::new(),
            antisymmetric: true,
        })
    }

    /// The lists, the operators of the particles with `needed(i)` and the
    /// pairs and faces on them, into this geometry's buffers.
    fn refill(
        &mut self,
        cloud: &Cloud<D>,
        options: &SchemeOptions,
        needed: impl Fn(usize) -> bool + Sync,
    ) -> Result<()> {
        if self.operators.basis().degree() != options.degree
            || self.operators.weight() != options.weight
        {
            self.operators = MlsOperators::empty(Basis::new(options.degree)?, options.weight);
        }
        self.neighbours.search_cells_into(cloud)?;
        if self.neighbours.total() >= NO_SLOT as usize {
            return Err(SolverError::invalid(
                "particles",
                self.neighbours.total(),
                "at most 2^32 - 2 neighbour slots in all are supported",
            ));
        }
        self.operators
            .rebuild_where(cloud, &self.neighbours, needed)?;
        let mut pairs = {
            let reverse = Reverse::of(&self.neighbours);
            let buffers = (
                std::mem::take(&mut self.pair_offsets),
                std::mem::take(&mut self.area_sum),
            );
            Pairs::build(
                cloud,
                options,
                &self.neighbours,
                &self.operators,
                &reverse,
                buffers,
            )
        };
        if options.area == AreaForm::Conservative {
            pairs.conserve(cloud)?;
        }
        let mut faces = (
            std::mem::take(&mut self.faces),
            std::mem::take(&mut self.far_sides),
            std::mem::take(&mut self.pair_slot),
        );
        pairs.faces_into(&self.neighbours, &mut faces)?;
        (self.faces, self.far_sides, self.pair_slot) = faces;
        self.antisymmetric = self.faces.iter().all(Face::antisymmetric);
        self.pair_offsets = pairs.offsets;
        self.area_sum = pairs.area_sum;
        Ok(())
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.area_sum.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.area_sum.is_empty()
    }

    /// The face and side of pair slot k.
    #[inline(always)]
    pub(super) fn slot(&self, k: usize) -> (&Face<D>, u32) {
        let packed = self.pair_slot[k];
        (
            &self.faces[(packed >> SIDE_BITS) as usize],
            packed & SIDE_MASK,
        )
    }

    /// The pairs of particle i in increasing j, read off their faces.
    pub fn pair_views(&self, i: usize) -> impl Iterator<Item = PairView<D>> + '_ {
        (self.pair_offsets[i]..self.pair_offsets[i + 1]).map(move |k| {
            let (face, side) = self.slot(k);
            if side == 0 {
                PairView {
                    j: face.j,
                    separation: face.separation,
                    normal: face.normal_i,
                    magnitude: face.magnitude_i,
                }
            } else {
                let far = face.far_side(&self.far_sides);
                PairView {
                    j: face.i,
                    separation: std::array::from_fn(|d| -face.separation[d]),
                    normal: far.normal,
                    magnitude: far.magnitude,
                }
            }
        })
    }

    /// The interaction partners j of particle i, in increasing j.
    pub fn pairs(&self, i: usize) -> Vec<u32> {
        self.pair_views(i).map(|p| p.j).collect()
    }

    /// `A_ij` for each partner of particle i, in the order of
    /// [`Geometry::pairs`], as `|A_ij| n_ij` ([`PairView::area`]).
    pub fn areas(&self, i: usize) -> Vec<Point<D>> {
        self.pair_views(i).map(|p| p.area()).collect()
    }

    /// `x_j - x_i` for each partner of particle i.
    pub fn separations(&self, i: usize) -> Vec<Point<D>> {
        self.pair_views(i).map(|p| p.separation).collect()
    }

    /// `sum_j A_ij` of particle i.
    pub fn area_sum(&self, i: usize) -> Point<D> {
        self.area_sum[i]
    }

    /// Total number of directed pairs.
    pub fn pair_count(&self) -> usize {
        self.pair_slot.len()
    }

    /// Number of faces (unordered pairs).
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// Heap bytes held, by structure.
    pub fn memory(&self) -> GeometryMemory {
        GeometryMemory {
            neighbours: self.neighbours.heap_bytes(),
            operators: self.operators.heap_bytes(),
            pairs: vec_bytes(&self.pair_offsets)
                + vec_bytes(&self.pair_slot)
                + vec_bytes(&self.area_sum),
            faces: vec_bytes(&self.faces) + vec_bytes(&self.far_sides),
        }
    }

    /// Heap bytes held in all.
    pub fn heap_bytes(&self) -> usize {
        self.memory().total()
    }
}
