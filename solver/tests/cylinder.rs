//! Curved walls, the polar cloud and body forces for the cylinder of
//! Sections 4.4-4.5 (issue #5, DESIGN.md 3).

use sphmls::ale::Transport;
use sphmls::boundary::{Circle, NoSlipGhosts, Side, Wall, WallKind};
use sphmls::forces::{circle_points, WallFit, WallSampler};
use sphmls::physics::Viscosity;
use sphmls::{IdealGas, PolarCloud, Primitive, SchemeOptions, Simulation, State};
use std::f64::consts::PI;

const R: f64 = 0.5;

/// A polar cloud of `n` around out to radius 6, a body `body` and a far field.
fn cylinder(n: usize, body: WallKind<2>, options: SchemeOptions) -> Simulation<2> {
    let gas = options.gas;
    let cloud = PolarCloud::new(n, R, 6.0, 1.0).unwrap().build(1.5).unwrap();
    let rest = gas.conservative(&Primitive {
        rho: 1.0,
        u: [0.0; 2],
        p: 1.0 / gas.gamma,
    });
    let walls = vec![
        Wall::new(body, Circle::new([0.0, 0.0], R, Side::Outside).unwrap()),
        Wall::new(
            WallKind::FarField { state: rest },
            Circle::new([0.0, 0.0], 6.0, Side::Inside).unwrap(),
        ),
    ];
    let states = vec![rest; cloud.len()];
    Simulation::with_walls(cloud, states, options, Transport::Eulerian, walls).unwrap()
}

fn no_slip() -> WallKind<2> {
    no_slip_with(NoSlipGhosts::Odd)
}

fn no_slip_with(ghosts: NoSlipGhosts) -> WallKind<2> {
    WallKind::NoSlip {
        velocity: [0.0; 2],
        ghosts,
    }
}

/// Sets every particle, ghosts included, to the primitive field `f(x)`.
fn impose(sim: &mut Simulation<2>, f: impl Fn(&[f64; 2]) -> Primitive<2>) {
    let gas = sim.options.gas;
    sim.states = sim
        .cloud
        .x
        .iter()
        .map(|x| gas.conservative(&f(x)))
        .collect();
}

#[test]
fn ghosts_continue_the_polar_cloud_into_the_body() {
    let sim = cylinder(48, no_slip(), SchemeOptions::default());
    let b = sim.boundary().unwrap();
    let nf = b.n_fluid();
    let body: Vec<usize> = (0..b.ghosts().len())
        .filter(|&k| b.ghosts()[k].wall == 0)
        .collect();
    assert!(!body.is_empty());
    for &k in &body {
        let g = b.ghosts()[k];
        let (xg, xm) = (sim.cloud.x[nf + k], sim.cloud.x[g.partner]);
        let (rg, rm) = (xg[0].hypot(xg[1]), xm[0].hypot(xm[1]));
        // Radial reflection: same angle, r_g = 2R - r_m, volume by the area element.
        assert!((rg + rm - 2.0 * R).abs() < 1e-14, "ghost {k}: {rg} + {rm}");
        assert!(
            (xg[0] * xm[1] - xg[1] * xm[0]).abs() < 1e-14 && xg[0] * xm[0] + xg[1] * xm[1] > 0.0
        );
        let ratio = sim.cloud.volume[nf + k] / sim.cloud.volume[g.partner];
        assert!((ratio - rg / rm).abs() < 1e-14);
        assert!(rg > (1.0 - sphmls::boundary::MAX_CURVED_DEPTH) * R);
        for (n, x) in g.normal.iter().zip(&xm) {
            assert!((n + x / rm).abs() < 1e-14, "normal into the body");
        }
    }
    // The outer ghosts lie outside the far-field circle.
    for (k, g) in b.ghosts().iter().enumerate().filter(|(_, g)| g.wall == 1) {
        let x = sim.cloud.x[nf + k];
        assert!(x[0].hypot(x[1]) > 6.0, "outer ghost of {}", g.partner);
    }
    // A particle inside the body is refused, naming it.
    let mut cloud = PolarCloud::new(48, R, 6.0, 1.0)
        .unwrap()
        .build(1.5)
        .unwrap();
    cloud.x[5] = [0.3, 0.0];
    let gas = IdealGas::default();
    let states = vec![
        gas.conservative(&Primitive {
            rho: 1.0,
            u: [0.0; 2],
            p: 1.0
        });
        cloud.len()
    ];
    let walls = vec![Wall::new(
        no_slip(),
        Circle::new([0.0, 0.0], R, Side::Outside).unwrap(),
    )];
    let e = Simulation::with_walls(
        cloud,
        states,
        SchemeOptions::default(),
        Transport::Eulerian,
        walls,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("particle 5"), "{e}");
}

/// The fields `u = c (r - R) t + g e_r`-like: no-slip ghosts continue
/// `c (r - R) t_hat` (odd in r - R), slip ghosts `c (r - R) e_r + g t_hat`,
/// both exactly, at every ghost of the body.
#[test]
fn curved_wall_ghosts_continue_odd_and_even_fields_exactly() {
    let (c, g) = (0.3, 0.2);
    let field = |x: &[f64; 2], slip: bool| -> [f64; 2] {
        let r = x[0].hypot(x[1]);
        let (er, t) = ([x[0] / r, x[1] / r], [-x[1] / r, x[0] / r]);
        if slip {
            std::array::from_fn(|d| c * (r - R) * er[d] + g * t[d])
        } else {
            std::array::from_fn(|d| c * (r - R) * t[d])
        }
    };
    for (slip, kind) in [(false, no_slip()), (true, WallKind::Slip)] {
        let mut sim = cylinder(48, kind, SchemeOptions::default());
        let b = sim.boundary().unwrap().clone();
        let gas = sim.options.gas;
        let nf = b.n_fluid();
        let fluid: Vec<State<2>> = sim.cloud.x[..nf]
            .iter()
            .map(|x| {
                gas.conservative(&Primitive {
                    rho: 1.0 + 0.1 * x[0],
                    u: field(x, slip),
                    p: 1.0,
                })
            })
            .collect();
        sim.states = b.with_ghost_states(&fluid);
        let mut worst: f64 = 0.0;
        for (k, gh) in b.ghosts().iter().enumerate().filter(|(_, gh)| gh.wall == 0) {
            let w = gas.primitive(&sim.states[nf + k]);
            let exact = field(&sim.cloud.x[nf + k], slip);
            let partner = gas.primitive(&sim.states[gh.partner]);
            assert!((w.rho - partner.rho).abs() < 1e-15 && (w.p - partner.p).abs() < 1e-13);
            for (u, e) in w.u.iter().zip(&exact) {
                worst = worst.max((u - e).abs());
            }
        }
        assert!(
            worst < 1e-14,
            "slip = {slip}: ghost velocity off by {worst}"
        );
    }
}

/// `p = p0 + a x` at rest: the pressure force is `-a pi R²` along x, exactly
/// (the quadratic fits reproduce p, and the midpoint rule integrates cos²);
/// a uniform pressure gives no force; no viscous force at rest. Both fits.
#[test]
fn force_of_a_linear_pressure_field_is_exact() {
    for fit in [WallFit::Ghosts, WallFit::OneSided] {
        linear_pressure_force_is_exact(fit);
    }
}

fn linear_pressure_force_is_exact(fit: WallFit) {
    let mut sim = cylinder(48, no_slip(), SchemeOptions::default());
    let points = circle_points(&Circle::new([0.0, 0.0], R, Side::Outside).unwrap(), 96).unwrap();
    let sampler = WallSampler::new(&sim, points, fit).unwrap();
    let (p0, a) = (2.0, 0.3);
    impose(&mut sim, |x| Primitive {
        rho: 1.0,
        u: [0.0; 2],
        p: p0 + a * x[0],
    });
    let f = sampler.sample(&sim);
    assert!(
        (f.pressure[0] + a * PI * R * R).abs() < 1e-12,
        "{fit:?}: {:?}",
        f.pressure
    );
    assert!(f.pressure[1].abs() < 1e-12 && f.viscous == [0.0; 2]);
    for s in &f.samples {
        assert!((s.p - p0 - a * s.point.x[0]).abs() < 1e-12);
    }
    impose(&mut sim, |_| Primitive {
        rho: 1.0,
        u: [0.0; 2],
        p: p0,
    });
    let f = sampler.sample(&sim);
    assert!(f.total().iter().all(|c| c.abs() < 1e-13), "{:?}", f.total());
}

/// `u = (c (x² + y² - R²), 0)`, at rest on the wall as no-slip asks:
/// `tau_xx = 8/3 mu c x`, `tau_xy = 2 mu c y` (eq. 5 with the bulk term
/// `-2/3 mu div u`), so the viscous force is `(8/3 + 2) mu c pi R²` along x,
/// reproduced exactly by both quadratic fits; no pressure force.
#[test]
fn viscous_force_of_a_quadratic_shear_is_exact() {
    for fit in [WallFit::Ghosts, WallFit::OneSided] {
        quadratic_shear_force_is_exact(fit);
    }
}

fn quadratic_shear_force_is_exact(fit: WallFit) {
    let mu = 0.01;
    let options = SchemeOptions {
        viscosity: Some(Viscosity::constant(mu, 0.72).unwrap()),
        ..SchemeOptions::default()
    };
    let mut sim = cylinder(48, no_slip(), options);
    let points = circle_points(&Circle::new([0.0, 0.0], R, Side::Outside).unwrap(), 60).unwrap();
    let sampler = WallSampler::new(&sim, points, fit).unwrap();
    let c = 0.4;
    impose(&mut sim, |x| Primitive {
        rho: 1.0,
        u: [c * (x[0] * x[0] + x[1] * x[1] - R * R), 0.0],
        p: 1.0,
    });
    let f = sampler.sample(&sim);
    let exact = (8.0 / 3.0 + 2.0) * mu * c * PI * R * R;
    assert!(
        (f.viscous[0] - exact).abs() < 1e-12 * exact.max(1.0),
        "{fit:?}: {:?} vs {exact}",
        f.viscous
    );
    assert!(f.viscous[1].abs() < 1e-13 && f.pressure.iter().all(|c| c.abs() < 1e-12));
}

/// The largest relative error of the wall shear stress of
/// `u_theta = c (r - R) + e (r - R)²` at `n` points around, from the fluid
/// state (the ghosts continued from it by the no-slip wall's `ghosts`):
/// `tau_r_theta = mu c` at the wall.
fn wall_shear_error(n: usize, c: f64, e: f64, fit: WallFit, ghosts: NoSlipGhosts) -> f64 {
    let mu = 0.01;
    let options = SchemeOptions {
        viscosity: Some(Viscosity::constant(mu, 0.72).unwrap()),
        ..SchemeOptions::default()
    };
    let mut sim = cylinder(n, no_slip_with(ghosts), options);
    let b = sim.boundary().unwrap().clone();
    let gas = sim.options.gas;
    let fluid: Vec<State<2>> = sim.cloud.x[..b.n_fluid()]
        .iter()
        .map(|x| {
            let r = x[0].hypot(x[1]);
            let u_theta = c * (r - R) + e * (r - R) * (r - R);
            gas.conservative(&Primitive {
                rho: 1.0,
                u: [-u_theta * x[1] / r, u_theta * x[0] / r],
                p: 1.0,
            })
        })
        .collect();
    sim.states = b.with_ghost_states(&fluid);
    let circle = Circle::new([0.0, 0.0], R, Side::Outside).unwrap();
    let sampler = WallSampler::new(&sim, circle_points(&circle, n).unwrap(), fit).unwrap();
    let f = sampler.sample(&sim);
    f.samples
        .iter()
        .map(|s| {
            let t = [-s.point.normal[1], s.point.normal[0]];
            ((s.shear[0] - mu * c * t[0]).hypot(s.shear[1] - mu * c * t[1])) / (mu * c)
        })
        .fold(0.0, f64::max)
}

/// A linear profile on the curved wall: not a polynomial in x, so both fits
/// are second order; the error falls by about four when the cloud is refined
/// twice (measured: ghosts 2.1e-2 -> 5.3e-3, one-sided 2.9e-2 -> 7.1e-3).
#[test]
fn wall_shear_stress_on_a_curved_wall_converges() {
    for fit in [WallFit::Ghosts, WallFit::OneSided] {
        let coarse = wall_shear_error(48, 0.5, 0.0, fit, NoSlipGhosts::Odd);
        let fine = wall_shear_error(96, 0.5, 0.0, fit, NoSlipGhosts::Odd);
        println!("{fit:?}: wall shear stress error {coarse:.3e} at 48 around, {fine:.3e} at 96");
        assert!(coarse < 0.05, "{fit:?}: {coarse}");
        assert!(fine < coarse / 3.0, "{fit:?}: {coarse} -> {fine}");
    }
}

/// A profile that curves away from the wall, `b n²` beside `a n` as wherever
/// the pressure varies along a no-slip wall (`2 mu b = dp/ds`). The fit
/// through the odd ghosts sees `a n + b n |n|` and gets the shear wrong by
/// O(b h): first order (measured orders 1.04, 1.02 over 48-96-192 around, 29 %
/// error at 48). The one-sided fit, which holds the wall point at the wall's
/// velocity, stays second order (orders 2.25, 2.24; 1.7 % at 48). So does
/// the fit through the Taylor-corrected ghosts, which continue `b n²` as such.
#[test]
fn wall_shear_stress_of_a_curved_profile_converges_at_second_order() {
    let errors_with = |fit, ghosts| -> Vec<f64> {
        [48, 96, 192]
            .iter()
            .map(|&n| wall_shear_error(n, 0.5, 2.0, fit, ghosts))
            .collect()
    };
    let errors = |fit| errors_with(fit, NoSlipGhosts::Odd);
    let orders = |e: &[f64]| -> Vec<f64> { e.windows(2).map(|w| (w[0] / w[1]).log2()).collect() };
    let (ghosts, one_sided) = (errors(WallFit::Ghosts), errors(WallFit::OneSided));
    let (p_ghosts, p_one_sided) = (orders(&ghosts), orders(&one_sided));
    println!(
        "curved profile: ghosts {ghosts:.3?} (orders {p_ghosts:.2?}), one-sided {one_sided:.3?} \
         (orders {p_one_sided:.2?})"
    );
    assert!(one_sided[0] < 0.05, "{one_sided:?}");
    assert!(
        p_one_sided.iter().all(|&p| p >= 1.8),
        "one-sided orders {p_one_sided:?}"
    );
    assert!(
        p_ghosts.iter().all(|&p| (0.8..1.3).contains(&p)),
        "ghost orders {p_ghosts:?}"
    );
    let taylor = errors_with(WallFit::Ghosts, NoSlipGhosts::Taylor);
    let p_taylor = orders(&taylor);
    println!("curved profile: Taylor ghosts {taylor:.3?} (orders {p_taylor:.2?})");
    assert!(taylor[0] < 0.05, "{taylor:?}");
    assert!(
        p_taylor.iter().all(|&p| p >= 1.8),
        "Taylor ghost orders {p_taylor:?}"
    );
}

/// Gas at rest around a no-slip cylinder inside a far field of the same
/// state stays at rest to round-off (every ghost holds the same state).
#[test]
fn gas_at_rest_stays_at_rest_around_the_cylinder() {
    let options = SchemeOptions {
        viscosity: Some(Viscosity::constant(0.01, 0.72).unwrap()),
        ..SchemeOptions::default()
    };
    let mut sim = cylinder(48, no_slip(), options);
    let start = sim.fluid_states().to_vec();
    for _ in 0..10 {
        let dt = sim.stable_dt(0.4);
        sim.step(dt).unwrap();
    }
    // Local time stepping: each particle at its own step, the clock by the smallest.
    let dts = sim.stable_dts(0.4);
    assert!(
        dts.iter().any(|&d| d > 10.0 * sim.stable_dt(0.4)),
        "the cloud is graded"
    );
    for _ in 0..10 {
        let (t0, dt) = (sim.time, sim.stable_dt(0.4));
        assert_eq!(sim.step_local(0.4).unwrap(), dt);
        assert!((sim.time - t0 - dt).abs() < 1e-15);
    }
    assert!(sim.step_local(-1.0).is_err());
    let worst = sim
        .fluid_states()
        .iter()
        .zip(&start)
        .flat_map(|(a, b)| {
            a.to_vec()
                .into_iter()
                .zip(b.to_vec())
                .map(|(x, y)| (x - y).abs())
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-13, "{worst}");
}
