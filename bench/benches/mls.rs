//! `MlsOperators::build` (moment matrices, Cholesky, `B_i = M_i⁻¹ P_i W_i`)
//! with the quadratic basis and the cubic-spline weight on periodic lattices,
//! sigma = 1.5: 128² in 2D (m = 6), 32³ in 3D (m = 10). The neighbour lists
//! are built once, outside the timed loop.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sphmls::{Basis, Cloud, MlsOperators, Neighbours, Weight};
use sphmls_bench::{lattice_2d, lattice_3d, pool, threads_label, SAMPLING, THREADS};
use std::hint::black_box;

fn build<const D: usize>(c: &mut Criterion, name: &str, cloud: &Cloud<D>) {
    let nb = Neighbours::search(cloud).unwrap();
    let basis = Basis::<D>::new(2).unwrap();
    let mut group = c.benchmark_group("mls");
    group.sampling_mode(SAMPLING);
    group.throughput(Throughput::Elements(cloud.len() as u64));
    for threads in THREADS {
        let pool = pool(threads);
        group.bench_with_input(
            BenchmarkId::new(name, threads_label(threads)),
            &(cloud, &nb),
            |b, (cloud, nb)| {
                pool.install(|| {
                    b.iter(|| {
                        MlsOperators::build(
                            black_box(cloud),
                            black_box(nb),
                            basis.clone(),
                            Weight::CubicSpline,
                        )
                        .unwrap()
                    })
                });
            },
        );
    }
    group.finish();
}

fn mls(c: &mut Criterion) {
    build(c, "2d-128x128", &lattice_2d(128));
    build(c, "3d-32x32x32", &lattice_3d(32));
}

criterion_group! {
    name = benches;
    config = sphmls_bench::criterion();
    targets = mls
}
criterion_main!(benches);
