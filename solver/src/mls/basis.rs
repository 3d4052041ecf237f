//! The complete monomial basis `p(xi)` of degree k in D dimensions, in scaled
//! coordinates `xi = (x - x_i) / h_i` (DESIGN.md 2.1).

use crate::error::{Result, SolverError};

/// Largest number of basis terms: the cubic basis in 3D has 20.
pub const MAX_TERMS: usize = 20;

/// Monomials ordered by total degree: `1`, then the D linear terms in axis
/// order (so rows `1..=D` of `B_i` give the gradient weights), then the
/// quadratic terms, then the cubic ones.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Basis<const D: usize> {
    degree: usize,
    exponents: Vec<[u8; D]>,
}

impl<const D: usize> Basis<D> {
    /// The complete basis of degree 1, 2 or 3.
    pub fn new(degree: usize) -> Result<Self> {
        if !(1..=3).contains(&degree) || !(1..=3).contains(&D) {
            return Err(SolverError::invalid(
                "degree",
                degree,
                "the MLS basis degree must be 1, 2 or 3 (in 1, 2 or 3 dimensions)",
            ));
        }
        let mut exponents = Vec::new();
        for total in 0..=degree {
            let mut terms = Vec::new();
            collect_exponents::<D>(total as u8, 0, [0; D], &mut terms);
            // Lexicographic descending: x², xy, y² and, for degree one, x before y.
            terms.sort_by(|a, b| b.cmp(a));
            exponents.extend(terms);
        }
        Ok(Self { degree, exponents })
    }

    /// Polynomial degree k.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of terms m.
    #[inline]
    pub fn len(&self) -> usize {
        self.exponents.len()
    }

    /// Always false: a basis has at least the constant and linear terms.
    pub fn is_empty(&self) -> bool {
        self.exponents.is_empty()
    }

    /// Exponent tuple of each term.
    pub fn exponents(&self) -> &[[u8; D]] {
        &self.exponents
    }

    /// Fills `out[..m]` with `p(xi)`, written out term by term in the order of
    /// [`Basis::exponents`].
    #[inline(always)]
    pub fn eval(&self, xi: &[f64; D], out: &mut [f64]) {
        let m = self.len();
        out[..m].copy_from_slice(&cubic_terms(xi)[..m]);
    }

    /// `p(xi)` for a basis of M terms, M known at compile time: the hot path
    /// of every fit and reconstruction, where [`Basis::eval`]'s run-time
    /// length would cost a `memcpy` call per evaluation.
    #[inline(always)]
    pub fn eval_fixed<const M: usize>(&self, xi: &[f64; D]) -> [f64; M] {
        debug_assert_eq!(M, self.len(), "basis of {} terms", self.len());
        let terms = cubic_terms(xi);
        std::array::from_fn(|t| terms[t])
    }

    /// `∂p/∂xi_d` of every term for each axis d, M known at compile time: the
    /// values of [`Basis::eval_derivative`] with `alpha = e_d`, bit for bit,
    /// without its loops (the viscous flux needs them at every midpoint).
    #[inline(always)]
    pub fn gradient_fixed<const M: usize>(&self, xi: &[f64; D]) -> [[f64; M]; D] {
        debug_assert_eq!(M, self.len(), "basis of {} terms", self.len());
        let g = cubic_gradient(xi);
        std::array::from_fn(|d| std::array::from_fn(|t| g[d][t]))
    }

    /// `(-1)^(degree of term t)`: `p(-xi) = parity * p(xi)` term by term.
    pub fn parity(&self) -> Vec<f64> {
        self.exponents
            .iter()
            .map(|e| {
                if e.iter().map(|&k| k as u32).sum::<u32>() % 2 == 0 {
                    1.0
                } else {
                    -1.0
                }
            })
            .collect()
    }

    /// Fills `out[..m]` with the mixed derivative `∂^alpha p(xi)` with respect to xi
    /// (divide by `h^|alpha|` for a derivative in x).
    pub fn eval_derivative(&self, xi: &[f64; D], alpha: [u8; D], out: &mut [f64]) {
        let powers = self.powers(xi);
        for (o, e) in out.iter_mut().zip(&self.exponents) {
            let mut v = 1.0;
            for d in 0..D {
                let (ed, ad) = (e[d], alpha[d]);
                if ad > ed {
                    v = 0.0;
                    break;
                }
                let falling: u32 = ((ed - ad + 1)..=ed).map(u32::from).product();
                v *= falling as f64 * powers[d][(ed - ad) as usize];
            }
            *o = v;
        }
    }

    #[inline]
    fn powers(&self, xi: &[f64; D]) -> [[f64; 4]; D] {
        std::array::from_fn(|d| {
            let x = xi[d];
            [1.0, x, x * x, x * x * x]
        })
    }
}

fn collect_exponents<const D: usize>(
    left: u8,
    axis: usize,
    current: [u8; D],
    out: &mut Vec<[u8; D]>,
) {
    if axis == D - 1 {
        let mut e = current;
        e[axis] = left;
        out.push(e);
        return;
    }
    for k in 0..=left {
        let mut e = current;
        e[axis] = k;
        collect_exponents::<D>(left - k, axis + 1, e, out);
    }
}

/// Exponents of the monomials of [`cubic_terms`] in D dimensions, in its
/// order (a basis of m terms is the first m; unused entries are zero).
const fn cubic_exponents(dim: usize) -> [[u8; 3]; MAX_TERMS] {
    let mut out = [[0; 3]; MAX_TERMS];
    match dim {
        1 => {
            let mut k = 0;
            while k < 4 {
                out[k] = [k as u8, 0, 0];
                k += 1;
            }
        }
        2 => {
            let e: [[u8; 3]; 10] = [
                [0, 0, 0],
                [1, 0, 0],
                [0, 1, 0],
                [2, 0, 0],
                [1, 1, 0],
                [0, 2, 0],
                [3, 0, 0],
                [2, 1, 0],
                [1, 2, 0],
                [0, 3, 0],
            ];
            let mut k = 0;
            while k < 10 {
                out[k] = e[k];
                k += 1;
            }
        }
        _ => {
            out = [
                [0, 0, 0],
                [1, 0, 0],
                [0, 1, 0],
                [0, 0, 1],
                [2, 0, 0],
                [1, 1, 0],
                [1, 0, 1],
                [0, 2, 0],
                [0, 1, 1],
                [0, 0, 2],
                [3, 0, 0],
                [2, 1, 0],
                [2, 0, 1],
                [1, 2, 0],
                [1, 1, 1],
                [1, 0, 2],
                [0, 3, 0],
                [0, 2, 1],
                [0, 1, 2],
                [0, 0, 3],
            ];
        }
    }
    out
}

/// `depends[d][t]`: whether term t of the D-dimensional basis depends on
/// xi_d, i.e. whether `∂p_t/∂xi_d` can be non-zero. A quadratic basis has 3
/// such terms of 6 per axis in 2D and 4 of 10 in 3D; sums over the gradient
/// of a fit skip the rest (their products are exact zeros).
pub const fn depends_on_axis(dim: usize) -> [[bool; MAX_TERMS]; 3] {
    let e = cubic_exponents(dim);
    let mut out = [[false; MAX_TERMS]; 3];
    let mut d = 0;
    while d < 3 {
        let mut t = 0;
        while t < MAX_TERMS {
            out[d][t] = d < dim && e[t][d] > 0;
            t += 1;
        }
        d += 1;
    }
    out
}

/// `odd[t]`: whether term t of the D-dimensional basis has odd degree, so
/// that `p_t(-xi) = -p_t(xi)` (the mirror image of [`Basis::parity`], known
/// at compile time).
pub const fn odd_terms(dim: usize) -> [bool; MAX_TERMS] {
    let e = cubic_exponents(dim);
    let mut out = [false; MAX_TERMS];
    let mut t = 0;
    while t < MAX_TERMS {
        let degree = e[t][0] + e[t][1] + e[t][2];
        out[t] = degree % 2 == 1;
        t += 1;
    }
    out
}

/// Every monomial of degree <= 3 in D variables, in the order of
/// [`Basis::exponents`] (degree by degree, lexicographic within a degree);
/// a basis of m terms is the first m. Unused entries are zero.
#[inline(always)]
fn cubic_terms<const D: usize>(xi: &[f64; D]) -> [f64; MAX_TERMS] {
    let a = xi[0];
    let b = if D > 1 { xi[1 % D] } else { 0.0 };
    let c = if D > 2 { xi[2 % D] } else { 0.0 };
    let mut out = [0.0; MAX_TERMS];
    match D {
        1 => out[..4].copy_from_slice(&[1.0, a, a * a, a * a * a]),
        2 => {
            let (aa, bb) = (a * a, b * b);
            out[..10].copy_from_slice(&[1.0, a, b, aa, a * b, bb, aa * a, aa * b, a * bb, bb * b]);
        }
        _ => {
            let (aa, bb, cc) = (a * a, b * b, c * c);
            out = [
                1.0,
                a,
                b,
                c,
                aa,
                a * b,
                a * c,
                bb,
                b * c,
                cc,
                aa * a,
                aa * b,
                aa * c,
                a * bb,
                a * b * c,
                a * cc,
                bb * b,
                bb * c,
                b * cc,
                cc * c,
            ];
        }
    }
    out
}

/// The xi-gradient of [`cubic_terms`], axis by axis, each product formed as
/// [`Basis::eval_derivative`] forms it (`(k a^(k-1)) * b^l ...`).
#[inline(always)]
fn cubic_gradient<const D: usize>(xi: &[f64; D]) -> [[f64; MAX_TERMS]; D] {
    let a = xi[0];
    let b = if D > 1 { xi[1 % D] } else { 0.0 };
    let c = if D > 2 { xi[2 % D] } else { 0.0 };
    let (aa, bb, cc) = (a * a, b * b, c * c);
    let (a2, b2, c2) = (2.0 * a, 2.0 * b, 2.0 * c);
    let mut out = [[0.0; MAX_TERMS]; D];
    match D {
        1 => out[0][..4].copy_from_slice(&[0.0, 1.0, a2, 3.0 * aa]),
        2 => {
            out[0][..10].copy_from_slice(&[0.0, 1.0, 0.0, a2, b, 0.0, 3.0 * aa, a2 * b, bb, 0.0]);
            out[1 % D][..10].copy_from_slice(&[
                0.0,
                0.0,
                1.0,
                0.0,
                a,
                b2,
                0.0,
                aa,
                a * b2,
                3.0 * bb,
            ]);
        }
        _ => {
            out[0] = [
                0.0,
                1.0,
                0.0,
                0.0,
                a2,
                b,
                c,
                0.0,
                0.0,
                0.0,
                3.0 * aa,
                a2 * b,
                a2 * c,
                bb,
                b * c,
                cc,
                0.0,
                0.0,
                0.0,
                0.0,
            ];
            out[1 % D] = [
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                a,
                0.0,
                b2,
                c,
                0.0,
                0.0,
                aa,
                0.0,
                a * b2,
                a * c,
                0.0,
                3.0 * bb,
                b2 * c,
                cc,
                0.0,
            ];
            out[2 % D] = [
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                a,
                0.0,
                b,
                c2,
                0.0,
                0.0,
                aa,
                0.0,
                a * b,
                a * c2,
                0.0,
                bb,
                b * c2,
                3.0 * cc,
            ];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_table_matches_the_basis() {
        fn check<const D: usize>() {
            let table = cubic_exponents(D);
            for degree in 1..=3 {
                let basis = Basis::<D>::new(degree).unwrap();
                for (t, e) in basis.exponents().iter().enumerate() {
                    assert_eq!(&table[t][..D], &e[..], "D = {D}, degree {degree}, term {t}");
                }
            }
            // A term depends on an axis exactly where its xi-derivative is not
            // identically zero.
            let depends = depends_on_axis(D);
            let xi: [f64; D] = std::array::from_fn(|d| 0.3 + 0.2 * d as f64);
            let g = cubic_gradient(&xi);
            for d in 0..D {
                for t in 0..MAX_TERMS {
                    assert_eq!(depends[d][t], g[d][t] != 0.0, "D = {D}, axis {d}, term {t}");
                }
            }
        }
        check::<1>();
        check::<2>();
        check::<3>();
    }

    #[test]
    fn term_counts_and_order() {
        assert_eq!(Basis::<1>::new(2).unwrap().len(), 3);
        assert_eq!(Basis::<2>::new(2).unwrap().len(), 6);
        assert_eq!(Basis::<3>::new(2).unwrap().len(), 10);
        assert_eq!(Basis::<1>::new(3).unwrap().len(), 4);
        assert_eq!(Basis::<2>::new(3).unwrap().len(), 10);
        assert_eq!(Basis::<3>::new(3).unwrap().len(), MAX_TERMS);
        let b = Basis::<3>::new(2).unwrap();
        assert_eq!(
            &b.exponents()[..4],
            &[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
        );
        assert!(Basis::<2>::new(4).is_err());
    }

    #[test]
    fn fast_evaluation_matches_exponents() {
        fn check<const D: usize>() {
            for degree in 1..=3 {
                let b = Basis::<D>::new(degree).unwrap();
                let xi: [f64; D] = std::array::from_fn(|d| 0.37 - 0.61 * d as f64);
                let (mut fast, mut slow) = ([0.0; MAX_TERMS], [0.0; MAX_TERMS]);
                b.eval(&xi, &mut fast[..b.len()]);
                b.eval_derivative(&xi, [0; D], &mut slow[..b.len()]);
                assert_eq!(fast, slow, "D = {D}, degree {degree}");
                let minus: [f64; D] = std::array::from_fn(|d| -xi[d]);
                let mut flipped = [0.0; MAX_TERMS];
                b.eval(&minus, &mut flipped[..b.len()]);
                for ((f, s), p) in flipped.iter().zip(fast).zip(b.parity()) {
                    assert!((f - p * s).abs() < 1e-15);
                }
            }
        }
        check::<1>();
        check::<2>();
        check::<3>();
    }

    #[test]
    fn fixed_size_evaluation_matches_eval_bit_for_bit() {
        fn check<const D: usize, const M: usize>(degree: usize) {
            let basis = Basis::<D>::new(degree).unwrap();
            for k in 0..50 {
                let xi: [f64; D] =
                    std::array::from_fn(|d| ((k * 7 + d * 13) as f64 * 0.618).sin() * 2.1);
                let mut slow = [0.0; M];
                basis.eval(&xi, &mut slow);
                let fast: [f64; M] = basis.eval_fixed(&xi);
                assert_eq!(
                    fast.map(f64::to_bits),
                    slow.map(f64::to_bits),
                    "D = {D}, degree {degree}"
                );
            }
        }
        check::<1, 2>(1);
        check::<1, 4>(3);
        check::<2, 6>(2);
        check::<2, 10>(3);
        check::<3, 10>(2);
        check::<3, MAX_TERMS>(3);
    }

    #[test]
    fn fixed_size_gradient_matches_eval_derivative_bit_for_bit() {
        fn check<const D: usize, const M: usize>(degree: usize) {
            let basis = Basis::<D>::new(degree).unwrap();
            for k in 0..50 {
                let xi: [f64; D] =
                    std::array::from_fn(|d| ((k * 5 + d * 11) as f64 * 0.377).cos() * 1.9);
                let fast: [[f64; M]; D] = basis.gradient_fixed(&xi);
                for (d, row) in fast.iter().enumerate() {
                    let mut alpha = [0u8; D];
                    alpha[d] = 1;
                    let mut slow = [0.0; M];
                    basis.eval_derivative(&xi, alpha, &mut slow);
                    assert_eq!(
                        row.map(f64::to_bits),
                        slow.map(f64::to_bits),
                        "D = {D}, axis {d}"
                    );
                }
            }
        }
        check::<1, 3>(2);
        check::<1, 4>(3);
        check::<2, 3>(1);
        check::<2, 6>(2);
        check::<2, 10>(3);
        check::<3, 4>(1);
        check::<3, 10>(2);
        check::<3, MAX_TERMS>(3);
    }

    #[test]
    fn derivatives_of_monomials() {
        let b = Basis::<2>::new(3).unwrap();
        let xi = [0.3, -0.7];
        let mut d = [0.0; 10];
        b.eval_derivative(&xi, [2, 1], &mut d);
        for (e, v) in b.exponents().iter().zip(d) {
            let expect = if *e == [2, 1] { 2.0 } else { 0.0 };
            assert!((v - expect).abs() < 1e-15, "{e:?}");
        }
        b.eval_derivative(&xi, [1, 0], &mut d);
        let k = b.exponents().iter().position(|e| *e == [2, 1]).unwrap();
        assert!((d[k] - 2.0 * 0.3 * -0.7).abs() < 1e-15);
    }
}
