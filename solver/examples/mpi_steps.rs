//! Wall time of a distributed run (feature `mpi`): the 3D Taylor-Green
//! vortex of the paper's set-up (n³ periodic lattice, sigma = 1.5, Mach
//! 0.1, Re 1600 on the unit velocity and length, constant viscosity), a
//! fixed number of SSP-RK3 steps on the ranks of `mpiexec -n N`. Rank 0
//! prints the set-up time (decomposition, halo, geometry), the time per step
//! and the total mass as a check that the runs agree.
//!
//! `mpiexec -n 2 target/release/examples/mpi_steps 32 5` (n = 32, 5 steps)

use sphmls::parallel::{MpiRanks, RankSimulation, Ranks};
use sphmls::physics::Viscosity;
use sphmls::{Cloud, Domain, IdealGas, Primitive, SchemeOptions, State};
use std::f64::consts::PI;
use std::time::Instant;

/// The paper's sigma for the 3D Taylor-Green vortex.
const SIGMA: f64 = 1.5;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().map_err(|e| format!("argument {a:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let (n, steps) = match args[..] {
        [] => (32, 5),
        [n] => (n, 5),
        [n, steps] => (n, steps),
        _ => return Err("usage: mpi_steps [n] [steps]".into()),
    };
    let universe = mpi::initialize().ok_or("MPI is initialised once")?;
    let ranks = MpiRanks::new(universe.world());
    let (cloud, states, options) = taylor_green(n)?;
    let start = Instant::now();
    let mut sim = RankSimulation::new(&cloud, &states, options, &ranks)?;
    let setup = start.elapsed().as_secs_f64();
    let dt = sim.stable_dt(0.5, &ranks);
    let start = Instant::now();
    for _ in 0..steps {
        sim.step(dt, &ranks)?;
    }
    let per_step = start.elapsed().as_secs_f64() / steps as f64;
    let mass = sim.totals(&ranks).mass;
    let copies = ranks.sum(&[sim.halo().copies() as f64])[0];
    if ranks.rank() == 0 {
        println!(
            "{n}³, {} ranks, {} threads each: set-up {setup:.2} s, {per_step:.3} s per step, \
             {copies} halo copies in all, mass {mass:.15e}",
            ranks.size(),
            rayon::current_num_threads()
        );
    }
    Ok(())
}

/// The compressible Taylor-Green vortex on an n³ lattice of `[0, 2 pi]³`.
fn taylor_green(n: usize) -> sphmls::Result<(Cloud<3>, Vec<State<3>>, SchemeOptions)> {
    let gas = IdealGas::default();
    let domain = Domain::periodic([0.0; 3], [2.0 * PI; 3])?;
    let cloud = Cloud::lattice(domain, [n; 3], SIGMA)?;
    let p0 = 1.0 / (gas.gamma * 0.1 * 0.1);
    let (s, c) = (f64::sin, f64::cos);
    let states = cloud
        .x
        .iter()
        .map(|x| {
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
        viscosity: Some(Viscosity::constant(1.0 / 1600.0, 0.71)?),
        ..SchemeOptions::default()
    };
    Ok((cloud, states, options))
}
