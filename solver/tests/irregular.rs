//! Irregular clouds (DESIGN.md 2.2b): the linear stability audit of each
//! area form with and without jump damping, the conservative area's closure,
//! conservation and free-stream preservation, the relaxed random cloud, and the
//! refusal of a bounded axis without walls.

use sphmls::diagnostics::totals;
use sphmls::stability::{discrete_growth_rate, growth_rate, PowerIteration};
use sphmls::{
    AreaForm, Cloud, Domain, Geometry, IdealGas, JumpResidual, Primitive, SchemeOptions,
    Simulation, State, Transport,
};

fn options(area: AreaForm, jump_damping: f64) -> SchemeOptions {
    SchemeOptions {
        area,
        jump_damping,
        ..SchemeOptions::default()
    }
}

fn unit_box() -> Domain<2> {
    Domain::periodic([0.0, 0.0], [1.0, 1.0]).unwrap()
}

fn uniform(u: [f64; 2]) -> State<2> {
    let gas = IdealGas::default();
    gas.conservative(&Primitive {
        rho: 1.0,
        u,
        p: 1.0 / gas.gamma,
    })
}

/// Largest growth rate, per unit time, of the linearised scheme about u = (2, 0)
/// (Mach 2) on a 12² cloud of the unit box jittered by `jitter` dx.
fn moving_growth(area: AreaForm, jump_damping: f64, jitter: f64) -> f64 {
    let cloud = Cloud::jittered(unit_box(), [12, 12], 1.5, jitter, 7).unwrap();
    growth_rate(&options(area, jump_damping), &cloud, uniform([2.0, 0.0]))
        .unwrap()
        .rate
}

/// The paper's reading grows on jittered clouds (and its odd-even mode on the
/// lattice); jump damping 0.5 removes every growing mode for each area form up
/// to +-0.5 dx, and the conservative area alone from +-0.25 dx. Measured
/// (per unit time): symmetric 0.18 / 1.2 / 6.6 / 19 at 0 / 0.1 / 0.25 / 0.5 dx,
/// strong 0.18 / 0.21 / 1.5 / 5.8, conservative 0.18 / 0.14 / 4e-10 / -3e-11;
/// with damping all below 3e-8, the finite-difference Jacobian's noise.
#[test]
fn jump_damping_makes_every_area_form_stable_on_jittered_clouds() {
    for jitter in [0.0, 0.1, 0.25, 0.5] {
        for area in AreaForm::ALL {
            let damped = moving_growth(area, 0.5, jitter);
            assert!(
                damped < 1e-6,
                "{} damped, jitter {jitter}: growth {damped:e}",
                area.name()
            );
        }
    }
    for jitter in [0.0, 0.25, 0.5] {
        let paper = moving_growth(AreaForm::Symmetric, 0.0, jitter);
        assert!(
            paper > 0.1,
            "paper reading, jitter {jitter}: growth {paper:e}"
        );
    }
    for jitter in [0.25, 0.5] {
        let conservative = moving_growth(AreaForm::Conservative, 0.0, jitter);
        assert!(
            conservative < 1e-6,
            "conservative, jitter {jitter}: {conservative:e}"
        );
    }
}

/// At rest the same holds on a jittered cloud.
#[test]
fn damped_strong_area_is_stable_at_rest_on_a_jittered_cloud() {
    let cloud = Cloud::jittered(unit_box(), [12, 12], 1.5, 0.35, 3).unwrap();
    let rest = uniform([0.0, 0.0]);
    let damped = growth_rate(&options(AreaForm::Strong, 0.5), &cloud, rest).unwrap();
    assert!(damped.rate < 1e-6, "growth {:e}", damped.rate);
    let paper = growth_rate(&options(AreaForm::Symmetric, 0.0), &cloud, rest).unwrap();
    assert!(paper.rate > 0.1, "growth {:e}", paper.rate);
}

/// The cubic basis' growing mode (issue 22): on the lattice at rest the
/// paper's reading with k = 3 grows by an odd-even (checkerboard, wavevector
/// (N/2, N/2)) mode of the momentum at a rate proportional to 1/dx: 0.236 at
/// 12², 0.465 at 24², 0.946 at 50². Jump damping 0.1 with the Hermite
/// residual removes it (the 2D Taylor-Green vortex at 50², Mach 0.1, then
/// tracks the exact decay to 0.25 % up to t = 2).
#[test]
fn hermite_jump_damping_removes_the_cubic_odd_even_mode() {
    let power = PowerIteration {
        cfl: 0.4,
        span: 1.0,
        spans: 20,
        seed: 1,
    };
    let lattice = Cloud::lattice(unit_box(), [24, 24], 1.5).unwrap();
    let rest = uniform([0.0, 0.0]);
    let cubic = |jump_damping, jump_residual| SchemeOptions {
        degree: 3,
        jump_damping,
        jump_residual,
        ..SchemeOptions::default()
    };
    let paper =
        discrete_growth_rate(&cubic(0.0, JumpResidual::Midpoint), &lattice, rest, &power).unwrap();
    assert!(
        (0.44..0.49).contains(&paper.rate),
        "paper, k = 3: {}",
        paper.rate
    );
    let checkerboard = paper
        .mode
        .iter()
        .zip(&lattice.x)
        .map(|(m, x)| {
            let parity = ((x[0] * 24.0).floor() + (x[1] * 24.0).floor()) as i64 % 2;
            m.mom[0] * if parity == 0 { 1.0 } else { -1.0 }
        })
        .sum::<f64>()
        .abs()
        / lattice.len() as f64;
    assert!(checkerboard > 0.1, "checkerboard share {checkerboard}");
    let fixed =
        discrete_growth_rate(&cubic(0.1, JumpResidual::Hermite), &lattice, rest, &power).unwrap();
    assert!(fixed.rate < 1e-3, "hermite damping 0.1: {}", fixed.rate);
}

/// The cubic basis: jump damping with the midpoint's gradients feeds a mode
/// of about 8.5 dx along a lattice diagonal (0.138 per unit time here, more with
/// more damping); with the particles' gradients (trapezoid) every area form is
/// stable up to +-0.5 dx (below 6e-8, the Jacobian's noise), and the strong
/// area with the Hermite residual too.
#[test]
fn particle_gradient_jump_residuals_make_the_cubic_basis_stable() {
    let cubic = |area, residual| SchemeOptions {
        degree: 3,
        jump_residual: residual,
        ..options(area, 0.5)
    };
    let moving = uniform([2.0, 0.0]);
    let lattice = Cloud::lattice(unit_box(), [12, 12], 1.5).unwrap();
    let midpoint = growth_rate(
        &cubic(AreaForm::Strong, JumpResidual::Midpoint),
        &lattice,
        moving,
    );
    let midpoint = midpoint.unwrap().rate;
    assert!(midpoint > 0.1, "midpoint residual, k = 3: {midpoint:e}");
    for jitter in [0.0, 0.25, 0.5] {
        let cloud = Cloud::jittered(unit_box(), [12, 12], 1.5, jitter, 7).unwrap();
        for area in AreaForm::ALL {
            let rate = growth_rate(&cubic(area, JumpResidual::Trapezoid), &cloud, moving);
            let rate = rate.unwrap().rate;
            assert!(rate < 1e-6, "{}, jitter {jitter}: {rate:e}", area.name());
        }
        let hermite = growth_rate(
            &cubic(AreaForm::Strong, JumpResidual::Hermite),
            &cloud,
            moving,
        );
        let hermite = hermite.unwrap().rate;
        assert!(
            hermite < 1e-6,
            "strong, Hermite, jitter {jitter}: {hermite:e}"
        );
    }
}

/// Power iteration on the time steps converges to the dense eigen-solve's
/// rate where a mode grows (the paper's reading at +-0.35 dx: 11.2), and
/// finds no growth at rest for the damped strong area with either degree.
#[test]
fn power_iteration_agrees_with_the_dense_audit() {
    let power = PowerIteration {
        cfl: 0.4,
        span: 0.5,
        spans: 10,
        seed: 1,
    };
    let cloud = Cloud::jittered(unit_box(), [12, 12], 1.5, 0.35, 7).unwrap();
    let paper = options(AreaForm::Symmetric, 0.0);
    let moving = uniform([2.0, 0.0]);
    let dense = growth_rate(&paper, &cloud, moving).unwrap().rate;
    let power_rate = discrete_growth_rate(&paper, &cloud, moving, &power)
        .unwrap()
        .rate;
    assert!(
        (power_rate / dense - 1.0).abs() < 0.01,
        "power {power_rate}, dense {dense}"
    );
    for degree in [2, 3] {
        let damped = SchemeOptions {
            degree,
            jump_residual: JumpResidual::Trapezoid,
            ..options(AreaForm::Strong, 0.5)
        };
        let rest = discrete_growth_rate(&damped, &cloud, uniform([0.0, 0.0]), &power).unwrap();
        assert!(rest.rate < 1e-3, "k = {degree} at rest: {:e}", rest.rate);
        assert_eq!(rest.mode.len(), cloud.len());
    }
}

/// In 3D (8³, u = (2, 0, 0)): the paper's reading grows at +-0.35 dx (about
/// 7 per unit time), the strong area with trapezoid jump damping does not at
/// +-0.5 dx.
#[test]
fn damped_strong_area_is_stable_on_a_jittered_3d_cloud() {
    let power = PowerIteration {
        cfl: 0.4,
        span: 0.5,
        spans: 8,
        seed: 1,
    };
    let domain = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
    let gas = IdealGas::default();
    let moving = gas.conservative(&Primitive {
        rho: 1.0,
        u: [2.0, 0.0, 0.0],
        p: 1.0 / gas.gamma,
    });
    let rate = |jitter, options: SchemeOptions| {
        let cloud = Cloud::jittered(domain.clone(), [8; 3], 1.5, jitter, 7).unwrap();
        discrete_growth_rate(&options, &cloud, moving, &power)
            .unwrap()
            .rate
    };
    let paper = rate(0.35, SchemeOptions::default());
    assert!(paper > 1.0, "paper reading: {paper:e}");
    let damped = SchemeOptions {
        area: AreaForm::Strong,
        jump_damping: 0.5,
        jump_residual: JumpResidual::Trapezoid,
        ..SchemeOptions::default()
    };
    let damped = rate(0.5, damped);
    assert!(damped < 1e-3, "strong + trapezoid damping: {damped:e}");
}

/// The conservative area is antisymmetric and closed to round-off on a
/// jittered cloud, where the paper's sums reach a sizeable part of an area.
#[test]
fn conservative_area_is_antisymmetric_and_closed() {
    let cloud = Cloud::jittered(unit_box(), [20, 20], 1.5, 0.35, 5).unwrap();
    let geometry = Geometry::build(&cloud, &options(AreaForm::Conservative, 0.0)).unwrap();
    let paper = Geometry::build(&cloud, &options(AreaForm::Symmetric, 0.0)).unwrap();
    let largest = (0..cloud.len())
        .flat_map(|i| geometry.areas(i).into_iter().map(|a| a[0].hypot(a[1])))
        .fold(0.0, f64::max);
    let mut worst_closure: f64 = 0.0;
    let mut paper_closure: f64 = 0.0;
    for i in 0..cloud.len() {
        let (pairs, areas) = (geometry.pairs(i), geometry.areas(i));
        let sum = areas
            .iter()
            .fold([0.0; 2], |s, a| [s[0] + a[0], s[1] + a[1]]);
        worst_closure = worst_closure.max(sum[0].hypot(sum[1]));
        let p = paper.area_sum(i);
        paper_closure = paper_closure.max(p[0].hypot(p[1]));
        for (&j, a) in pairs.iter().zip(areas) {
            let back = geometry
                .pairs(j as usize)
                .iter()
                .position(|&k| k as usize == i);
            let a_ji = geometry.areas(j as usize)[back.expect("pairs are mutual")];
            assert!(
                a_ji[0] == -a[0] && a_ji[1] == -a[1],
                "A_ji != -A_ij at ({i}, {j})"
            );
        }
        assert_eq!(geometry.area_sum(i), [0.0, 0.0]);
    }
    assert!(
        worst_closure < 1e-12 * largest,
        "closure {worst_closure:e} of {largest:e}"
    );
    assert!(
        paper_closure > 0.1 * largest,
        "paper's closure {paper_closure:e}"
    );
}

/// Totals conserved to round-off, Eulerian and Lagrangian, on a jittered cloud
/// with the conservative area; a uniform flow stays uniform.
#[test]
fn conservative_area_conserves_totals_and_free_stream() {
    let gas = IdealGas::default();
    for transport in [Transport::Eulerian, Transport::Lagrangian] {
        let cloud = Cloud::jittered(unit_box(), [16, 16], 1.5, 0.35, 9).unwrap();
        let states: Vec<State<2>> = cloud
            .x
            .iter()
            .map(|x| {
                let s = (2.0 * std::f64::consts::PI * x[0]).sin();
                gas.conservative(&Primitive {
                    rho: 1.0 + 0.1 * s,
                    u: [0.3 + 0.1 * s, 0.2],
                    p: 1.0,
                })
            })
            .collect();
        let mut sim = Simulation::new(
            cloud,
            states,
            options(AreaForm::Conservative, 0.5),
            transport.clone(),
        )
        .unwrap();
        let start = totals(&sim.cloud, &sim.states);
        for _ in 0..50 {
            let dt = sim.stable_dt(0.4);
            sim.step(dt).unwrap();
        }
        let end = totals(&sim.cloud, &sim.states);
        let drift = [
            (end.mass - start.mass) / start.mass,
            (end.momentum[0] - start.momentum[0]) / start.mass,
            (end.momentum[1] - start.momentum[1]) / start.mass,
            (end.energy - start.energy) / start.energy,
        ];
        for d in drift {
            assert!(d.abs() < 1e-13, "{} drift {d:e}", transport.name());
        }
    }
    let cloud = Cloud::jittered(unit_box(), [16, 16], 1.5, 0.5, 2).unwrap();
    let free = uniform([0.7, -0.4]);
    let n = cloud.len();
    let mut sim = Simulation::new(
        cloud,
        vec![free; n],
        options(AreaForm::Conservative, 0.0),
        Transport::Lagrangian,
    )
    .unwrap();
    for _ in 0..20 {
        let dt = sim.stable_dt(0.4);
        sim.step(dt).unwrap();
    }
    for u in &sim.states {
        assert!((u.rho - free.rho).abs() < 1e-12 && (u.energy - free.energy).abs() < 1e-12);
    }
}

/// The relaxed random cloud keeps particles apart, has no lattice order, and
/// the same draw gives the same cloud.
#[test]
fn relaxed_random_cloud_is_seeded_and_spread() {
    let a = Cloud::relaxed_random(unit_box(), [24, 24], 1.5, 40, 11).unwrap();
    let b = Cloud::relaxed_random(unit_box(), [24, 24], 1.5, 40, 11).unwrap();
    assert_eq!(a, b);
    let closest = a.closest_pair().unwrap();
    assert!(closest > 0.5, "closest pair {closest} dx");
    let raw = Cloud::relaxed_random(unit_box(), [24, 24], 1.5, 0, 11).unwrap();
    assert!(raw.closest_pair().unwrap() < 0.2);
    let lattice = Cloud::lattice(unit_box(), [24, 24], 1.5).unwrap();
    let off_lattice =
        a.x.iter()
            .filter(|x| {
                lattice
                    .x
                    .iter()
                    .all(|y| (x[0] - y[0]).hypot(x[1] - y[1]) > 0.1 / 24.0)
            })
            .count();
    assert!(off_lattice > a.len() / 2, "{off_lattice} off the lattice");
}

/// A bounded axis without walls is refused, naming the axis; the conservative
/// area refuses a bounded domain.
#[test]
fn bounded_axis_without_walls_is_refused() {
    let open = Domain::new([0.0, 0.0], [1.0, 1.0], [true, false]).unwrap();
    let cloud = Cloud::lattice(open.clone(), [16, 16], 1.5).unwrap();
    let n = cloud.len();
    let err = Simulation::new(
        cloud.clone(),
        vec![uniform([0.0, 0.0]); n],
        SchemeOptions::default(),
        Transport::Eulerian,
    )
    .err()
    .expect("refused");
    assert!(err.to_string().contains("axis 1"), "{err}");
    let err = Geometry::build(&cloud, &options(AreaForm::Conservative, 0.0)).expect_err("refused");
    assert!(err.to_string().contains("periodic"), "{err}");
}
