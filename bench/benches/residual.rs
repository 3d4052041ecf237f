//! One evaluation of the inviscid residual of eq. (10),
//! `sphmls::scheme::residual`, with the paper's scheme (quadratic MLS,
//! sigma = 1.5, cubic spline, symmetric areas, conservative reconstruction,
//! Rusanov) and Eulerian nodes (w = 0), on periodic lattices: the isentropic
//! vortex on 64² in 2D and the Taylor-Green vortex on 16³ in 3D. The geometry
//! (neighbours, MLS operators, areas) is built once, outside the timed loop;
//! the timed call includes the fit coefficients `a_i = B_i U`, which the
//! `*-coefficients` ids also time on their own. The number of directed
//! pairs and of pairs whose area is round-off is printed at set-up. The
//! Navier-Stokes residual (Re = 1600, constant viscosity, Prandtl 0.71) is
//! timed on the 32³ Taylor-Green lattice, and each residual also on one core
//! with the AVX2 path off (`*-baseline`). The `*-k3` ids time the 2D Euler
//! and the 3D Navier-Stokes residuals with the cubic basis (10 and 20 terms,
//! DESIGN.md 2.1 and 2.2a) on the same lattices and states.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use sphmls::physics::Viscosity;
use sphmls::scheme::{residual, Rates};
use sphmls::{Cloud, Geometry, Linear, Point, SchemeOptions, State};
use sphmls_bench::{
    isentropic_vortex, lattice_2d, lattice_3d, pool, taylor_green, threads_label, SAMPLING, THREADS,
};
use std::hint::black_box;

fn evaluate<const D: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    options: &SchemeOptions,
    cloud: &Cloud<D>,
    states: &[State<D>],
) {
    let geometry = Geometry::build(cloud, options).unwrap();
    let transport: Vec<Point<D>> = vec![[0.0; D]; cloud.len()];
    let mut rates = Rates::zeros(cloud.len());
    // Pairs whose area vector is round-off (|A_ij| below 1e-12 of the largest):
    // they cost a full flux evaluation but contribute nothing.
    let norm = |a: &Point<D>| a.iter().map(|c| c * c).sum::<f64>().sqrt();
    let largest = (0..cloud.len())
        .flat_map(|i| geometry.areas(i).into_iter().map(|a| norm(&a)))
        .fold(0.0, f64::max);
    let negligible = (0..cloud.len())
        .flat_map(|i| geometry.areas(i).into_iter().map(|a| norm(&a)))
        .filter(|&a| a < 1e-12 * largest)
        .count();
    // Unordered pairs (faces): a directed pair (i, j) starts one unless j < i
    // and (j, i) exists too.
    let faces: usize = (0..cloud.len())
        .map(|i| {
            geometry
                .pairs(i)
                .iter()
                .filter(|&&j| {
                    let j = j as usize;
                    i < j || geometry.pairs(j).binary_search(&(i as u32)).is_err()
                })
                .count()
        })
        .sum();
    eprintln!(
        "residual {name}: {} particles, {} directed pairs ({:.2} per particle, {} of them \
         with |A_ij| < 1e-12 max), {} faces, {} MLS slots ({:.2} per particle)",
        cloud.len(),
        geometry.pair_count(),
        geometry.pair_count() as f64 / cloud.len() as f64,
        negligible,
        faces,
        geometry.neighbours.total(),
        geometry.neighbours.total() as f64 / cloud.len() as f64,
    );
    let mut group = c.benchmark_group("residual");
    group.sampling_mode(SAMPLING);
    group.throughput(Throughput::Elements(cloud.len() as u64));
    for threads in THREADS {
        let pool = pool(threads);
        group.bench_function(BenchmarkId::new(name, threads_label(threads)), |b| {
            pool.install(|| {
                b.iter(|| {
                    residual(
                        options,
                        &geometry,
                        black_box(cloud),
                        black_box(states),
                        &transport,
                        &mut rates,
                    )
                })
            });
        });
    }
    // The same on one core with the AVX2 path off (`sphmls::simd`).
    let one_core = pool(1);
    group.bench_function(
        BenchmarkId::new(format!("{name}-baseline"), "1-thread"),
        |b| {
            one_core.install(|| {
                sphmls::simd::set_enabled(false);
                b.iter(|| {
                    residual(
                        options,
                        &geometry,
                        black_box(cloud),
                        black_box(states),
                        &transport,
                        &mut rates,
                    )
                });
                sphmls::simd::set_enabled(true);
            });
        },
    );
    // The first phase of the residual on its own: the fit coefficients
    // a_i = B_i U of every particle, as the residual forms them (one
    // fixed-size `[State; M]` per particle, in parallel).
    for threads in THREADS {
        let pool = pool(threads);
        let id = BenchmarkId::new(format!("{name}-coefficients"), threads_label(threads));
        group.bench_function(id, |b| {
            pool.install(|| {
                b.iter(|| {
                    let states = black_box(states);
                    let mut fits = vec![[State::<D>::zero(); M]; states.len()];
                    fits.par_iter_mut().enumerate().for_each(|(i, a)| {
                        *a = geometry
                            .operators
                            .coefficients_fixed(&geometry.neighbours, i, states)
                    });
                    fits
                })
            });
        });
    }
    black_box(&rates);
    group.finish();
}

fn residuals(c: &mut Criterion) {
    let euler = SchemeOptions::default();
    let gas = euler.gas;
    let cloud = lattice_2d(64);
    let states = isentropic_vortex(&gas, &cloud.x);
    evaluate::<2, 6>(c, "2d-64x64", &euler, &cloud, &states);
    let cloud = lattice_3d(16);
    let states = taylor_green(&gas, &cloud.x);
    evaluate::<3, 10>(c, "3d-16x16x16", &euler, &cloud, &states);
    // The Navier-Stokes residual of tgv-3d at Re = 1600 on 32³ (issue #6).
    let navier_stokes = SchemeOptions {
        viscosity: Some(Viscosity::constant(1.0 / 1600.0, 0.71).unwrap()),
        ..euler
    };
    let cloud = lattice_3d(32);
    let states = taylor_green(&gas, &cloud.x);
    evaluate::<3, 10>(c, "3d-ns-32x32x32", &navier_stokes, &cloud, &states);
    // The same two with the cubic basis (issue #22).
    let cubic = |options: &SchemeOptions| SchemeOptions {
        degree: 3,
        ..*options
    };
    evaluate::<3, 20>(
        c,
        "3d-ns-32x32x32-k3",
        &cubic(&navier_stokes),
        &cloud,
        &states,
    );
    let cloud = lattice_2d(64);
    let states = isentropic_vortex(&gas, &cloud.x);
    evaluate::<2, 10>(c, "2d-64x64-k3", &cubic(&euler), &cloud, &states);
}

criterion_group! {
    name = benches;
    config = sphmls_bench::criterion();
    targets = residuals
}
criterion_main!(benches);
