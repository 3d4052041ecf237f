//! The set-up of a cylinder run: the free stream, the scheme, the polar
//! (O-type) cloud with its no-slip wall and far field, and the start.

use super::plan::{Plan, PRANDTL, RADIUS, RHO, SPEED};
use super::readings::Reading;
use crate::problem::{CloudSpec, Problem};
use anyhow::Context as _;
use sphmls::boundary::{Circle, Side, WallKind};
use sphmls::forces::{circle_points, WallSampler};
use sphmls::physics::Viscosity;
use sphmls::{Domain, IdealGas, Point, PolarCloud, Primitive, SchemeOptions, Simulation, State};

/// The free stream: rho = 1, u = (U, 0), c = U / Mach.
pub fn free_stream(gas: &IdealGas, mach: f64) -> State<2> {
    gas.conservative(&Primitive {
        rho: RHO,
        u: [SPEED, 0.0],
        p: RHO * (SPEED / mach).powi(2) / gas.gamma,
    })
}

/// The scheme of a run of `reading` at Reynolds number `re`.
pub fn options(re: f64, plan: &Plan, reading: Reading) -> anyhow::Result<SchemeOptions> {
    Ok(SchemeOptions {
        face_gradient: reading.face_gradient(),
        riemann: reading.riemann(),
        viscosity: Some(Viscosity::constant(
            RHO * SPEED * 2.0 * RADIUS / re,
            PRANDTL,
        )?),
        ..plan.scheme(reading).options(reading.area())
    })
}

/// The set-up of one run of `reading`: the simulation, its wall sampler and
/// the cloud. `perturb` adds the transverse bump that starts the shedding.
pub fn set_up(
    re: f64,
    plan: &Plan,
    reading: Reading,
    perturb: bool,
) -> anyhow::Result<(Simulation<2>, WallSampler<2>, PolarCloud)> {
    let gas = IdealGas::default();
    let polar = plan.polar()?;
    let inf = free_stream(&gas, plan.mach);
    let outer = polar.outer_radius();
    let body = Circle::new([0.0, 0.0], RADIUS, Side::Outside)?;
    let no_slip = WallKind::NoSlip {
        velocity: [0.0; 2],
        ghosts: reading.wall_ghosts(),
    };
    // The impulsive start: free stream everywhere, the no-slip ghosts make
    // the wall. The unsteady runs add a transverse bump behind the body
    // (even in y, so it breaks the symmetry of the wake).
    let p_inf = gas.pressure(&inf);
    let start = move |x: &Point<2>| {
        let bump = if perturb {
            0.3 * SPEED * (-((x[0] - 1.5).powi(2) + x[1] * x[1]) / 0.5).exp()
        } else {
            0.0
        };
        Primitive {
            rho: RHO,
            u: [SPEED, bump],
            p: p_inf,
        }
    };
    let sim = Problem::new(
        "cylinder",
        Domain::new([-outer; 2], [outer; 2], [false; 2])?,
    )
    .cloud(CloudSpec::polar(&polar)?)
    .sigma(plan.scheme(reading).sigma)
    .initial(start)
    .scheme(options(re, plan, reading)?)
    .wall(no_slip, body)
    .wall(
        WallKind::FarField { state: inf },
        Circle::new([0.0, 0.0], outer, Side::Inside)?,
    )
    .build()
    .context("cylinder set-up")?;
    let sampler = WallSampler::new(&sim, circle_points(&body, plan.n_theta)?, plan.wall_fit)?;
    Ok((sim, sampler, polar))
}

/// The particles of a set-up for Fig. 14: (x, y, 1) for the fluid, (x, y, 0)
/// for the ghosts.
pub fn cloud_points(sim: &Simulation<2>) -> Vec<(f64, f64, f64)> {
    sim.cloud
        .x
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let role = if i < sim.n_fluid() { 1.0 } else { 0.0 };
            (x[0], x[1], role)
        })
        .collect()
}
