//! Linear stability audit about a uniform state on fixed particles
//! (DESIGN.md 2.2b), two ways:
//! - [`growth_rate`]: the spectrum of the semi-discrete operator of eq. (10)
//!   linearised, `dU/dt = J U'`, dense (small clouds). A scheme is linearly
//!   stable on a cloud when no eigenvalue of J has a positive real part; the
//!   largest real part is the growth rate (per unit time) of the worst
//!   perturbation.
//! - [`discrete_growth_rate`]: power iteration on the fully discrete scheme
//!   (SSP-RK3 steps), matrix-free: a small random perturbation is advanced and
//!   renormalised until it is the dominant mode (any cloud size, 2D and 3D).

use crate::cloud::Cloud;
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::physics::State;
use crate::scheme::{residual, Geometry, Rates, SchemeOptions};
use crate::time::Simulation;
use crate::Transport;
use nalgebra::{linalg::Schur, DMatrix};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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
    let scale = component_scales(base);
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

/// The size of each component of `base` (at least 1), by which
/// perturbations are measured.
fn component_scales<const D: usize>(base: State<D>) -> Vec<f64> {
    base.to_vec().iter().map(|v| v.abs().max(1.0)).collect()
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
    let eigenvalues = eigenvalues(jac).ok_or_else(|| {
            SolverError::invalid(
                "cloud",
                cloud.len(),
                format!("the eigen-solve of the linearised operator did not converge in {MAX_QR_ITERATIONS} QR iterations, of it or of its transpose"),
            )
        })?;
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

/// The eigenvalues of `a` by the real Schur decomposition, or of `aᵀ` (the
/// same eigenvalues, another sequence of QR iterations) where nalgebra's
/// shifted QR stalls on `a` without deflating.
fn eigenvalues(a: DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    let transposed = a.transpose();
    [a, transposed].into_iter().find_map(|m| {
        Schur::try_new(m, f64::EPSILON, MAX_QR_ITERATIONS)
            .map(|schur| schur.complex_eigenvalues().iter().copied().collect())
    })
}

/// Settings of [`discrete_growth_rate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerIteration {
    /// CFL number of the SSP-RK3 steps.
    pub cfl: f64,
    /// Time between two renormalisations of the perturbation.
    pub span: f64,
    /// Renormalisations; the rate is the mean growth over the last half.
    pub spans: usize,
    /// Seed of the random initial perturbation.
    pub seed: u64,
}

/// The growth of the fully discrete scheme's dominant perturbation.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteGrowth<const D: usize> {
    /// Mean growth rate per unit time over the last half of the iteration
    /// (positive: the scheme grows).
    pub rate: f64,
    /// The perturbation it converged to, per particle, each component divided
    /// by the base state's size (at least 1), of unit RMS.
    pub mode: Vec<State<D>>,
}

/// RMS size of the perturbation at which it is renormalised; it starts at
/// [`AMPLITUDE`]. Both are small enough that the perturbation stays linear.
const AMPLITUDE: f64 = 1e-8;
const CEILING: f64 = 1e-5;

/// The growth rate of the scheme's SSP-RK3 steps about the uniform state
/// `base` on the fixed particles of `cloud`: a random perturbation of RMS
/// 1e-8 (per component, relative to the base state) is advanced and
/// renormalised every `power.span` (or as soon as it grows a thousandfold),
/// which is the power iteration on the propagator `exp(J t)`: it converges to
/// the mode of the largest growth, the time integrator's effect included.
/// Growth rates well above `1 / (spans span)` converge; below that the
/// estimate is a lower bound of the dominant mode's rate. The uniform state
/// is kept by every area form up to round-off, which is 1e-7 of the
/// perturbation and grows with it.
pub fn discrete_growth_rate<const D: usize>(
    options: &SchemeOptions,
    cloud: &Cloud<D>,
    base: State<D>,
    power: &PowerIteration,
) -> Result<DiscreteGrowth<D>> {
    if !(power.cfl > 0.0 && power.span > 0.0 && power.spans >= 2) {
        return Err(SolverError::invalid(
            "power iteration",
            format!(
                "cfl {}, span {}, spans {}",
                power.cfl, power.span, power.spans
            ),
            "needs cfl > 0, span > 0 and at least 2 spans",
        ));
    }
    let scale = component_scales(base);
    let base_states = vec![base; cloud.len()];
    let mut sim = Simulation::new(
        cloud.clone(),
        base_states.clone(),
        *options,
        Transport::Eulerian,
    )?;
    let steps = (power.span / sim.stable_dt(power.cfl)).ceil().max(1.0) as usize;
    let dt = power.span / steps as f64;
    let mut mode = random_mode(cloud.len(), power.seed);
    let mut growth = Vec::with_capacity(power.spans);
    for _ in 0..power.spans {
        sim.states = perturb(&base_states, &mode, &scale);
        let mut elapsed = 0.0;
        let mut size = AMPLITUDE;
        for _ in 0..steps {
            sim.step(dt)?;
            elapsed += dt;
            mode = difference(&sim.states, base, &scale);
            size = rms(&mode);
            if size > CEILING {
                break;
            }
        }
        growth.push(((size / AMPLITUDE).ln(), elapsed));
        let unit = 1.0 / size;
        mode.iter_mut().for_each(|u| *u = u.scaled(unit));
    }
    let last = &growth[power.spans / 2..];
    let (log, time) = last
        .iter()
        .fold((0.0, 0.0), |(l, t), (dl, dt)| (l + dl, t + dt));
    Ok(DiscreteGrowth {
        rate: log / time,
        mode,
    })
}

/// A seeded perturbation of unit RMS, uniform in each component.
fn random_mode<const D: usize>(n: usize, seed: u64) -> Vec<State<D>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut mode: Vec<State<D>> = (0..n)
        .map(|_| {
            let mut u = State::zero();
            for c in 0..D + 2 {
                component(&mut u, c, rng.random_range(-1.0..=1.0));
            }
            u
        })
        .collect();
    let unit = 1.0 / rms(&mode);
    mode.iter_mut().for_each(|u| *u = u.scaled(unit));
    mode
}

/// `states + AMPLITUDE * mode`, each component of the mode scaled back.
fn perturb<const D: usize>(states: &[State<D>], mode: &[State<D>], scale: &[f64]) -> Vec<State<D>> {
    states
        .iter()
        .zip(mode)
        .map(|(u, m)| {
            let mut out = *u;
            for (c, v) in m.to_vec().iter().enumerate() {
                component(&mut out, c, AMPLITUDE * scale[c] * v);
            }
            out
        })
        .collect()
}

/// `states - base`, each component divided by its scale.
fn difference<const D: usize>(states: &[State<D>], base: State<D>, scale: &[f64]) -> Vec<State<D>> {
    let base = base.to_vec();
    states
        .iter()
        .map(|u| {
            let mut out = State::zero();
            for (c, (x, y)) in u.to_vec().iter().zip(&base).enumerate() {
                component(&mut out, c, (x - y) / scale[c]);
            }
            out
        })
        .collect()
}

/// Root mean square over every particle and component.
fn rms<const D: usize>(mode: &[State<D>]) -> f64 {
    let sum: f64 = mode.iter().flat_map(|u| u.to_vec()).map(|v| v * v).sum();
    (sum / (mode.len() * (D + 2)) as f64).sqrt()
}
