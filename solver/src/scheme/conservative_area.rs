//! The conservative area vectors of [`AreaForm::Conservative`](crate::AreaForm):
//! the paper's antisymmetric `A_ij = V_i g_ij - V_j g_ji` (eq. 7) moved, by the
//! least change, onto the discrete geometric conservation law
//! `sum_j A_ij = 0` on any cloud, antisymmetry kept (after the reciprocity and
//! closure conditions of Chiu, Wang, Hu and Jameson, SIAM J. Sci. Comput. 34,
//! 2012). Then `F_H(U_i) . sum_j A_ij` of eq. (10) vanishes: the pair form
//! conserves mass, momentum and energy exactly and a constant state has zero
//! residual, and the central part of the flux carries no energy (for linear
//! advection, `sum_i u_i sum_j A_ij (u_i + u_j) / 2 = 0`), which is what keeps the
//! scheme stable on jittered clouds.
//!
//! The correction minimises `sum_pairs |A_ij - A0_ij|² / |A0_ij|` under the
//! closure: `A_ij = A0_ij + |A0_ij| (lambda_i - lambda_j)`, where for each axis d
//! the multipliers solve the weighted graph Laplacian
//! `sum_j |A0_ij| (lambda_i - lambda_j) = -sum_j A0_ij[d]` by conjugate gradients
//! (about 2 N^(1/D) iterations). On a lattice the paper's areas are closed
//! already and nothing changes. Exactness for linear fluxes,
//! `sum_j A_ij (x_j - x_i)ᵀ / 2 = V_i I`, is not imposed: as a constraint beside
//! the closure it makes the system's condition number grow like N^(4/D), beyond
//! what unpreconditioned iterations solve, so the form is first order in its
//! truncation error off the lattice (the `clouds` report measures what that costs).
//!
//! The closure can hold only where every particle is interior (a bounded cloud
//! needs boundary faces), so the form needs a fully periodic domain.

use crate::cloud::Point;
use crate::error::{Result, SolverError};
use rayon::prelude::*;

/// Residual, relative to the norm of the initial closure defect, at which the
/// conjugate gradients stop.
const TOLERANCE: f64 = 1e-14;

/// Iterations allowed before the solve is declared failed.
const MAX_ITERATIONS: usize = 20_000;

/// Particles per parallel task; fixed so that every sum is taken in the same
/// order whatever the number of threads.
const CHUNK: usize = 512;

/// The pairs of every particle in CSR form, as [`Geometry`](crate::Geometry)
/// stores them: `offsets[i]..offsets[i + 1]` index `partner`.
pub(crate) struct PairGraph<'a> {
    pub offsets: &'a [usize],
    pub partner: &'a [u32],
}

impl PairGraph<'_> {
    fn len(&self) -> usize {
        self.offsets.len() - 1
    }
}

/// Corrects `area` (the paper's antisymmetric areas, one per directed pair of
/// `graph`) in place onto the closure, as the module describes.
pub(crate) fn correct<const D: usize>(graph: &PairGraph<'_>, area: &mut [Point<D>]) -> Result<()> {
    let weight: Vec<f64> = area
        .iter()
        .map(|a| a.iter().map(|c| c * c).sum::<f64>().sqrt())
        .collect();
    let laplacian = Laplacian {
        graph,
        weight: &weight,
    };
    for d in 0..D {
        let component: Vec<f64> = area.iter().map(|a| a[d]).collect();
        let defect: Vec<f64> = laplacian.sums(&component).iter().map(|s| -s).collect();
        let lambda = laplacian.solve(&defect, d)?;
        for (a, t) in area.iter_mut().zip(laplacian.differences(&lambda)) {
            a[d] += t;
        }
    }
    Ok(())
}

/// The weighted graph Laplacian `(L lambda)_i = sum_j w_ij (lambda_i - lambda_j)`.
struct Laplacian<'a> {
    graph: &'a PairGraph<'a>,
    weight: &'a [f64],
}

impl Laplacian<'_> {
    /// `sum_j t_ij` for values t on the directed pairs.
    fn sums(&self, t: &[f64]) -> Vec<f64> {
        let g = self.graph;
        (0..g.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| sum(t[g.offsets[i]..g.offsets[i + 1]].iter().copied()))
            .collect()
    }

    /// `t_ij = w_ij (lambda_i - lambda_j)`, antisymmetric to the last bit.
    fn differences(&self, lambda: &[f64]) -> Vec<f64> {
        let g = self.graph;
        (0..g.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .flat_map_iter(|i| {
                (g.offsets[i]..g.offsets[i + 1])
                    .map(move |k| self.weight[k] * (lambda[i] - lambda[g.partner[k] as usize]))
            })
            .collect()
    }

    fn apply(&self, lambda: &[f64]) -> Vec<f64> {
        self.sums(&self.differences(lambda))
    }

    /// The diagonal `sum_j w_ij`.
    fn diagonal(&self) -> Vec<f64> {
        self.sums(self.weight)
    }

    /// Jacobi-preconditioned conjugate gradients from zero for `L lambda = b`.
    /// L is singular (constants), b sums to zero (the areas are antisymmetric),
    /// and the residual is kept off the constants.
    fn solve(&self, b: &[f64], axis: usize) -> Result<Vec<f64>> {
        let diagonal = self.diagonal();
        if let Some(i) = diagonal.iter().position(|w| !(*w > 0.0)) {
            return Err(SolverError::invalid(
                "area",
                "conservative",
                format!("particle {i} has no partner to exchange area with"),
            ));
        }
        let precondition = |r: &[f64]| -> Vec<f64> {
            let mut z: Vec<f64> = r.iter().zip(&diagonal).map(|(r, w)| r / w).collect();
            remove_mean(&mut z);
            z
        };
        let mut x = vec![0.0; b.len()];
        let mut r = b.to_vec();
        remove_mean(&mut r);
        let norm_b = dot(&r, &r).sqrt();
        let mut z = precondition(&r);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        for _ in 0..MAX_ITERATIONS {
            if dot(&r, &r).sqrt() <= TOLERANCE * norm_b {
                return Ok(x);
            }
            let q = self.apply(&p);
            let alpha = rz / dot(&p, &q);
            x.iter_mut().zip(&p).for_each(|(x, p)| *x += alpha * p);
            r.iter_mut().zip(&q).for_each(|(r, q)| *r -= alpha * q);
            remove_mean(&mut r);
            z = precondition(&r);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            p.iter_mut().zip(&z).for_each(|(p, z)| *p = z + beta * *p);
        }
        Err(SolverError::invalid(
            "area",
            "conservative",
            format!(
                "the closure correction along axis {axis} did not converge in {MAX_ITERATIONS} iterations (relative residual {:.1e})",
                dot(&r, &r).sqrt() / norm_b
            ),
        ))
    }
}

/// A sum in a fixed order.
fn sum(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |acc, v| acc + v)
}

/// `sum_i a_i b_i`, in chunks of fixed size summed in order.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(a, b)| sum(a.iter().zip(b).map(|(x, y)| x * y)))
        .collect();
    sum(partial.into_iter())
}

fn remove_mean(v: &mut [f64]) {
    let mean = sum(v.iter().copied()) / v.len() as f64;
    v.iter_mut().for_each(|x| *x -= mean);
}
