//! Shared set-up of the `sphmls` benchmarks in `benches/`: the clouds, smooth
//! flow states, the criterion configuration and the fixed-size thread pools.
//!
//! Every benchmark is run once per entry of [`THREADS`], inside
//! `pool.install`, so the report gives both the one-core cost per particle
//! and the parallel speed-up.

use criterion::{Criterion, SamplingMode};
use rayon::{ThreadPool, ThreadPoolBuilder};
use sphmls::{Cloud, Domain, IdealGas, Point, Primitive, State};
use std::time::Duration;

/// Smoothing-length factor `h = sigma V^(1/D)` of every benchmark cloud.
pub const SIGMA: f64 = 1.5;

/// Thread counts each benchmark is run with.
pub const THREADS: [usize; 2] = [1, 2];

/// Criterion settings that keep the whole suite to a few minutes on a small
/// machine: 10 samples, 1 s warm-up, 3 s measurement.
pub fn criterion() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .without_plots()
}

/// Flat sampling (the same iteration count in every sample) suits kernels of
/// milliseconds to a second, where linear sampling would need 55 iterations.
pub const SAMPLING: SamplingMode = SamplingMode::Flat;

/// A rayon pool of exactly `threads` workers.
pub fn pool(threads: usize) -> ThreadPool {
    ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("building a rayon thread pool")
}

/// The benchmark-id parameter naming a thread count.
pub fn threads_label(threads: usize) -> String {
    if threads == 1 {
        "1-thread".to_string()
    } else {
        format!("{threads}-threads")
    }
}

/// A periodic `n x n` lattice on `[-5, 5]²` (the isentropic-vortex box).
pub fn lattice_2d(n: usize) -> Cloud<2> {
    let domain = Domain::periodic([-5.0; 2], [5.0; 2]).expect("2D domain");
    Cloud::lattice(domain, [n; 2], SIGMA).expect("2D lattice")
}

/// A periodic `n x n x n` lattice on `[0, 2 pi]³` (the Taylor-Green box).
pub fn lattice_3d(n: usize) -> Cloud<3> {
    let tau = 2.0 * std::f64::consts::PI;
    let domain = Domain::periodic([0.0; 3], [tau; 3]).expect("3D domain");
    Cloud::lattice(domain, [n; 3], SIGMA).expect("3D lattice")
}

/// The isentropic vortex of Shu (strength beta = 5, centred at the origin)
/// advected by a uniform flow (0.5, 0.3): smooth, with non-uniform density,
/// velocity and pressure (`p = rho^gamma`, R = 1).
pub fn isentropic_vortex(gas: &IdealGas, x: &[Point<2>]) -> Vec<State<2>> {
    let gamma = gas.gamma;
    let beta = 5.0;
    let pi = std::f64::consts::PI;
    x.iter()
        .map(|p| {
            let r2 = p[0] * p[0] + p[1] * p[1];
            let e = (0.5 * (1.0 - r2)).exp();
            let du = beta / (2.0 * pi) * e;
            let t = 1.0 - (gamma - 1.0) * beta * beta / (8.0 * gamma * pi * pi) * e * e;
            let rho = t.powf(1.0 / (gamma - 1.0));
            gas.conservative(&Primitive {
                rho,
                u: [0.5 - du * p[1], 0.3 + du * p[0]],
                p: rho.powf(gamma),
            })
        })
        .collect()
}

/// The Taylor-Green vortex at Mach 0.1 (V0 = 1, p0 = 1 / (gamma M²)), with
/// an isothermal density `rho = p / p0` so that every variable varies.
pub fn taylor_green(gas: &IdealGas, x: &[Point<3>]) -> Vec<State<3>> {
    let mach: f64 = 0.1;
    let p0 = 1.0 / (gas.gamma * mach * mach);
    x.iter()
        .map(|q| {
            let (sx, cx) = q[0].sin_cos();
            let (sy, cy) = q[1].sin_cos();
            let cz = q[2].cos();
            let p =
                p0 + ((2.0 * q[0]).cos() + (2.0 * q[1]).cos()) * ((2.0 * q[2]).cos() + 2.0) / 16.0;
            gas.conservative(&Primitive {
                rho: p / p0,
                u: [sx * cy * cz, -cx * sy * cz, 0.0],
                p,
            })
        })
        .collect()
}
