//! The cases the distributed-run tests (`parallel.rs`, `mpi.rs`) run on one
//! and on several ranks, and the comparison of their final states.

#![allow(dead_code)] // each test file uses its part

pub mod threads;

use sphmls::parallel::Halo;
use sphmls::physics::Viscosity;
use sphmls::{Cloud, Domain, IdealGas, Primitive, SchemeOptions, State};
use std::f64::consts::PI;

/// A case: cloud, initial states, options, end time and CFL number.
pub struct Case<const D: usize> {
    pub cloud: Cloud<D>,
    pub states: Vec<State<D>>,
    pub options: SchemeOptions,
    pub t_end: f64,
    pub cfl: f64,
}

/// A Gaussian vortex on a jittered 2D periodic cloud of n² particles,
/// Euler equations, Eulerian particles.
pub fn vortex_2d(n: usize) -> Case<2> {
    let gas = IdealGas::default();
    let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud = Cloud::jittered(dom, [n, n], 1.5, 0.3, 11).unwrap();
    let states = cloud
        .x
        .iter()
        .map(|x| {
            let (dx, dy) = (x[0] - 0.5, x[1] - 0.5);
            let e = (-(dx * dx + dy * dy) * 20.0).exp();
            gas.conservative(&Primitive {
                rho: 1.0 + 0.1 * e,
                u: [0.3 - dy * e, 0.2 + dx * e],
                p: 1.0 - 0.05 * e,
            })
        })
        .collect();
    Case {
        cloud,
        states,
        options: SchemeOptions::default(),
        t_end: 0.05,
        cfl: 0.4,
    }
}

/// The vortex of [`vortex_2d`] for Lagrangian particles, long enough that
/// they cross between the ranks: at the mean speed 0.36 they move about a
/// spacing and a half (n = 30).
pub fn lagrangian_vortex_2d() -> Case<2> {
    Case {
        t_end: 0.15,
        ..vortex_2d(30)
    }
}

/// The compressible Taylor-Green vortex on an n³ jittered periodic cloud
/// of the box `[0, 2 pi]³`, Navier-Stokes (Re 100 on the unit velocity).
pub fn taylor_green_3d(n: usize) -> Case<3> {
    let gas = IdealGas::default();
    let dom = Domain::periodic([0.0; 3], [2.0 * PI; 3]).unwrap();
    let cloud = Cloud::jittered(dom, [n, n, n], 1.4, 0.2, 5).unwrap();
    let p0 = 1.0 / (gas.gamma * 0.1 * 0.1);
    let states = cloud
        .x
        .iter()
        .map(|x| {
            let (s, c) = (|v: f64| v.sin(), |v: f64| v.cos());
            gas.conservative(&Primitive {
                rho: 1.0,
                u: [
                    s(x[0]) * c(x[1]) * c(x[2]),
                    -c(x[0]) * s(x[1]) * c(x[2]),
                    0.0,
                ],
                p: p0 + ((c(2.0 * x[0]) + c(2.0 * x[1])) * (c(2.0 * x[2]) + 2.0)) / 16.0,
            })
        })
        .collect();
    let options = SchemeOptions {
        viscosity: Some(Viscosity::constant(0.01, 0.71).unwrap()),
        ..SchemeOptions::default()
    };
    Case {
        cloud,
        states,
        options,
        t_end: 0.05,
        cfl: 0.5,
    }
}

/// Particles per axis of the 3D Taylor-Green case of the tests: the
/// fewest for which a rank of two holds part of the cloud only (the reach of
/// the halo, 4h = 1.47 each side of a half box of 3.14, leaves about 0.2
/// of the box length 2 pi out of it).
pub const TGV_N: usize = 24;

/// A real halo on a cloud of n: the rank holds copies, not the whole cloud.
pub fn assert_real_halo(halo: &Halo, n: usize) {
    assert!(
        halo.copies() > 0 && halo.len() < n,
        "{} particles with {} copies of {n}",
        halo.len(),
        halo.copies()
    );
}

/// The largest difference between two runs' states relative to the
/// state's scale, and whether they are equal bit for bit.
pub fn compare<const D: usize>(a: &[State<D>], b: &[State<D>]) -> (f64, bool) {
    assert_eq!(a.len(), b.len(), "particle counts");
    let mut worst = 0.0f64;
    let mut bitwise = true;
    for (u, v) in a.iter().zip(b) {
        let (u, v) = (u.to_vec(), v.to_vec());
        let scale = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in u.iter().zip(&v) {
            bitwise &= x.to_bits() == y.to_bits();
            worst = worst.max((x - y).abs() / scale);
        }
    }
    (worst, bitwise)
}
