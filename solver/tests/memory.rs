//! Bytes per particle of the geometry and the residual's buffers on a 16³
//! periodic lattice at sigma = 1.5 (123 neighbour slots a particle, 92
//! pairs, 46 faces; measured 17 012 bytes at k = 2, 26 852 at k = 3): a regression in storage shows up here before it shows
//! up as a run that no longer fits (bench/README.md, "Memory per particle").

use sphmls::scheme::{residual, Rates};
use sphmls::{Cloud, Domain, Geometry, IdealGas, Primitive, SchemeOptions};

fn lattice(n: usize) -> Cloud<3> {
    let l = 2.0 * std::f64::consts::PI;
    let domain = Domain::periodic([0.0; 3], [l; 3]).unwrap();
    Cloud::lattice(domain, [n; 3], 1.5).unwrap()
}

/// Geometry and residual buffers per particle at basis degree `degree`.
fn per_particle(degree: usize) -> (f64, f64, sphmls::scheme::GeometryMemory) {
    let cloud = lattice(16);
    let options = SchemeOptions {
        degree,
        ..SchemeOptions::default()
    };
    let geometry = Geometry::build(&cloud, &options).unwrap();
    let gas = IdealGas::default();
    let states: Vec<_> = cloud
        .x
        .iter()
        .map(|x| {
            gas.conservative(&Primitive {
                rho: 1.0,
                u: [x[1].sin(), -x[0].sin(), 0.0],
                p: 10.0,
            })
        })
        .collect();
    let mut rates = Rates::zeros(cloud.len());
    let transport = vec![[0.0; 3]; cloud.len()];
    residual(&options, &geometry, &cloud, &states, &transport, &mut rates);
    let n = cloud.len() as f64;
    (
        geometry.heap_bytes() as f64 / n,
        rates.heap_bytes() as f64 / n,
        geometry.memory(),
    )
}

/// The bytes of each structure, per particle, as bench/README.md states them
/// for k = 2 (m = 10 basis terms): neighbours `8 + 123 (4 + 24)`, operators
/// `8 + 123 * 8 m`, pair slots `8 + 24 + 92 * 4`, faces `46 * 72`; the
/// residual keeps one flux (40 bytes) per face and m coefficients of U
/// (40 bytes each) per particle.
#[test]
fn geometry_and_residual_bytes_per_particle_stay_within_their_bounds() {
    for (degree, m, bound) in [(2usize, 10.0, 17_500.0), (3, 20.0, 27_500.0)] {
        let (geometry, rates, parts) = per_particle(degree);
        let n = 16.0f64.powi(3);
        eprintln!(
            "k = {degree}: geometry {geometry:.0} B/particle (neighbours {:.0}, operators {:.0}, \
             pairs {:.0}, faces {:.0}), residual buffers {rates:.0}",
            parts.neighbours as f64 / n,
            parts.operators as f64 / n,
            parts.pairs as f64 / n,
            parts.faces as f64 / n,
        );
        let slots = 123.0;
        assert!(
            (parts.operators as f64 / n - (8.0 + slots * 8.0 * m)).abs() < 1.0,
            "operators {}",
            parts.operators as f64 / n
        );
        assert!(
            parts.pairs as f64 / n <= 8.0 + 24.0 + 93.0 * 4.0,
            "pair slots {}",
            parts.pairs as f64 / n
        );
        assert!(
            parts.faces as f64 / n <= 47.0 * 72.0,
            "faces {}",
            parts.faces as f64 / n
        );
        assert!(
            geometry <= bound,
            "k = {degree}: geometry {geometry:.0} B/particle"
        );
        // Face fluxes, one per (antisymmetric) face, and the fits of U.
        let residual_bound = 47.0 * 40.0 + 40.0 * m + 48.0;
        assert!(
            rates <= residual_bound,
            "k = {degree}: residual buffers {rates:.0} B/particle, bound {residual_bound:.0}"
        );
    }
}
