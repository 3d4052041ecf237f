//! What the scheme needs from the particle positions alone, built once per
//! cloud (and again whenever moving particles have moved): the neighbour
//! lists (the supports `|x_j - x_i| <= 2 h_i`), the MLS operators of
//! eqs. (11-13), and the interaction pairs with their area vectors `A_ij`
//! (eq. 7, [`pairs`](super::pairs)) and the faces on which eq. (10) solves
//! its Riemann problems.

use super::options::{AreaForm, SchemeOptions};
use super::pairs::{Face, Pairs, Reverse, NO_SLOT};
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::mls::{Basis, MlsOperators};
use crate::neighbours::Neighbours;

/// Everything that depends on the particle positions only: neighbour lists,
/// MLS operators, and the interaction pairs with their area vectors.
#[derive(Clone, Debug)]
pub struct Geometry<const D: usize> {
    pub neighbours: Neighbours<D>,
    pub operators: MlsOperators<D>,
    /// `pair_offsets[i]..pair_offsets[i + 1]`: the pairs of particle i (j != i
    /// with `A_ij` above round-off, [`ROUND_OFF_AREA`](super::pairs::ROUND_OFF_AREA):
    /// j in i's support or i in j's, sorted by j).
    pub(super) pair_offsets: Vec<usize>,
    pub(super) pair_index: Vec<u32>,
    pair_separation: Vec<Point<D>>,
    pair_area: Vec<Point<D>>,
    /// `n_ij = A_ij / |A_ij|` and `|A_ij|`.
    pub(super) pair_normal: Vec<Point<D>>,
    pub(super) pair_magnitude: Vec<f64>,
    /// `sum_j A_ij`, zero on a lattice; multiplies `F_H(U_i, w_i)` in eq. (10).
    pub(super) area_sum: Vec<Point<D>>,
    /// Each unordered pair once, with the Riemann problem both sides share.
    pub(super) faces: Vec<Face<D>>,
    /// For each pair slot: its face and which of the face's two fluxes this
    /// particle takes (0 or 1, or [`REVERSED`](super::pairs::REVERSED): minus flux 0).
    pub(super) slot_face: Vec<(u32, u8)>,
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
