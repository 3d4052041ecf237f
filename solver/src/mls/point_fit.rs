//! MLS fits (eqs. 12-13) centred on a point that need not be a particle
//! (a wall or body point): the weights of the neighbours' values in the
//! fitted value, gradient and second derivative there.

use super::basis::{Basis, MAX_TERMS};
use super::operator::{build_particle, Refusal};
use super::weight::Weight;
use crate::cloud::Point;

/// The MLS fit (eqs. 12-13) centred on a point `x` that need not be a
/// particle, from the values at `x + separations[k]` with smoothing length
/// `h`, reduced to its value and gradient at `x`: for each point k the weight
/// `v_k` of its value in the fitted value and the weights `g_k` of its value
/// in the fitted gradient, `f(x) ~ sum_k v_k f_k`, `grad f(x) ~ sum_k g_k f_k`.
/// Exact for the polynomials of `basis` however the points lie, one-sided
/// included. Refuses a singular or badly conditioned moment matrix.
pub fn point_fit<const D: usize>(
    basis: &Basis<D>,
    weight: Weight,
    separations: &[Point<D>],
    h: f64,
) -> std::result::Result<Vec<(f64, Point<D>)>, Refusal> {
    let m = basis.len();
    let mut columns = vec![0.0; separations.len() * m];
    build_particle(basis, weight, separations, h, &mut columns)?;
    let mut value = [0.0; MAX_TERMS];
    basis.eval_derivative(&[0.0; D], [0; D], &mut value[..m]);
    let slopes: [[f64; MAX_TERMS]; D] = std::array::from_fn(|d| {
        let mut alpha = [0u8; D];
        alpha[d] = 1;
        let mut out = [0.0; MAX_TERMS];
        basis.eval_derivative(&[0.0; D], alpha, &mut out[..m]);
        out
    });
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    Ok(columns
        .chunks_exact(m)
        .map(|col| {
            (
                dot(&value[..m], col),
                std::array::from_fn(|d| dot(&slopes[d][..m], col) / h),
            )
        })
        .collect())
}

/// The weights of the MLS fit of [`point_fit`] (eqs. 12-13) in the second
/// derivative along the unit vector `n` at `x`, `n . H(f)(x) . n ~ sum_k a_k f_k`,
/// from the values at `x + separations[k]`. Exact for the polynomials of
/// `basis`, which must hold the quadratics for the derivative to be nonzero.
/// Refuses a singular or badly conditioned moment matrix.
pub fn point_second_derivative<const D: usize>(
    basis: &Basis<D>,
    weight: Weight,
    separations: &[Point<D>],
    h: f64,
    n: &Point<D>,
) -> std::result::Result<Vec<f64>, Refusal> {
    let m = basis.len();
    let mut columns = vec![0.0; separations.len() * m];
    build_particle(basis, weight, separations, h, &mut columns)?;
    // n . H . n = sum_{a, b} n_a n_b d_a d_b, by the derivatives of the basis at 0.
    let mut row = [0.0; MAX_TERMS];
    let mut term = [0.0; MAX_TERMS];
    for a in 0..D {
        for b in 0..D {
            let mut alpha = [0u8; D];
            alpha[a] += 1;
            alpha[b] += 1;
            basis.eval_derivative(&[0.0; D], alpha, &mut term[..m]);
            for (r, t) in row[..m].iter_mut().zip(&term[..m]) {
                *r += n[a] * n[b] * t / (h * h);
            }
        }
    }
    Ok(columns
        .chunks_exact(m)
        .map(|col| row[..m].iter().zip(col).map(|(r, c)| r * c).sum())
        .collect())
}
