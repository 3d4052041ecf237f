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
    /// [`Basis::exponents`] (the hot path of every reconstruction).
    #[inline(always)]
    pub fn eval(&self, xi: &[f64; D], out: &mut [f64]) {
        let a = xi[0];
        let b = if D > 1 { xi[1 % D] } else { 0.0 };
        let c = if D > 2 { xi[2 % D] } else { 0.0 };
        match D {
            1 => {
                let terms = [1.0, a, a * a, a * a * a];
                out[..=self.degree].copy_from_slice(&terms[..=self.degree]);
            }
            2 => {
                let (aa, bb) = (a * a, b * b);
                let terms = [1.0, a, b, aa, a * b, bb, aa * a, aa * b, a * bb, bb * b];
                let m = [0, 3, 6, 10][self.degree];
                out[..m].copy_from_slice(&terms[..m]);
            }
            _ => {
                let (aa, bb, cc) = (a * a, b * b, c * c);
                let terms = [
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
                let m = [0, 4, 10, 20][self.degree];
                out[..m].copy_from_slice(&terms[..m]);
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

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
