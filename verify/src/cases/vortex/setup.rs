//! The vortex's exact solution (Section 4.2) and the initial state of a run
//! on the lattice or the jittered cloud.

use super::plan::{Config, Plan, ALPHA, JITTER, K, L, SEED};
use crate::problem::{CloudSpec, Problem};
use sphmls::{Domain, IdealGas, Primitive, Simulation, Transport};

/// The exact solution (Section 4.2) at x and t for free-stream velocity `u_inf`,
/// with the vortex centre taken at its nearest periodic image.
pub fn exact(gas: &IdealGas, x: &[f64; 2], t: f64, u_inf: [f64; 2]) -> Primitive<2> {
    let wrap = |s: f64| s - L * (s / L).round();
    let xh = wrap(x[0] - 5.0 - u_inf[0] * t);
    let yh = wrap(x[1] - 5.0 - u_inf[1] * t);
    let r2 = xh * xh + yh * yh;
    let a2 = gas.gamma; // a_inf² = gamma p_inf / rho_inf with rho_inf = p_inf = 1
    let e = (ALPHA * (1.0 - r2) / 2.0).exp();
    let pi = std::f64::consts::PI;
    let temp = 1.0 - K * K * (gas.gamma - 1.0) / (8.0 * ALPHA * pi * pi * a2) * e * e;
    let rho = temp.powf(1.0 / (gas.gamma - 1.0));
    Primitive {
        rho,
        u: [
            u_inf[0] - K / (2.0 * pi) * yh * e,
            u_inf[1] + K / (2.0 * pi) * xh * e,
        ],
        p: rho * temp,
    }
}

/// The simulation of `cfg` at `n` particles per axis, at t = 0: the exact
/// state on the lattice, or on the lattice jittered by ±[`JITTER`] dx.
pub fn initial(cfg: Config, n: usize, plan: &Plan) -> anyhow::Result<Simulation<2>> {
    let n2 = [n, n];
    let cloud = if cfg.jittered {
        CloudSpec::Jittered {
            n: n2,
            amplitude: JITTER,
            seed: SEED + n as u64,
        }
    } else {
        CloudSpec::Lattice { n: n2 }
    };
    let transport = if cfg.lagrangian {
        Transport::Lagrangian
    } else {
        Transport::Eulerian
    };
    let u_inf = cfg.u_inf();
    Problem::new("vortex", Domain::periodic([0.0, 0.0], [L, L])?)
        .cloud(cloud)
        .sigma(plan.scheme.sigma)
        .initial(move |x| exact(&IdealGas::default(), x, 0.0, u_inf))
        .scheme(plan.scheme.options(cfg.area))
        .transport(transport)
        .build()
}
