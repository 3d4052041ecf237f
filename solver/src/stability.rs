//! Linear stability audit: the spectrum of the semi-discrete operator of
//! eq. (10) linearised about a uniform state on fixed particles, `dU/dt = J U'`.
//! A scheme is linearly stable on a cloud when no eigenvalue of J has a
//! positive real part; the largest real part is the growth rate (per unit
//! time) of the worst perturbation (DESIGN.md 2.2b).

use crate::cloud::Cloud;
use crate::error::{Result, SolverError};
use crate::physics::State;
use crate::scheme::{residual, Geometry, Rates, SchemeOptions};
use nalgebra::{linalg::Schur, DMatrix};

/// The eigenvalue of the linearised operator with the largest real part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthRate {
    /// Largest real part, per unit time (positive: the scheme grows).
    pub rate: f64,
    /// Its imaginary part, the mode's angular frequency.
    pub frequency: f64,
}

/// Relative step of the central-difference Jacobian: the residual is smooth
/// about a uniform state, so the truncation error, `O(eps²)`, sits far below
/// any growth rate of interest.
const STEP: f64 = 1e-6;

/// QR iterations the real Schur decomposition may take (nalgebra's default,
/// unbounded, never returns on some operators: a lattice's at rest, whose
/// eigenvalues repeat exactly).
const MAX_QR_ITERATIONS: usize = 100_000;

/// The Jacobian `J = d(dU_i/dt)/dU_j` of the Euler or Navier-Stokes residual
/// about the uniform state `base` on the fixed particles of `cloud`, by central
/// differences, one column per particle and component (order rho, rho u, rho E).
/// Dense: `(D + 2) N` squared entries, meant for audits at 16² to 24² or 7³.
pub fn jacobian<const D: usize>(
    options: &SchemeOptions,
    cloud: &Cloud<D>,
    base: State<D>,
) -> Result<DMatrix<f64>> {
    let geometry = Geometry::build(cloud, options)?;
    let n = cloud.len();
    let m = D + 2;
    let still = vec![[0.0; D]; n];
    let scale: Vec<f64> = base.to_vec().iter().map(|v| v.abs().max(1.0)).collect();
    let mut states = vec![base; n];
    let mut rates = Rates::zeros(n);
    let mut rate_of = |states: &[State<D>]| -> Vec<f64> {
        residual(options, &geometry, cloud, states, &still, &mut rates);
        rates
            .conserved
            .iter()
            .zip(&cloud.volume)
            .flat_map(|(r, v)| r.scaled(1.0 / v).to_vec())
            .collect()
    };
    let mut jac = DMatrix::<f64>::zeros(m * n, m * n);
    for col in 0..m * n {
        let (i, c) = (col / m, col % m);
        let eps = STEP * scale[c];
        component(&mut states[i], c, eps);
        let plus = rate_of(&states);
        component(&mut states[i], c, -2.0 * eps);
        let minus = rate_of(&states);
        states[i] = base;
        for (row, (p, q)) in plus.iter().zip(&minus).enumerate() {
            jac[(row, col)] = (p - q) / (2.0 * eps);
        }
    }
    Ok(jac)
}

/// Adds `delta` to component c (rho, momenta, energy) of u.
fn component<const D: usize>(u: &mut State<D>, c: usize, delta: f64) {
    match c {
        0 => u.rho += delta,
        c if c <= D => u.mom[c - 1] += delta,
        _ => u.energy += delta,
    }
}

/// The largest growth rate of the linearised scheme about `base` on `cloud`
/// ([`jacobian`], then a dense eigen-solve).
pub fn growth_rate<const D: usize>(
    options: &SchemeOptions,
    cloud: &Cloud<D>,
    base: State<D>,
) -> Result<GrowthRate> {
    let jac = jacobian(options, cloud, base)?;
    let schur = Schur::try_new(jac, f64::EPSILON, MAX_QR_ITERATIONS).ok_or_else(|| {
            SolverError::invalid(
                "cloud",
                cloud.len(),
                format!("the eigen-solve of the linearised operator did not converge in {MAX_QR_ITERATIONS} QR iterations"),
            )
        })?;
    let eigenvalues = schur.complex_eigenvalues();
    let worst = eigenvalues
        .iter()
        .copied()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .unwrap_or_default();
    Ok(GrowthRate {
        rate: worst.re,
        frequency: worst.im.abs(),
    })
}
