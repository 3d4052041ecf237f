//! The halo of a distributed run from the decomposition alone (no MPI, no
//! time step): the paper's 3D Taylor-Green set-up, an n³ periodic lattice
//! with sigma = 1.5, cut by `Decomposition` into 2 to 64 ranks; for each,
//! the halo copies per rank (`Halo`) and the bytes a step exchanges (the
//! state and volume of every copy, D + 3 = 6 values of 8 bytes, before each
//! of the 3 Runge-Kutta stages). Prints a Markdown table for bench/README.md.
//!
//! `cargo run --release -p sphmls --example halo_fraction -- 32 64 128`
//! (128³ holds 2.1 M neighbour lists: about 7 GB).

use sphmls::neighbours::Neighbours;
use sphmls::parallel::{Decomposition, Halo};
use sphmls::{Cloud, Domain};
use std::f64::consts::PI;

/// The paper's sigma for the 3D Taylor-Green vortex.
const SIGMA: f64 = 1.5;

/// Bytes of one copy's refresh per step: 6 f64 values, 3 stages.
const BYTES_PER_COPY_STEP: usize = 6 * 8 * 3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().map_err(|e| format!("size {a:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let sizes = if sizes.is_empty() { vec![32] } else { sizes };
    println!("| n³ | ranks | owned per rank | copies per rank (mean, max) | copies / owned | MB exchanged per step (all ranks) |");
    println!("|---|---|---|---|---|---|");
    for n in sizes {
        let domain = Domain::periodic([0.0; 3], [2.0 * PI; 3])?;
        let cloud = Cloud::lattice(domain, [n; 3], SIGMA)?;
        let neighbours = Neighbours::search_cells(&cloud)?;
        for ranks in [2, 4, 8, 16, 32, 64] {
            row(n, &cloud, &neighbours, ranks)?;
        }
    }
    Ok(())
}

/// One table row: the halo of every rank of `ranks`.
fn row(n: usize, cloud: &Cloud<3>, neighbours: &Neighbours<3>, ranks: usize) -> sphmls::Result<()> {
    let decomposition = Decomposition::new(cloud, neighbours, ranks)?;
    let copies: Vec<usize> = (0..ranks)
        .map(|r| {
            let owned: Vec<bool> = (0..cloud.len())
                .map(|i| decomposition.owner(i) == r)
                .collect();
            Halo::new(neighbours, &owned).copies()
        })
        .collect();
    let total: usize = copies.iter().sum();
    let owned = cloud.len() as f64 / ranks as f64;
    let mean = total as f64 / ranks as f64;
    println!(
        "| {n}³ | {ranks} | {owned:.0} | {mean:.0}, {} | {:.2} | {:.1} |",
        copies.iter().max().unwrap_or(&0),
        mean / owned,
        (total * BYTES_PER_COPY_STEP) as f64 / 1e6
    );
    Ok(())
}
