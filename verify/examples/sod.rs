//! A 1D double shock tube: Sod's problem (Toro, test 1) twice in the
//! periodic domain [0, 2], the high-pressure gas (rho = 1, p = 1) in
//! [0.5, 1.5] and the low-pressure gas (rho = 0.125, p = 0.1) around it, so
//! that two mirrored tubes need no boundary. Up to t = 0.2 the waves of the
//! two diaphragms do not meet, and each half is Sod's exact solution.
//!
//! The run compares the density with the exact Riemann solution at two
//! resolutions (`--set n=N` particles and 2N) and gates the L1 error, its
//! decrease and the observed order (about 1 at a shock and a contact for
//! a converging scheme; the gate asks for > 0.5), and mass conservation.
//!
//! ```sh
//! cargo run --release --example sod -- --set n=400 --output-every 0.05
//! ```

use anyhow::Result;
use sphmls::{Domain, Primitive, SchemeOptions};
use verify::harness::{Criterion, Gate};
use verify::problem::riemann::ExactRiemann;
use verify::problem::{check, CloudSpec, Problem, RunOptions};

/// The end time: the waves have not yet met across the periodic boundary.
const T_END: f64 = 0.2;
/// The high- and low-pressure states of Sod's problem.
const HIGH: Primitive<1> = Primitive {
    rho: 1.0,
    u: [0.0],
    p: 1.0,
};
const LOW: Primitive<1> = Primitive {
    rho: 0.125,
    u: [0.0],
    p: 0.1,
};
/// The largest L1(rho) error over [0, 2] at 2N particles (measured 7.7e-3
/// at 2N = 800 with the linear basis, 1.4e-2 at 400).
const L1_TOLERANCE: f64 = 1.2e-2;

fn main() -> Result<()> {
    let opts = RunOptions::from_args("sod");
    let n: usize = opts.param("n", 400)?;
    let degree: usize = opts.param("degree", 1)?;
    let sod = ExactRiemann::new(1.4, HIGH, LOW)?;
    // The tube at x = 1.5 is Sod's; the one at x = 0.5 its mirror image.
    let exact = |x: f64| match x >= 1.0 {
        true => sod.sample((x - 1.5) / T_END).rho,
        false => sod.sample((0.5 - x) / T_END).rho,
    };
    let mut rows = Vec::new();
    for particles in [n, 2 * n] {
        let solution = Problem::new(&format!("sod-{particles}"), Domain::periodic([0.0], [2.0])?)
            .cloud(CloudSpec::Lattice { n: [particles] })
            .scheme(SchemeOptions {
                degree,
                ..Default::default()
            })
            .initial(|x| {
                if (0.5..1.5).contains(&x[0]) {
                    HIGH
                } else {
                    LOW
                }
            })
            .until(T_END)
            .run(&opts)?;
        let l1: f64 = solution
            .particles()
            .map(|(x, v, w)| v * (w.rho - exact(x[0])).abs())
            .sum();
        println!(
            "N = {particles:5}: L1(rho) = {l1:.4e}, mass drift {:+.1e}, {} steps, {:.2} s",
            solution.mass_drift(),
            solution.sim.steps,
            solution.wall_seconds
        );
        rows.push((l1, solution.mass_drift().abs()));
    }
    let order = (rows[0].0 / rows[1].0).log2();
    println!("observed order of L1(rho): {order:.3}");
    check(&[
        Gate::new(
            "L1(rho) ratio, 2N over N",
            rows[1].0 / rows[0].0,
            Criterion::AtMost(0.9),
        ),
        Gate::new("observed order of L1(rho)", order, Criterion::AtLeast(0.5)),
        Gate::new("L1(rho) at 2N", rows[1].0, Criterion::AtMost(L1_TOLERANCE)),
        Gate::new(
            "largest mass drift",
            rows[0].1.max(rows[1].1),
            Criterion::AtMost(1e-12),
        ),
    ])
}
