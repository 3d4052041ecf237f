//! The Gresho vortex (Gresho & Chan 1990; Liska & Wendroff 2003): a steady
//! rotating flow whose centrifugal force the pressure gradient balances.
//! The azimuthal velocity rises linearly to 1 at r = 0.2, falls linearly to
//! 0 at r = 0.4 and vanishes beyond; the background pressure p0 sets the
//! Mach number of the peak speed (`--set mach=M`, default 0.1). It runs on
//! a periodic lattice of [0, 1]² (`--set n=N` per axis) to t_end = 0.5, a
//! third of a turn at the peak, with the low-Mach Rusanov flux (DESIGN.md
//! 2.2a; `--set riemann=rusanov` for the paper's, whose dissipation grows
//! as the Mach number falls: its error is 4.7 times larger here).
//!
//! Checks: the L1 error of the azimuthal velocity against the steady exact
//! profile, over the vortex's disc, and mass conservation to round-off.
//!
//! ```sh
//! cargo run --release --example gresho -- --set n=64 --output-every 0.1
//! ```

use anyhow::{anyhow, Result};
use sphmls::{Domain, Point, Primitive, RiemannSolver, SchemeOptions};
use verify::harness::{Criterion, Gate};
use verify::problem::{check, CloudSpec, Problem, RunOptions};

/// The simulated time of the run.
const T_END: f64 = 0.5;
/// The largest relative L1 error of u_phi at t_end (measured 3.96e-2 with
/// the defaults at n = 40, 0.185 with the paper's Rusanov flux).
const U_PHI_TOLERANCE: f64 = 0.06;

/// The exact azimuthal velocity at radius r.
fn u_phi(r: f64) -> f64 {
    match r {
        r if r < 0.2 => 5.0 * r,
        r if r < 0.4 => 2.0 - 5.0 * r,
        _ => 0.0,
    }
}

/// The exact pressure at radius r over the background p0.
fn pressure(r: f64, p0: f64) -> f64 {
    match r {
        r if r < 0.2 => p0 + 12.5 * r * r,
        r if r < 0.4 => p0 + 12.5 * r * r + 4.0 * (1.0 - 5.0 * r + (5.0 * r).ln()),
        _ => p0 - 2.0 + 4.0 * 2f64.ln(),
    }
}

/// The offset from the centre, its radius and the azimuthal unit vector.
fn polar(x: &Point<2>) -> ([f64; 2], f64, [f64; 2]) {
    let d = [x[0] - 0.5, x[1] - 0.5];
    let r = d[0].hypot(d[1]);
    (d, r, [-d[1] / r.max(1e-300), d[0] / r.max(1e-300)])
}

fn main() -> Result<()> {
    let opts = RunOptions::from_args("gresho");
    let n: usize = opts.param("n", 40)?;
    let mach: f64 = opts.param("mach", 0.1)?;
    let riemann: String = opts.param("riemann", "low-mach".to_string())?;
    let riemann = RiemannSolver::from_name(&riemann)
        .ok_or_else(|| anyhow!("--set riemann={riemann}: expected rusanov or low-mach"))?;
    // rho = 1 and a peak speed of 1: c = 1 / Mach at the background pressure.
    let p0 = 1.0 / (1.4 * mach * mach);
    let solution = Problem::new(
        &format!("gresho-{n}"),
        Domain::periodic([0.0; 2], [1.0; 2])?,
    )
    .cloud(CloudSpec::Lattice { n: [n, n] })
    .scheme(SchemeOptions {
        riemann,
        ..Default::default()
    })
    .initial(move |x| {
        let (_, r, e) = polar(x);
        Primitive {
            rho: 1.0,
            u: [u_phi(r) * e[0], u_phi(r) * e[1]],
            p: pressure(r, p0),
        }
    })
    .until(T_END)
    .run(&opts)?;
    // L1 of u_phi - exact over the disc r < 0.4, relative to the exact one.
    let (mut error, mut norm) = (0.0, 0.0);
    for (x, v, w) in solution.particles() {
        let (_, r, e) = polar(x);
        if r < 0.4 {
            error += v * (w.u[0] * e[0] + w.u[1] * e[1] - u_phi(r)).abs();
            norm += v * u_phi(r);
        }
    }
    println!(
        "n = {n}, Mach {mach}, {} steps, {:.2} s: relative L1 error of u_phi {:.4e}, mass drift {:+.1e}",
        solution.sim.steps,
        solution.wall_seconds,
        error / norm,
        solution.mass_drift()
    );
    check(&[
        Gate::new(
            "relative L1 error of u_phi",
            error / norm,
            Criterion::AtMost(U_PHI_TOLERANCE),
        ),
        Gate::new(
            "mass drift",
            solution.mass_drift().abs(),
            Criterion::AtMost(1e-12),
        ),
    ])
}
