//! The flow of tgv-2d (Section 4.3): the vortex on the periodic unit square,
//! its initial state at a Mach number and its exact decay.

use super::plan::{Plan, Variant, RHO0, U0};
use crate::problem::{CloudSpec, Problem};
use sphmls::{Domain, IdealGas, Primitive, Transport};
use std::f64::consts::PI;

/// The run of `variant` at `n²` particles: the lattice of the unit square,
/// Eulerian or Lagrangian with shifting, at t = 0.
pub fn problem(variant: &Variant, n: usize, plan: &Plan) -> anyhow::Result<Problem<2>> {
    let transport = if variant.lagrangian {
        Transport::Shifted {
            coefficient: plan.shift,
        }
    } else {
        Transport::Eulerian
    };
    let mach = plan.mach;
    Ok(
        Problem::new("tgv-2d", Domain::periodic([0.0, 0.0], [1.0, 1.0])?)
            .cloud(CloudSpec::Lattice { n: [n, n] })
            .sigma(plan.scheme(variant).sigma)
            .initial(move |x| initial(x, mach))
            .scheme(variant.options(plan)?)
            .transport(transport),
    )
}

/// Background pressure of Mach number `mach`: U / c0 = mach.
pub fn p0(mach: f64) -> f64 {
    let c0 = U0 / mach;
    RHO0 * c0 * c0 / IdealGas::default().gamma
}

/// The initial state: `u = U sin 2 pi x cos 2 pi y`, `v = -U cos 2 pi x sin 2 pi y`,
/// `p = p0 + rho0 U² (cos 4 pi x + cos 4 pi y) / 4`.
fn initial(x: &[f64; 2], mach: f64) -> Primitive<2> {
    let (kx, ky) = (2.0 * PI * x[0], 2.0 * PI * x[1]);
    Primitive {
        rho: RHO0,
        u: [U0 * kx.sin() * ky.cos(), -U0 * kx.cos() * ky.sin()],
        p: p0(mach) + RHO0 * U0 * U0 * ((2.0 * kx).cos() + (2.0 * ky).cos()) / 4.0,
    }
}

/// Exact decay of the maximum speed and of the kinetic energy at Reynolds number re.
pub fn exact_speed(t: f64, re: f64) -> f64 {
    (-8.0 * PI * PI * t / re).exp()
}
pub fn exact_energy(t: f64, re: f64) -> f64 {
    (-16.0 * PI * PI * t / re).exp()
}
