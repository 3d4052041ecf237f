//! Wall verification before the cylinder (issue #5, DESIGN.md 3): uniform
//! flow along slip walls, plane Couette and body-force-driven Poiseuille flow
//! between no-slip walls, against the analytic start-up series.

use sphmls::ale::Transport;
use sphmls::boundary::{NoSlipGhosts, Segment, Wall, WallKind};
use sphmls::physics::Viscosity;
use sphmls::time::body_force;
use sphmls::{
    AreaForm, Cloud, Domain, IdealGas, Primitive, SchemeOptions, Simulation, SolverError, State,
};
use std::f64::consts::PI;

/// Channel height H, density, and reference speed U (Couette wall speed,
/// Poiseuille centre-line speed).
const HEIGHT: f64 = 1.0;
const RHO: f64 = 1.0;
const SPEED: f64 = 1.0;
/// Mach number `U / c` of the viscous tests, and Reynolds number `U H / nu`.
const MACH: f64 = 0.1;
const REYNOLDS: f64 = 10.0;
/// Columns of the periodic strip: the flow does not depend on x, and the
/// support `2h = 3 dx` must stay below half the period.
const COLUMNS: usize = 8;

fn pressure(gas: &IdealGas) -> f64 {
    RHO * (SPEED / MACH).powi(2) / gas.gamma
}

/// A strip `[0, COLUMNS dx] x [0, H]` periodic in x, `n` particles across
/// (spacing `dx = H / n`), jittered by `jitter dx`.
fn strip(n: usize, jitter: f64) -> Cloud<2> {
    let dx = HEIGHT / n as f64;
    let dom = Domain::new([0.0, 0.0], [COLUMNS as f64 * dx, HEIGHT], [true, false]).unwrap();
    Cloud::jittered(dom, [COLUMNS, n], 1.5, jitter, 11 + n as u64).unwrap()
}

/// The bottom wall `y = 0` and top wall `y = H` of a strip, oriented so that
/// the fluid lies between them.
fn channel_walls(cloud: &Cloud<2>, bottom: WallKind<2>, top: WallKind<2>) -> Vec<Wall<2>> {
    let l = cloud.domain.hi[0];
    vec![
        Wall::new(bottom, Segment::new([0.0, 0.0], [l, 0.0]).unwrap()),
        Wall::new(top, Segment::new([l, HEIGHT], [0.0, HEIGHT]).unwrap()),
    ]
}

fn viscous_options(area: AreaForm) -> SchemeOptions {
    SchemeOptions {
        area,
        viscosity: Some(Viscosity::constant(RHO * SPEED * HEIGHT / REYNOLDS, 0.72).unwrap()),
        ..SchemeOptions::default()
    }
}

/// A state of density RHO, the test pressure and velocity `(u(y), 0)`.
fn states(cloud: &Cloud<2>, gas: &IdealGas, u: impl Fn(f64) -> f64) -> Vec<State<2>> {
    cloud
        .x
        .iter()
        .map(|x| {
            gas.conservative(&Primitive {
                rho: RHO,
                u: [u(x[1]), 0.0],
                p: pressure(gas),
            })
        })
        .collect()
}

/// `max_i |u_i - exact(y_i)|` and the L2 norm over the fluid particles.
fn velocity_errors(sim: &Simulation<2>, exact: impl Fn(f64) -> f64) -> (f64, f64) {
    let errors: Vec<f64> = sim
        .fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .map(|(u, x)| u.mom[0] / u.rho - exact(x[1]))
        .collect();
    let max = errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    (max, sphmls::diagnostics::l2_norm(errors))
}

#[test]
fn uniform_flow_along_slip_walls_stays_uniform() {
    // Jittered cloud, both area forms: a constant state must give a zero
    // residual on any cloud, the ghosts included.
    let gas = IdealGas::default();
    for (area, top) in [
        (AreaForm::Symmetric, "slip"),
        (AreaForm::Strong, "far-field"),
    ] {
        let cloud = strip(16, 0.2);
        let u0 = states(&cloud, &gas, |_| SPEED);
        let top_kind = match top {
            "slip" => WallKind::Slip,
            _ => WallKind::FarField { state: u0[0] },
        };
        let walls = channel_walls(&cloud, WallKind::Slip, top_kind);
        let options = SchemeOptions {
            area,
            ..SchemeOptions::default()
        };
        let mut sim =
            Simulation::with_walls(cloud, u0.clone(), options, Transport::Eulerian, walls).unwrap();
        for _ in 0..50 {
            let dt = sim.stable_dt(0.4);
            sim.step(dt).unwrap();
        }
        let deviation = sim
            .fluid_states()
            .iter()
            .zip(&u0)
            .flat_map(|(u, e)| {
                let scale = [1.0, SPEED, SPEED, e.energy];
                u.to_vec()
                    .into_iter()
                    .zip(e.to_vec())
                    .zip(scale)
                    .map(|((a, b), s)| ((a - b) / s).abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0f64, f64::max);
        println!("uniform flow, {area:?} area, top {top}: max relative deviation {deviation:.2e}");
        assert!(deviation < 1e-12, "{area:?}/{top}: deviation {deviation:e}");
    }
}

/// The no-slip walls at rest (bottom) and moving at `top` (top).
fn no_slip_walls(cloud: &Cloud<2>, top: f64, ghosts: NoSlipGhosts) -> Vec<Wall<2>> {
    channel_walls(
        cloud,
        WallKind::NoSlip {
            velocity: [0.0; 2],
            ghosts,
        },
        WallKind::NoSlip {
            velocity: [top, 0.0],
            ghosts,
        },
    )
}

#[test]
fn steady_couette_profile_is_held_to_round_off() {
    for ghosts in [NoSlipGhosts::Odd, NoSlipGhosts::Taylor] {
        steady_couette_is_held(ghosts);
    }
}

fn steady_couette_is_held(ghosts: NoSlipGhosts) {
    // u = U y / H is linear, and so is its odd continuation into the ghosts
    // of both walls (the Taylor term of a linear profile is zero): the
    // quadratic fits reproduce it exactly. The adiabatic walls let the
    // viscous heating raise the temperature uniformly, which leaves the
    // velocity profile an exact solution.
    let gas = IdealGas::default();
    let cloud = strip(16, 0.0);
    let walls = no_slip_walls(&cloud, SPEED, ghosts);
    let u0 = states(&cloud, &gas, |y| SPEED * y / HEIGHT);
    let options = viscous_options(AreaForm::Symmetric);
    let mut sim = Simulation::with_walls(cloud, u0, options, Transport::Eulerian, walls).unwrap();
    let e0 = sim.totals().energy;
    // Ghosts (particles n_fluid..) are in the cloud but not in the totals,
    // and their rates are discarded.
    let n_fluid = sim.n_fluid();
    assert!(sim.cloud.len() > n_fluid);
    let fluid_volume: f64 = sim.cloud.volume[..n_fluid].iter().sum();
    assert_eq!(sim.totals().volume, fluid_volume);
    assert!((fluid_volume - HEIGHT * sim.cloud.domain.hi[0]).abs() < 1e-12);
    let (rates, _) = sim.rates();
    assert!(rates.conserved[n_fluid..]
        .iter()
        .all(|r| r.to_vec().iter().all(|&c| c == 0.0)));
    for _ in 0..100 {
        let dt = sim.stable_dt(0.4);
        sim.step(dt).unwrap();
    }
    let (max, _) = velocity_errors(&sim, |y| SPEED * y / HEIGHT);
    let vmax = sim
        .fluid_states()
        .iter()
        .fold(0.0f64, |m, u| m.max((u.mom[1] / u.rho).abs()));
    // The walls do work at the rate tau U per unit length: the energy gain.
    let mu = options.viscosity.unwrap().mu0;
    let work = mu * SPEED / HEIGHT * SPEED * sim.cloud.domain.hi[0] * sim.time;
    let gain = sim.totals().energy - e0;
    println!(
        "steady Couette, {ghosts:?} ghosts: max |u - U y/H| = {max:.2e}, max |v| = {vmax:.2e}; energy gain {gain:.6e} \
         against wall work {work:.6e}"
    );
    assert!(max < 1e-12 * SPEED, "max u error {max:e}");
    assert!(vmax < 1e-12 * SPEED, "max |v| {vmax:e}");
    assert!(
        ((gain - work) / work).abs() < 1e-9,
        "energy {gain:e} vs work {work:e}"
    );
}

/// Start-up Couette flow from rest, top wall moving at U:
/// `u = U s + sum_n 2 U (-1)^n / (n pi) sin(n pi s) exp(-n² pi² T)`,
/// `s = y / H`, `T = nu t / H²`.
fn couette(y: f64, t_visc: f64) -> f64 {
    let s = y / HEIGHT;
    let series: f64 = (1..200)
        .map(|n| {
            let n = n as f64;
            2.0 * (-1f64).powi(n as i32) / (n * PI)
                * (n * PI * s).sin()
                * (-n * n * PI * PI * t_visc).exp()
        })
        .sum();
    SPEED * (s + series)
}

/// Start-up Poiseuille flow from rest under the body force G per unit mass,
/// `U = G H² / (8 nu)`: `u = 4 U [s (1 - s) - sum_{n odd} 8 / (n pi)³ sin(n pi s) exp(-n² pi² T)]`.
fn poiseuille(y: f64, t_visc: f64) -> f64 {
    let s = y / HEIGHT;
    let series: f64 = (1..200)
        .step_by(2)
        .map(|n| {
            let n = n as f64;
            8.0 / (n * PI).powi(3) * (n * PI * s).sin() * (-n * n * PI * PI * t_visc).exp()
        })
        .sum();
    4.0 * SPEED * (s * (1.0 - s) - series)
}

/// Viscous time `T = nu t / H²` of the start-up comparisons: well before the
/// steady state (the slowest mode has decayed to exp(-pi² T) = 0.61).
const T_VISC: f64 = 0.05;

/// Runs a start-up flow at `n` particles across to `T_VISC`; returns the L2
/// and max velocity errors over the fluid, relative to U.
fn start_up(n: usize, couette_flow: bool, ghosts: NoSlipGhosts) -> (f64, f64) {
    let gas = IdealGas::default();
    let cloud = strip(n, 0.0);
    let options = viscous_options(AreaForm::Symmetric);
    let nu = options.viscosity.unwrap().mu0 / RHO;
    let top = if couette_flow { SPEED } else { 0.0 };
    let walls = no_slip_walls(&cloud, top, ghosts);
    let u0 = states(&cloud, &gas, |_| 0.0);
    let mut sim = Simulation::with_walls(cloud, u0, options, Transport::Eulerian, walls).unwrap();
    if !couette_flow {
        sim.source = Some(body_force([8.0 * nu * SPEED / HEIGHT.powi(2), 0.0]));
    }
    let t_end = T_VISC * HEIGHT * HEIGHT / nu;
    sim.run_until(t_end, 0.4, |_| {}).unwrap();
    let (max, l2) = if couette_flow {
        velocity_errors(&sim, |y| couette(y, T_VISC))
    } else {
        velocity_errors(&sim, |y| poiseuille(y, T_VISC))
    };
    (l2 / SPEED, max / SPEED)
}

/// Orders of the L2 errors between successive resolutions (each doubling).
fn orders(errors: &[(f64, f64)]) -> Vec<f64> {
    errors
        .windows(2)
        .map(|w| (w[0].0 / w[1].0).log2())
        .collect()
}

/// Checks that the L2 errors at 8, 16, 32 across converge at order 1.8 or better.
fn check_orders(name: &str, couette_flow: bool, ghosts: NoSlipGhosts) {
    let sizes = [8, 16, 32];
    let errors: Vec<(f64, f64)> = sizes
        .iter()
        .map(|&n| start_up(n, couette_flow, ghosts))
        .collect();
    let p = orders(&errors);
    for (n, (l2, max)) in sizes.iter().zip(&errors) {
        println!("{name}, {ghosts:?} ghosts, n = {n}: L2 {l2:.3e}, max {max:.3e}");
    }
    println!("{name}, {ghosts:?} ghosts: orders {p:.2?}");
    for o in &p {
        assert!(*o >= 1.8, "{name}: orders {p:?}, errors {errors:?}");
    }
}

#[test]
fn couette_start_up_converges_at_second_order() {
    for ghosts in [NoSlipGhosts::Odd, NoSlipGhosts::Taylor] {
        check_orders("Couette", true, ghosts);
    }
}

#[test]
fn poiseuille_start_up_converges_at_second_order() {
    for ghosts in [NoSlipGhosts::Odd, NoSlipGhosts::Taylor] {
        check_orders("Poiseuille", false, ghosts);
    }
}

#[test]
fn walls_refuse_moving_particles_and_open_boundaries() {
    let gas = IdealGas::default();
    let cloud = strip(8, 0.0);
    let u0 = states(&cloud, &gas, |_| 0.0);
    let walls = channel_walls(&cloud, WallKind::Slip, WallKind::Slip);
    let e = Simulation::with_walls(
        cloud.clone(),
        u0.clone(),
        SchemeOptions::default(),
        Transport::Lagrangian,
        walls,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("Eulerian"), "{e}");
    // Only the bottom wall: the top of the strip is open.
    let walls = channel_walls(&cloud, WallKind::Slip, WallKind::Slip);
    let e = Simulation::with_walls(
        cloud,
        u0,
        SchemeOptions::default(),
        Transport::Eulerian,
        walls[..1].to_vec(),
    )
    .err()
    .unwrap();
    assert!(
        matches!(e, SolverError::IncompleteSupport { .. }),
        "unexpected error {e}"
    );
}

/// The viscous momentum rate of the Poiseuille parabola `u = 4 U s (1 - s)`,
/// `V mu u'' = -8 mu U V / H²`, at every particle: exact to round-off with the
/// Taylor-corrected ghosts, which continue the parabola into the walls; the
/// odd ghosts continue `-u` instead and get the rate of the rows near the
/// walls wrong (measured: by up to 43 % at 16 across).
#[test]
fn taylor_ghosts_give_the_exact_viscous_rate_of_the_parabola() {
    let gas = IdealGas::default();
    let error = |ghosts| {
        let cloud = strip(16, 0.0);
        let walls = no_slip_walls(&cloud, 0.0, ghosts);
        let u0 = states(&cloud, &gas, |y| {
            4.0 * SPEED * y * (HEIGHT - y) / HEIGHT.powi(2)
        });
        let options = viscous_options(AreaForm::Symmetric);
        let exact = -8.0 * options.viscosity.unwrap().mu0 * SPEED / HEIGHT.powi(2);
        let sim = Simulation::with_walls(cloud, u0, options, Transport::Eulerian, walls).unwrap();
        let (rates, _) = sim.rates();
        (0..sim.n_fluid())
            .map(|i| (rates.conserved[i].mom[0] / sim.cloud.volume[i] - exact).abs() / exact.abs())
            .fold(0.0f64, f64::max)
    };
    let (odd, taylor) = (error(NoSlipGhosts::Odd), error(NoSlipGhosts::Taylor));
    println!("parabola: relative rate error, odd ghosts {odd:.3e}, Taylor ghosts {taylor:.3e}");
    assert!(taylor < 1e-10, "Taylor ghosts: {taylor:e}");
    assert!(odd > 0.1, "odd ghosts: {odd:e}");
}
