//! `Geometry::rebuild`, the geometry of a moved cloud refilled in the
//! buffers of the previous one (Lagrangian and ALE stages), gives every bit
//! of `Geometry::build` on the same cloud: neighbour lists, MLS operators,
//! pairs with their areas, and faces; on clouds of uniform and of unequal
//! smoothing lengths, for every area form, onto more and fewer particles,
//! and with 1 or 2 threads.

use sphmls::{AreaForm, Cloud, Domain, Geometry, SchemeOptions};

fn options(area: AreaForm, degree: usize) -> SchemeOptions {
    SchemeOptions {
        area,
        degree,
        ..SchemeOptions::default()
    }
}

/// Every bit of two geometries agrees.
fn assert_identical<const D: usize>(a: &Geometry<D>, b: &Geometry<D>) {
    assert_eq!(a.len(), b.len());
    assert_eq!(a.neighbours, b.neighbours);
    assert_eq!(a.operators.terms(), b.operators.terms());
    for slot in 0..a.neighbours.total() {
        let bits = |g: &Geometry<D>| -> Vec<u64> {
            g.operators
                .column(slot)
                .iter()
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(a), bits(b), "operator column of slot {slot}");
    }
    assert_eq!(a.pair_count(), b.pair_count());
    assert_eq!(a.face_count(), b.face_count());
    for i in 0..a.len() {
        let views = |g: &Geometry<D>| -> Vec<(u32, Vec<u64>)> {
            g.pair_views(i)
                .map(|p| {
                    let bits = p.separation.iter().chain(&p.normal);
                    let mut bits: Vec<u64> = bits.map(|v| v.to_bits()).collect();
                    bits.push(p.magnitude.to_bits());
                    (p.j, bits)
                })
                .collect()
        };
        assert_eq!(views(a), views(b), "pairs of particle {i}");
        let sum = |g: &Geometry<D>| g.area_sum(i).map(f64::to_bits);
        assert_eq!(sum(a), sum(b), "sum of the areas of particle {i}");
    }
}

/// A geometry built on `from` and rebuilt on `to` is the one built on `to`.
fn check<const D: usize>(from: &Cloud<D>, to: &Cloud<D>, options: &SchemeOptions) {
    let mut geometry = Geometry::build(from, options).unwrap();
    geometry.rebuild(to, options).unwrap();
    assert_identical(&geometry, &Geometry::build(to, options).unwrap());
}

fn periodic_2d(n: usize, seed: u64) -> Cloud<2> {
    let domain = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    Cloud::jittered(domain, [n, n], 1.5, 0.3, seed).unwrap()
}

/// Unequal volumes, so unequal h: supports that hold a particle whose own
/// support does not hold them back.
fn unequal_2d(seed: u64) -> Cloud<2> {
    let domain = Domain::new([0.0; 2], [1.0; 2], [true, false]).unwrap();
    let mut cloud = Cloud::jittered(domain, [14, 14], 1.6, 0.4, seed).unwrap();
    for (i, v) in cloud.volume.iter_mut().enumerate() {
        *v *= 1.0 + 0.5 * ((i * 7919) % 11) as f64 / 11.0;
    }
    cloud.update_smoothing_lengths();
    cloud
}

#[test]
fn rebuild_gives_the_bits_of_build_on_a_moved_cloud() {
    for area in [
        AreaForm::Symmetric,
        AreaForm::Strong,
        AreaForm::Conservative,
    ] {
        check(&periodic_2d(16, 1), &periodic_2d(16, 2), &options(area, 2));
    }
    for area in [AreaForm::Symmetric, AreaForm::Strong] {
        check(&unequal_2d(3), &unequal_2d(4), &options(area, 2));
        check(&periodic_2d(16, 5), &unequal_2d(6), &options(area, 2));
    }
    let domain = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
    let cube = |seed| Cloud::jittered(domain.clone(), [7, 7, 7], 1.5, 0.3, seed).unwrap();
    check(&cube(7), &cube(8), &options(AreaForm::Symmetric, 2));
}

#[test]
fn rebuild_onto_more_or_fewer_particles_or_another_basis() {
    let symmetric = options(AreaForm::Symmetric, 2);
    check(&periodic_2d(12, 1), &periodic_2d(18, 2), &symmetric);
    check(&periodic_2d(18, 3), &periodic_2d(12, 4), &symmetric);
    let mut geometry = Geometry::build(&periodic_2d(16, 5), &symmetric).unwrap();
    let cubic = options(AreaForm::Symmetric, 3);
    let cloud = periodic_2d(16, 6);
    geometry.rebuild(&cloud, &cubic).unwrap();
    assert_identical(&geometry, &Geometry::build(&cloud, &cubic).unwrap());
}

#[test]
fn rebuild_is_the_same_with_one_or_two_threads() {
    let cloud = unequal_2d(9);
    let symmetric = options(AreaForm::Symmetric, 2);
    let rebuilt = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut geometry = Geometry::build(&periodic_2d(14, 10), &symmetric).unwrap();
            geometry.rebuild(&cloud, &symmetric).unwrap();
            geometry
        })
    };
    assert_identical(&rebuilt(1), &rebuilt(2));
}
