//! The per-particle MLS operators `B_i = M_i⁻¹ P_i W_i` (eqs. 12-13) and what
//! they give: fit coefficients, reconstructions and derivatives anywhere near a
//! particle (eqs. 16, 19-24), and the stencil gradient weights `g_ij`.

use super::basis::{Basis, MAX_TERMS};
use super::weight::Weight;
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::neighbours::Neighbours;
use rayon::prelude::*;

/// Smallest relative Cholesky pivot `d_k / M_kk` accepted: below it the basis
/// term k is (numerically) a combination of the others on this stencil.
pub const MIN_RELATIVE_PIVOT: f64 = 1e-10;

/// MLS operators of every particle, stored as the columns of `B_i`, one per
/// neighbour slot of [`Neighbours`].
#[derive(Clone, Debug)]
pub struct MlsOperators<const D: usize> {
    basis: Basis<D>,
    weight: Weight,
    /// `b[s * m .. (s + 1) * m]` is the column of `B_i` of slot s.
    b: Vec<f64>,
    /// The smoothing lengths the operators were built with.
    h: Vec<f64>,
}

impl<const D: usize> MlsOperators<D> {
    /// Builds `B_i` for every particle (in parallel, deterministic). A singular
    /// or badly conditioned moment matrix is an error naming the particle.
    pub fn build(
        cloud: &Cloud<D>,
        nb: &Neighbours<D>,
        basis: Basis<D>,
        weight: Weight,
    ) -> Result<Self> {
        Self::build_where(cloud, nb, basis, weight, |_| true)
    }

    /// [`MlsOperators::build`] for the particles i with `needed(i)` only;
    /// the others get zero operators (a rank's halo copies whose supports
    /// are cut by the edge of the halo: their fits are never read).
    pub fn build_where(
        cloud: &Cloud<D>,
        nb: &Neighbours<D>,
        basis: Basis<D>,
        weight: Weight,
        needed: impl Fn(usize) -> bool + Sync,
    ) -> Result<Self> {
        let mut operators = Self::empty(basis, weight);
        operators.rebuild_where(cloud, nb, needed)?;
        Ok(operators)
    }

    /// The operators of no particles, with this basis and weight: what
    /// [`MlsOperators::rebuild_where`] fills.
    pub(crate) fn empty(basis: Basis<D>, weight: Weight) -> Self {
        Self {
            basis,
            weight,
            b: Vec::new(),
            h: Vec::new(),
        }
    }

    /// [`MlsOperators::build_where`] with this basis and weight on a (moved)
    /// cloud and its lists, into these operators' buffers: the columns
    /// overwrite the previous ones in place (no zeroing but of the
    /// particles not `needed`), nothing allocated where they did not grow.
    /// The same operators, bit for bit.
    pub fn rebuild_where(
        &mut self,
        cloud: &Cloud<D>,
        nb: &Neighbours<D>,
        needed: impl Fn(usize) -> bool + Sync,
    ) -> Result<()> {
        let Self {
            basis,
            weight,
            b,
            h,
        } = self;
        let (basis, weight) = (&*basis, *weight);
        let m = basis.len();
        // Every column of a particle that is needed is overwritten: the old
        // ones are kept where they fit, a fresh (calloc'ed) buffer otherwise.
        let len = nb.total() * m;
        if b.capacity() < len {
            *b = Vec::new();
            *b = vec![0.0; len];
        }
        b.truncate(len);
        b.resize(len, 0.0);
        h.clone_from(&cloud.h);
        let mut chunks = Vec::with_capacity(cloud.len());
        let mut rest = b.as_mut_slice();
        for i in 0..cloud.len() {
            let (head, tail) = rest.split_at_mut(nb.count(i) * m);
            chunks.push(head);
            rest = tail;
        }
        let failures: Vec<SolverError> = chunks
            .into_par_iter()
            .enumerate()
            .filter_map(|(i, out)| {
                if !needed(i) {
                    out.fill(0.0);
                    return None;
                }
                build_particle(basis, weight, nb.separations(i), cloud.h[i], out)
                    .err()
                    .map(|(term, pivot, weighted)| SolverError::SingularMoments {
                        particle: i,
                        position: cloud.x[i].to_vec(),
                        neighbours: weighted,
                        basis_terms: m,
                        term,
                        pivot,
                    })
            })
            .collect();
        match failures.into_iter().next() {
            Some(first) => Err(first),
            None => Ok(()),
        }
    }

    /// The basis the operators use.
    pub fn basis(&self) -> &Basis<D> {
        &self.basis
    }

    /// The weight function the operators use.
    pub fn weight(&self) -> Weight {
        self.weight
    }

    /// Heap bytes held: `8 m` per neighbour slot and 8 per particle.
    pub fn heap_bytes(&self) -> usize {
        (self.b.capacity() + self.h.capacity()) * std::mem::size_of::<f64>()
    }

    /// Number of basis terms m.
    #[inline]
    pub fn terms(&self) -> usize {
        self.basis.len()
    }

    /// Column of `B_i` for slot s: the contribution of that neighbour's value
    /// to each fit coefficient.
    #[inline]
    pub fn column(&self, slot: usize) -> &[f64] {
        let m = self.terms();
        &self.b[slot * m..(slot + 1) * m]
    }

    /// Gradient weight `g_ij = grad N_j(x_i) = B_i[1..=D, j] / h_i` of slot s of particle i.
    #[inline]
    pub fn gradient_weight(&self, i: usize, slot: usize) -> Point<D> {
        let col = self.column(slot);
        let inv_h = 1.0 / self.h[i];
        std::array::from_fn(|d| col[1 + d] * inv_h)
    }

    /// Fit coefficients `a_i = B_i f_stencil` of particle i into `out[..m]`.
    pub fn coefficients<T: Linear>(
        &self,
        nb: &Neighbours<D>,
        i: usize,
        values: &[T],
        out: &mut [T],
    ) {
        let m = self.terms();
        out[..m].iter_mut().for_each(|o| *o = T::zero());
        for (slot, &j) in nb.slots(i).zip(nb.of(i)) {
            let v = &values[j as usize];
            for (o, bt) in out[..m].iter_mut().zip(self.column(slot)) {
                o.fused_axpy(*bt, v);
            }
        }
    }

    /// [`MlsOperators::coefficients`] for a basis of exactly `M` terms, into a
    /// fixed-size array (the form the residual uses).
    #[inline(always)]
    pub fn coefficients_fixed<T: Linear, const M: usize>(
        &self,
        nb: &Neighbours<D>,
        i: usize,
        values: &[T],
    ) -> [T; M] {
        assert_eq!(M, self.terms(), "basis size mismatch");
        let mut out = [T::zero(); M];
        let range = nb.slots(i);
        let columns = &self.b[range.start * M..range.end * M];
        for (col, &j) in columns.chunks_exact(M).zip(nb.of(i)) {
            let v = &values[j as usize];
            for t in 0..M {
                out[t].fused_axpy(col[t], v);
            }
        }
        out
    }

    /// Fit coefficients of every particle, `m` per particle, in parallel.
    pub fn all_coefficients<T: Linear>(&self, nb: &Neighbours<D>, values: &[T]) -> Vec<T> {
        let m = self.terms();
        let mut out = vec![T::zero(); nb.len() * m];
        out.par_chunks_mut(m)
            .enumerate()
            .for_each(|(i, a)| self.coefficients(nb, i, values, a));
        out
    }

    /// The derivative `∂^alpha` of particle i's fit at `x_i + offset`, given its
    /// coefficients `a_i` (eqs. 19-24); `alpha = [0; D]` is the reconstruction itself.
    pub fn evaluate<T: Linear>(
        &self,
        i: usize,
        coeffs: &[T],
        offset: &Point<D>,
        alpha: [u8; D],
    ) -> T {
        let m = self.terms();
        let h = self.h[i];
        let xi: Point<D> = std::array::from_fn(|d| offset[d] / h);
        let mut p = [0.0; MAX_TERMS];
        self.basis.eval_derivative(&xi, alpha, &mut p[..m]);
        let order: i32 = alpha.iter().map(|&a| a as i32).sum();
        let scale = h.powi(-order);
        let mut v = T::zero();
        for (pt, a) in p[..m].iter().zip(coeffs) {
            v.fused_axpy(pt * scale, a);
        }
        v
    }
}

/// Why a moment matrix was refused: the basis term whose pivot vanished, the
/// relative pivot, and the number of neighbours with nonzero weight.
pub type Refusal = (usize, f64, usize);

/// [`build_particle`] as a piece of work for [`crate::simd::dispatch`], so
/// that the moment sums and solves of every particle run in the AVX2 + FMA copy.
struct ParticleOperator<'a, const D: usize> {
    basis: &'a Basis<D>,
    weight: Weight,
    separations: &'a [Point<D>],
    h: f64,
    out: &'a mut [f64],
}

impl<const D: usize> crate::simd::Work for ParticleOperator<'_, D> {
    type Output = std::result::Result<(), Refusal>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        build_sized(self.basis, self.weight, self.separations, self.h, self.out)
    }
}

/// Fills the columns of `B_i` for one particle (eqs. 12-13) from the
/// separations of its neighbours, in the AVX2 + FMA copy where the CPU has it.
pub(super) fn build_particle<const D: usize>(
    basis: &Basis<D>,
    weight: Weight,
    separations: &[Point<D>],
    h: f64,
    out: &mut [f64],
) -> std::result::Result<(), Refusal> {
    crate::simd::dispatch(ParticleOperator {
        basis,
        weight,
        separations,
        h,
        out,
    })
}

/// [`build_particle`] with the basis size fixed at compile time where it is
/// one of the sizes the bases have.
#[inline(always)]
fn build_sized<const D: usize>(
    basis: &Basis<D>,
    weight: Weight,
    separations: &[Point<D>],
    h: f64,
    out: &mut [f64],
) -> std::result::Result<(), Refusal> {
    match basis.len() {
        2 => build_fixed::<D, 2>(basis, weight, separations, h, out),
        3 => build_fixed::<D, 3>(basis, weight, separations, h, out),
        4 => build_fixed::<D, 4>(basis, weight, separations, h, out),
        6 => build_fixed::<D, 6>(basis, weight, separations, h, out),
        10 => build_fixed::<D, 10>(basis, weight, separations, h, out),
        _ => build_fixed::<D, MAX_TERMS>(basis, weight, separations, h, out),
    }
}

/// `B_i[:, k] = w_k M_i⁻¹ p(xi_k)` with `M_i = sum_k w_k p(xi_k) p(xi_k)ᵀ` (eqs. 12-13).
#[inline(always)]
fn build_fixed<const D: usize, const M: usize>(
    basis: &Basis<D>,
    weight: Weight,
    separations: &[Point<D>],
    h: f64,
    out: &mut [f64],
) -> std::result::Result<(), Refusal> {
    let mut moments = [[0.0; M]; M];
    let mut weighted = 0;
    let inv_h = 1.0 / h;
    // The weights first, parked in each column's first entry: the square
    // roots and the branches of the weight then overlap from one neighbour
    // to the next instead of stalling the sums below.
    for (s, col) in separations.iter().zip(out.chunks_exact_mut(M)) {
        let xi: Point<D> = std::array::from_fn(|d| s[d] * inv_h);
        let q = xi.iter().map(|c| c * c).sum::<f64>().sqrt();
        col[0] = weight.eval(q);
    }
    for (s, col) in separations.iter().zip(out.chunks_exact_mut(M)) {
        let xi: Point<D> = std::array::from_fn(|d| s[d] * inv_h);
        let w = col[0];
        let p: [f64; M] = basis.eval_fixed(&xi);
        col[..M].copy_from_slice(&p);
        if w > 0.0 {
            weighted += 1;
            // The lower triangle (all that the factorisation reads), each
            // row run on to a whole group of four columns so that it
            // vectorises; the entries above the diagonal are never read.
            for r in 0..M {
                let wr = w * p[r];
                for c in 0..((r + 4) & !3).min(M) {
                    moments[r][c] = wr.mul_add(p[c], moments[r][c]);
                }
            }
        }
        // Keep w p_k in the column until the solve below.
        col.iter_mut().for_each(|v| *v *= w);
    }
    cholesky(&mut moments).map_err(|(term, pivot)| (term, pivot, weighted))?;
    for col in out.chunks_exact_mut(M) {
        solve_in_place(&moments, col);
    }
    Ok(())
}

/// In-place Cholesky `M = L Lᵀ` of the lower triangle; fails on a relative
/// pivot below [`MIN_RELATIVE_PIVOT`].
#[inline(always)]
fn cholesky<const M: usize>(a: &mut [[f64; M]; M]) -> std::result::Result<(), (usize, f64)> {
    for j in 0..M {
        let diag = a[j][j];
        let mut d = diag;
        for k in 0..j {
            d = (-a[j][k]).mul_add(a[j][k], d);
        }
        let relative = if diag > 0.0 { d / diag } else { 0.0 };
        if !(relative > MIN_RELATIVE_PIVOT) {
            return Err((j, relative));
        }
        let l = d.sqrt();
        a[j][j] = l;
        for i in (j + 1)..M {
            let mut s = a[i][j];
            for k in 0..j {
                s = (-a[i][k]).mul_add(a[j][k], s);
            }
            a[i][j] = s / l;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place.
#[inline(always)]
fn solve_in_place<const M: usize>(l: &[[f64; M]; M], b: &mut [f64]) {
    for i in 0..M {
        let mut s = b[i];
        for k in 0..i {
            s = (-l[i][k]).mul_add(b[k], s);
        }
        b[i] = s / l[i][i];
    }
    for i in (0..M).rev() {
        let mut s = b[i];
        for k in (i + 1)..M {
            s = (-l[k][i]).mul_add(b[k], s);
        }
        b[i] = s / l[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::Domain;
    use crate::mls::{point_fit, point_second_derivative};

    /// A polynomial of total degree `degree` with fixed, unequal coefficients,
    /// and its derivative `∂^alpha`, evaluated at x.
    fn poly<const D: usize>(basis: &Basis<D>, x: &Point<D>, alpha: [u8; D]) -> f64 {
        let mut p = [0.0; MAX_TERMS];
        basis.eval_derivative(x, alpha, &mut p[..basis.len()]);
        p[..basis.len()]
            .iter()
            .enumerate()
            .map(|(t, v)| (0.7 + 0.31 * t as f64) * v)
            .sum()
    }

    fn check_reproduction<const D: usize>(cloud: &Cloud<D>, degree: usize) {
        let nb = Neighbours::search(cloud).unwrap();
        let basis = Basis::<D>::new(degree).unwrap();
        let ops = MlsOperators::build(cloud, &nb, basis.clone(), Weight::CubicSpline).unwrap();
        // Non-periodic polynomial sampled at the (unwrapped) positions.
        let values: Vec<f64> = cloud.x.iter().map(|x| poly(&basis, x, [0; D])).collect();
        let coeffs = ops.all_coefficients(&nb, &values);
        let m = ops.terms();
        let mut worst: f64 = 0.0;
        for i in 0..cloud.len() {
            let a = &coeffs[i * m..(i + 1) * m];
            // Round-off in a derivative of order r scales as max|f| / h^r:
            // errors are relative to that natural magnitude.
            let f_max = nb
                .of(i)
                .iter()
                .map(|&j| values[j as usize].abs())
                .fold(1.0, f64::max);
            for s in nb.separations(i) {
                let offset: Point<D> = std::array::from_fn(|d| 0.5 * s[d]);
                let x: Point<D> = std::array::from_fn(|d| cloud.x[i][d] + offset[d]);
                for alpha in basis.exponents() {
                    let exact = poly(&basis, &x, *alpha);
                    let got = ops.evaluate(i, a, &offset, *alpha);
                    let r: i32 = alpha.iter().map(|&a| a as i32).sum();
                    let scale = (1.0 + exact.abs()).max(f_max * cloud.h[i].powi(-r));
                    worst = worst.max((got - exact).abs() / scale);
                }
            }
        }
        assert!(
            worst < 1e-10,
            "D = {D}, degree {degree}: relative error {worst:e}"
        );
    }

    #[test]
    fn reproduces_polynomials_of_the_basis_degree_exactly() {
        for degree in 1..=3 {
            let d1 = Domain::new([0.0], [2.0], [false]).unwrap();
            check_reproduction(&Cloud::jittered(d1, [40], 2.0, 0.4, 11).unwrap(), degree);
            let d2 = Domain::new([0.0; 2], [1.0; 2], [false; 2]).unwrap();
            check_reproduction(
                &Cloud::jittered(d2, [12, 12], 2.0, 0.4, 12).unwrap(),
                degree,
            );
            let d3 = Domain::new([0.0; 3], [1.0; 3], [false; 3]).unwrap();
            check_reproduction(
                &Cloud::jittered(d3, [7, 7, 7], 2.0, 0.3, 13).unwrap(),
                degree,
            );
        }
    }

    /// A fit centred on a point at the edge of a half-disc of points, as on a
    /// wall, gives the value and gradient of a quadratic exactly, and a
    /// stencil too small for the basis is refused.
    #[test]
    fn one_sided_point_fit_reproduces_quadratics() {
        let basis = Basis::<2>::new(2).unwrap();
        let h = 0.15;
        let cloud = Cloud::jittered(
            Domain::new([0.0; 2], [1.0; 2], [false; 2]).unwrap(),
            [10, 10],
            1.5,
            0.3,
            7,
        )
        .unwrap();
        let centre = [0.5, 0.0];
        let separations: Vec<Point<2>> = cloud
            .x
            .iter()
            .map(|x| [x[0] - centre[0], x[1] - centre[1]])
            .filter(|s| s[0].hypot(s[1]) < 2.0 * h)
            .collect();
        assert!(separations.iter().all(|s| s[1] > 0.0));
        let fit = point_fit(&basis, Weight::CubicSpline, &separations, h).unwrap();
        let at = |s: &Point<2>, alpha| poly(&basis, &[centre[0] + s[0], centre[1] + s[1]], alpha);
        let value: f64 = fit
            .iter()
            .zip(&separations)
            .map(|((v, _), s)| v * at(s, [0, 0]))
            .sum();
        assert!((value - at(&[0.0; 2], [0, 0])).abs() < 1e-12, "{value}");
        for (d, alpha) in [[1, 0], [0, 1]].into_iter().enumerate() {
            let slope: f64 = fit
                .iter()
                .zip(&separations)
                .map(|((_, g), s)| g[d] * at(s, [0, 0]))
                .sum();
            let exact = at(&[0.0; 2], alpha);
            assert!(
                (slope - exact).abs() < 1e-10 * exact.abs().max(1.0),
                "d = {d}: {slope} vs {exact}"
            );
        }
        assert!(point_fit(&basis, Weight::CubicSpline, &separations[..4], h).is_err());
        // The second derivative along a tilted direction, from the same side.
        let n = [0.6, -0.8];
        let curvature = point_second_derivative(&basis, Weight::CubicSpline, &separations, h, &n)
            .unwrap()
            .iter()
            .zip(&separations)
            .map(|(a, s)| a * at(s, [0, 0]))
            .sum::<f64>();
        let exact = n[0] * n[0] * at(&[0.0; 2], [2, 0])
            + 2.0 * n[0] * n[1] * at(&[0.0; 2], [1, 1])
            + n[1] * n[1] * at(&[0.0; 2], [0, 2]);
        assert!(
            (curvature - exact).abs() < 1e-9 * exact.abs().max(1.0),
            "n . H . n: {curvature} vs {exact}"
        );
    }

    #[test]
    fn partition_of_unity_and_nullity_hold_near_boundaries() {
        let d2 = Domain::new([0.0; 2], [1.0; 2], [false, true]).unwrap();
        let cloud = Cloud::jittered(d2, [16, 16], 1.5, 0.5, 5).unwrap();
        let nb = Neighbours::search(&cloud).unwrap();
        let ops =
            MlsOperators::build(&cloud, &nb, Basis::new(2).unwrap(), Weight::CubicSpline).unwrap();
        for i in 0..cloud.len() {
            let unity: f64 = nb.slots(i).map(|s| ops.column(s)[0]).sum();
            assert!((unity - 1.0).abs() < 1e-12, "particle {i}: sum N = {unity}");
            let mut null = [0.0; 2];
            for s in nb.slots(i) {
                let g = ops.gradient_weight(i, s);
                null[0] += g[0] * cloud.h[i];
                null[1] += g[1] * cloud.h[i];
            }
            assert!(
                null[0].abs() < 1e-12 && null[1].abs() < 1e-12,
                "particle {i}: {null:?}"
            );
        }
    }

    #[test]
    fn too_few_neighbours_is_an_error_naming_the_particle() {
        let d1 = Domain::new([0.0], [4.0], [false]).unwrap();
        let cloud = Cloud::lattice(d1, [32], 0.6).unwrap();
        let nb = Neighbours::search(&cloud).unwrap();
        let err = MlsOperators::build(&cloud, &nb, Basis::new(2).unwrap(), Weight::CubicSpline)
            .unwrap_err();
        match &err {
            SolverError::SingularMoments {
                particle,
                basis_terms,
                ..
            } => {
                assert_eq!(*particle, 0);
                assert_eq!(*basis_terms, 3);
            }
            other => panic!("unexpected error {other:?}"),
        }
        let text = err.to_string();
        assert!(
            text.contains("particle 0") && text.contains("neighbours"),
            "{text}"
        );
    }
}
