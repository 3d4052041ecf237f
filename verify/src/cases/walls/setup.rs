//! The channel flows and their analytic start-up series, and the set-up of
//! a channel: the periodic strip, its walls and its parallel initial flow.

use super::plan::{columns, Plan, HEIGHT, RHO, SPEED};
use crate::problem::{CloudSpec, Problem};
use sphmls::boundary::{Segment, WallKind};
use sphmls::{Domain, IdealGas, Primitive, RiemannSolver, Simulation, State};
use std::f64::consts::PI;

/// The start-up flow of a channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Flow {
    /// The top wall set moving at U at t = 0.
    Couette,
    /// Driven by a body force between walls at rest.
    Poiseuille,
}

impl Flow {
    /// The flow's name in labels and file stems.
    pub fn name(self) -> &'static str {
        match self {
            Flow::Couette => "Couette",
            Flow::Poiseuille => "Poiseuille",
        }
    }

    /// The analytic start-up solution from rest, `s = y/H`, `T = nu t / H²`:
    /// Couette `u = U [s + sum_n 2 (-1)^n / (n pi) sin(n pi s) e^(-n² pi² T)]`,
    /// Poiseuille (`G = 8 nu U / H²`)
    /// `u = 4 U [s (1 - s) - sum_{n odd} 8 / (n pi)³ sin(n pi s) e^(-n² pi² T)]`.
    pub fn exact(self, y: f64, t_visc: f64) -> f64 {
        let s = y / HEIGHT;
        let mode = |n: f64| (n * PI * s).sin() * (-n * n * PI * PI * t_visc).exp();
        match self {
            Flow::Couette => {
                let series: f64 = (1..200)
                    .map(|n| 2.0 * (-1f64).powi(n) / (n as f64 * PI) * mode(n as f64))
                    .sum();
                SPEED * (s + series)
            }
            Flow::Poiseuille => {
                let series: f64 = (1..200)
                    .step_by(2)
                    .map(|n| 8.0 / (n as f64 * PI).powi(3) * mode(n as f64))
                    .sum();
                4.0 * SPEED * (s * (1.0 - s) - series)
            }
        }
    }
}

/// The pressure of Mach number `mach` for the speed U.
fn pressure(gas: &IdealGas, mach: f64) -> f64 {
    RHO * (SPEED / mach).powi(2) / gas.gamma
}

/// A channel of `n` particles across, initially `u(y)`, viscous or not:
/// the strip `[0, columns dx] x [0, H]`, periodic in x, between the bottom
/// and top walls that `walls` gives for the initial state at y = 0 (the
/// state of a far field), oriented with the fluid between them.
pub fn channel_sim(
    plan: &Plan,
    n: usize,
    riemann: RiemannSolver,
    viscous: bool,
    walls: impl FnOnce(State<2>) -> [WallKind<2>; 2],
    u: impl Fn(f64) -> f64 + Send + Sync + 'static,
) -> anyhow::Result<Simulation<2>> {
    let gas = IdealGas::default();
    let p = pressure(&gas, plan.mach);
    let state = move |y| Primitive {
        rho: RHO,
        u: [u(y), 0.0],
        p,
    };
    let [bottom, top] = walls(gas.conservative(&state(0.0)));
    let sigma = plan.scheme.sigma;
    let cols = columns(sigma);
    let l = cols as f64 * (HEIGHT / n as f64);
    Problem::new(
        "channel",
        Domain::new([0.0, 0.0], [l, HEIGHT], [true, false])?,
    )
    .cloud(CloudSpec::Lattice { n: [cols, n] })
    .sigma(sigma)
    .initial(move |x| state(x[1]))
    .scheme(plan.options(riemann, viscous)?)
    .wall(bottom, Segment::new([0.0, 0.0], [l, 0.0])?)
    .wall(top, Segment::new([l, HEIGHT], [0.0, HEIGHT])?)
    .build()
}
