//! A fixed number of residual evaluations, for `perf stat`, `perf record` and
//! valgrind: instruction counts do not depend on the load of a shared machine
//! the way criterion's times do.
//!
//! ```sh
//! cargo build --release --workspace --examples
//! target/release/examples/residual_loop 2d 200          # Euler, 64², 1 thread
//! target/release/examples/residual_loop 3d-ns 5 32 2    # Navier-Stokes, 32³, 2 threads
//! target/release/examples/residual_loop 2d 200 64 1 degree=3   # the cubic basis
//! ```
//!
//! Arguments: case (`2d`: isentropic vortex, Euler; `3d`: Taylor-Green, Euler;
//! `3d-ns`: Taylor-Green, Navier-Stokes at Re = 1600), repeats, lattice size
//! (default 64 in 2D, 16 in 3D), threads (default 1), then any of `baseline`
//! to turn the AVX2 path off (`sphmls::simd`), `degree=K` for the MLS
//! basis of degree K (default 2, the quadratic one), `geometry` to time
//! the geometry's build (neighbours, MLS operators, areas: what a moving
//! particle's stage rebuilds) instead of the residual, and `rebuild` to time
//! its rebuild in place (`Geometry::rebuild`, as the stages of a Lagrangian
//! step after the first do). Both print a fingerprint of every bit of the
//! geometry, which must agree.

use sphmls::physics::Viscosity;
use sphmls::scheme::{residual, Rates};
use sphmls::{Cloud, Geometry, Point, SchemeOptions, State};
use sphmls_bench::{isentropic_vortex, lattice_2d, lattice_3d, pool, taylor_green};

/// What `evaluate` times.
#[derive(Clone, Copy, PartialEq)]
enum Timed {
    Residual,
    /// `Geometry::build`.
    Build,
    /// `Geometry::rebuild`, in place.
    Rebuild,
}

/// A fingerprint of every bit of a geometry: its pairs (partner,
/// separation, normal, magnitude), sums of areas and MLS operators.
fn geometry_fingerprint<const D: usize>(geometry: &Geometry<D>) -> u64 {
    let mut bits = Vec::new();
    for i in 0..geometry.len() {
        for p in geometry.pair_views(i) {
            bits.push(u64::from(p.j));
            bits.extend(p.separation.iter().chain(&p.normal).map(|v| v.to_bits()));
            bits.push(p.magnitude.to_bits());
        }
        bits.extend(geometry.area_sum(i).iter().map(|v| v.to_bits()));
    }
    let operators = &geometry.operators;
    for slot in 0..geometry.neighbours.total() {
        bits.extend(operators.column(slot).iter().map(|v| v.to_bits()));
    }
    bits.iter()
        .fold(0u64, |h, &v| (h ^ v).wrapping_mul(0x100_0000_01b3))
}

/// Times `repeats` builds or rebuilds of the geometry of `cloud`.
fn time_geometry<const D: usize>(
    options: &SchemeOptions,
    cloud: &Cloud<D>,
    repeats: usize,
    timed: Timed,
) {
    let mut geometry = Geometry::build(cloud, options).expect("geometry");
    let start = std::time::Instant::now();
    for _ in 0..repeats {
        if timed == Timed::Rebuild {
            geometry.rebuild(cloud, options).expect("geometry");
        } else {
            geometry = Geometry::build(cloud, options).expect("geometry");
        }
    }
    let per_particle = start.elapsed().as_secs_f64() / (repeats * cloud.len()) as f64;
    let what = if timed == Timed::Rebuild {
        "rebuilds"
    } else {
        "builds"
    };
    println!(
        "{} particles x {repeats} geometry {what}: {:.3} µs per particle ({} pairs, fingerprint {:016x})",
        cloud.len(),
        1e6 * per_particle,
        geometry.pair_count(),
        geometry_fingerprint(&geometry)
    );
}

fn evaluate<const D: usize>(
    options: &SchemeOptions,
    cloud: &Cloud<D>,
    states: &[State<D>],
    repeats: usize,
    timed: Timed,
) {
    if timed != Timed::Residual {
        time_geometry(options, cloud, repeats, timed);
        return;
    }
    let geometry = Geometry::build(cloud, options).expect("geometry");
    let transport: Vec<Point<D>> = vec![[0.0; D]; cloud.len()];
    let mut rates = Rates::zeros(cloud.len());
    let start = std::time::Instant::now();
    for _ in 0..repeats {
        residual(options, &geometry, cloud, states, &transport, &mut rates);
    }
    let per_particle = start.elapsed().as_secs_f64() / (repeats * cloud.len()) as f64;
    // A fingerprint of every bit of the rates, to check that a change to the
    // kernel leaves the results bit for bit the same.
    let fingerprint = rates
        .conserved
        .iter()
        .flat_map(|r| r.to_vec())
        .chain(rates.volume.iter().copied())
        .fold(0u64, |h, v| (h ^ v.to_bits()).wrapping_mul(0x100_0000_01b3));
    println!(
        "{} particles x {repeats} evaluations: {:.3} µs per particle (fingerprint {fingerprint:016x})",
        cloud.len(),
        1e6 * per_particle
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("2d", String::as_str);
    let repeats: usize = args.get(2).and_then(|r| r.parse().ok()).unwrap_or(100);
    let size: Option<usize> = args.get(3).and_then(|n| n.parse().ok());
    let threads: usize = args.get(4).and_then(|t| t.parse().ok()).unwrap_or(1);
    let flags = args.get(5..).unwrap_or_default();
    if flags.iter().any(|a| a == "baseline") {
        sphmls::simd::set_enabled(false);
    }
    let degree = flags
        .iter()
        .find_map(|a| a.strip_prefix("degree="))
        .map_or(2, |k| k.parse().expect("degree=1, 2 or 3"));
    let rebuild = if flags.iter().any(|a| a == "rebuild") {
        Timed::Rebuild
    } else if flags.iter().any(|a| a == "geometry") {
        Timed::Build
    } else {
        Timed::Residual
    };
    eprintln!(
        "vector path (AVX2): {}, basis degree {degree}",
        sphmls::simd::enabled()
    );
    let euler = SchemeOptions {
        degree,
        ..SchemeOptions::default()
    };
    let gas = euler.gas;
    pool(threads).install(|| match case {
        "2d" => {
            let cloud = lattice_2d(size.unwrap_or(64));
            evaluate(
                &euler,
                &cloud,
                &isentropic_vortex(&gas, &cloud.x),
                repeats,
                rebuild,
            );
        }
        "3d" => {
            let cloud = lattice_3d(size.unwrap_or(16));
            evaluate(
                &euler,
                &cloud,
                &taylor_green(&gas, &cloud.x),
                repeats,
                rebuild,
            );
        }
        "3d-ns" => {
            // Re = 1600 on the unit-amplitude, unit-length Taylor-Green vortex.
            let navier_stokes = SchemeOptions {
                viscosity: Some(Viscosity::constant(1.0 / 1600.0, 0.71).expect("viscosity")),
                ..euler
            };
            let cloud = lattice_3d(size.unwrap_or(16));
            evaluate(
                &navier_stokes,
                &cloud,
                &taylor_green(&gas, &cloud.x),
                repeats,
                rebuild,
            );
        }
        other => eprintln!("unknown case {other:?}: use 2d, 3d or 3d-ns"),
    });
}
