//! `Neighbours::search` (kiddo k-d tree with periodic images) on periodic
//! lattices, sigma = 1.5: 128² in 2D (29 neighbours each), 32³ in 3D (123).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sphmls::{Cloud, Neighbours};
use sphmls_bench::{lattice_2d, lattice_3d, pool, threads_label, SAMPLING, THREADS};
use std::hint::black_box;

fn search<const D: usize>(c: &mut Criterion, name: &str, cloud: &Cloud<D>) {
    let mut group = c.benchmark_group("neighbours");
    group.sampling_mode(SAMPLING);
    group.throughput(Throughput::Elements(cloud.len() as u64));
    for threads in THREADS {
        let pool = pool(threads);
        group.bench_with_input(
            BenchmarkId::new(name, threads_label(threads)),
            cloud,
            |b, cloud| {
                pool.install(|| b.iter(|| Neighbours::search(black_box(cloud)).unwrap()));
            },
        );
    }
    group.finish();
}

fn neighbours(c: &mut Criterion) {
    search(c, "2d-128x128", &lattice_2d(128));
    search(c, "3d-32x32x32", &lattice_3d(32));
}

criterion_group! {
    name = benches;
    config = sphmls_bench::criterion();
    targets = neighbours
}
criterion_main!(benches);
