//! A fixed number of residual evaluations on one thread, for `perf stat` and
//! `perf record`: instruction counts do not depend on the load of a shared
//! machine the way criterion's times do.
//!
//! ```sh
//! cargo build --release -p sphmls-bench --example residual_loop
//! perf stat -e instructions,cycles target/release/examples/residual_loop 2d 200
//! ```

use sphmls::scheme::{residual, Rates};
use sphmls::{Cloud, Geometry, Point, SchemeOptions, State};
use sphmls_bench::{isentropic_vortex, lattice_2d, lattice_3d, pool, taylor_green};

fn evaluate<const D: usize>(cloud: &Cloud<D>, states: &[State<D>], repeats: usize) {
    let options = SchemeOptions::default();
    let geometry = Geometry::build(cloud, &options).expect("geometry");
    let transport: Vec<Point<D>> = vec![[0.0; D]; cloud.len()];
    let mut rates = Rates::zeros(cloud.len());
    let start = std::time::Instant::now();
    for _ in 0..repeats {
        residual(&options, &geometry, cloud, states, &transport, &mut rates);
    }
    let per_particle = start.elapsed().as_secs_f64() / (repeats * cloud.len()) as f64;
    let check: f64 = rates.conserved.iter().map(|r| r.energy.abs()).sum();
    println!(
        "{} particles x {repeats} evaluations: {:.3} µs per particle (checksum {check:.6e})",
        cloud.len(),
        1e6 * per_particle
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dim = args.get(1).map_or("2d", String::as_str);
    let repeats: usize = args.get(2).and_then(|r| r.parse().ok()).unwrap_or(100);
    let gas = SchemeOptions::default().gas;
    pool(1).install(|| match dim {
        "2d" => {
            let cloud = lattice_2d(64);
            evaluate(&cloud, &isentropic_vortex(&gas, &cloud.x), repeats);
        }
        "3d" => {
            let cloud = lattice_3d(16);
            evaluate(&cloud, &taylor_green(&gas, &cloud.x), repeats);
        }
        other => eprintln!("unknown dimension {other:?}: use 2d or 3d"),
    });
}
