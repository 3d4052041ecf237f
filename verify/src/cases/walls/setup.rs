//! The channel flows and their analytic start-up series, and the set-up of
//! a channel: the periodic strip, its walls and its parallel initial flow.

use super::plan::{columns, Plan, HEIGHT, RHO, SPEED};
use sphmls::boundary::{Segment, Wall, WallKind};
use sphmls::{Cloud, Domain, IdealGas, Primitive, RiemannSolver, Simulation, State, Transport};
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

/// The strip `[0, columns dx] x [0, H]`, periodic in x, `n` particles across.
fn strip(n: usize, sigma: f64) -> anyhow::Result<Cloud<2>> {
    let dx = HEIGHT / n as f64;
    let cols = columns(sigma);
    let dom = Domain::new([0.0, 0.0], [cols as f64 * dx, HEIGHT], [true, false])?;
    Ok(Cloud::lattice(dom, [cols, n], sigma)?)
}

/// Walls at y = 0 and y = H, oriented with the fluid between them.
fn channel(
    cloud: &Cloud<2>,
    bottom: WallKind<2>,
    top: WallKind<2>,
) -> anyhow::Result<Vec<Wall<2>>> {
    let l = cloud.domain.hi[0];
    Ok(vec![
        Wall::new(bottom, Segment::new([0.0, 0.0], [l, 0.0])?),
        Wall::new(top, Segment::new([l, HEIGHT], [0.0, HEIGHT])?),
    ])
}

/// The uniform state `rho`, `(u(y), 0)`, `p` of Mach number `mach` on `cloud`.
fn parallel_flow(
    cloud: &Cloud<2>,
    gas: &IdealGas,
    mach: f64,
    u: impl Fn(f64) -> f64,
) -> Vec<State<2>> {
    cloud
        .x
        .iter()
        .map(|x| {
            gas.conservative(&Primitive {
                rho: RHO,
                u: [u(x[1]), 0.0],
                p: pressure(gas, mach),
            })
        })
        .collect()
}

/// A channel of `n` particles across, initially `u(y)`, viscous or not,
/// between the bottom and top walls that `walls` gives for the initial state
/// of the first particle (the state of a far field).
pub fn channel_sim(
    plan: &Plan,
    n: usize,
    riemann: RiemannSolver,
    viscous: bool,
    walls: impl FnOnce(State<2>) -> [WallKind<2>; 2],
    u: impl Fn(f64) -> f64,
) -> anyhow::Result<Simulation<2>> {
    let gas = IdealGas::default();
    let cloud = strip(n, plan.scheme.sigma)?;
    let states = parallel_flow(&cloud, &gas, plan.mach, u);
    let [bottom, top] = walls(states[0]);
    let walls = channel(&cloud, bottom, top)?;
    Ok(Simulation::with_walls(
        cloud,
        states,
        plan.options(riemann, viscous)?,
        Transport::Eulerian,
        walls,
    )?)
}
