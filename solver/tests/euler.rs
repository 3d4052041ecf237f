//! Tests of the inviscid scheme: free-stream preservation, area antisymmetry,
//! thread determinism, linear stability on jittered clouds and convergence on
//! smooth 1D waves.

use sphmls::ale::Transport;
use sphmls::{
    AreaForm, Cloud, Domain, Geometry, IdealGas, Primitive, SchemeOptions, Simulation, State,
};
use std::sync::Arc;

fn options(area: AreaForm) -> SchemeOptions {
    SchemeOptions {
        area,
        ..SchemeOptions::default()
    }
}

#[test]
fn uniform_state_stays_uniform_under_any_transport_velocity() {
    let gas = IdealGas::default();
    let base = gas.conservative(&Primitive {
        rho: 1.3,
        u: [0.4, -0.25],
        p: 0.9,
    });
    for area in [AreaForm::Symmetric, AreaForm::Strong] {
        let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
        let cloud = Cloud::jittered(dom, [16, 16], 1.5, 0.25, 3).unwrap();
        let w = Transport::Prescribed(Arc::new(|x: &[f64; 2], t: f64| {
            let k = 2.0 * std::f64::consts::PI;
            [
                0.3 * (k * x[1]).sin() * (1.0 + t),
                0.2 * (k * x[0]).cos() + 0.1 * (k * (x[0] + x[1])).sin(),
            ]
        }));
        let mut sim = Simulation::new(cloud, vec![base; 256], options(area), w).unwrap();
        for _ in 0..20 {
            let dt = sim.stable_dt(0.4);
            sim.step(dt).unwrap();
        }
        let worst = sim
            .states
            .iter()
            .flat_map(|u| {
                u.to_vec()
                    .into_iter()
                    .zip(base.to_vec())
                    .map(|(a, b)| (a - b).abs())
            })
            .fold(0.0f64, f64::max);
        assert!(worst < 1e-12, "{area:?}: deviation {worst:e}");
        // The particles did move.
        assert!(sim
            .cloud
            .volume
            .iter()
            .any(|v| (v - 1.0 / 256.0).abs() > 1e-6));
    }
}

#[test]
fn symmetric_area_is_antisymmetric() {
    let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let mut cloud = Cloud::jittered(dom, [14, 14], 1.5, 0.4, 9).unwrap();
    // Unequal smoothing lengths, so some pairs are one-sided.
    for (i, h) in cloud.h.iter_mut().enumerate() {
        *h *= 1.0 + 0.2 * ((i * 7919) % 13) as f64 / 13.0;
    }
    let g = Geometry::build(&cloud, &options(AreaForm::Symmetric)).unwrap();
    let mut one_sided = 0;
    for i in 0..cloud.len() {
        for (&j, a) in g.pairs(i).iter().zip(g.areas(i)) {
            let j = j as usize;
            let k = g
                .pairs(j)
                .iter()
                .position(|&p| p as usize == i)
                .expect("pair lists are symmetric");
            let back = g.areas(j)[k];
            assert!((a[0] + back[0]).abs() < 1e-15 && (a[1] + back[1]).abs() < 1e-15);
            if g.neighbours.find(i, j).is_none() {
                one_sided += 1;
            }
        }
    }
    assert!(one_sided > 0, "the test should exercise one-sided pairs");
}

fn vortex_like_state(cloud: &Cloud<2>, gas: &IdealGas) -> Vec<State<2>> {
    cloud
        .x
        .iter()
        .map(|x| {
            let (dx, dy) = (x[0] - 0.5, x[1] - 0.5);
            let e = (-(dx * dx + dy * dy) * 20.0).exp();
            gas.conservative(&Primitive {
                rho: 1.0 + 0.1 * e,
                u: [-dy * e, dx * e],
                p: 1.0 - 0.05 * e,
            })
        })
        .collect()
}

#[test]
fn same_result_with_one_and_two_threads() {
    for degree in [2, 3] {
        same_result_with_one_and_two_threads_at(degree);
    }
}

/// Five steps of a vortex-like state on a jittered cloud, Eulerian and
/// Lagrangian, with the MLS basis of `degree`: bit for bit the same with
/// one thread and with two.
fn same_result_with_one_and_two_threads_at(degree: usize) {
    let run = |threads: usize, transport: Transport<2>| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let gas = IdealGas::default();
            let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
            let cloud = Cloud::jittered(dom, [20, 20], 1.5, 0.2, 4).unwrap();
            let states = vortex_like_state(&cloud, &gas);
            let options = SchemeOptions {
                degree,
                ..SchemeOptions::default()
            };
            let mut sim = Simulation::new(cloud, states, options, transport).unwrap();
            for _ in 0..5 {
                let dt = sim.stable_dt(0.4);
                sim.step(dt).unwrap();
            }
            (sim.states, sim.cloud.x)
        })
    };
    for transport in [Transport::Eulerian, Transport::Lagrangian] {
        let one = run(1, transport.clone());
        let two = run(2, transport);
        assert!(
            one == two,
            "results differ between 1 and 2 threads (degree {degree})"
        );
    }
}

/// Largest real part of the eigenvalues of the linearised 1D Euler operator
/// about a uniform moving state, times dx, on a jittered periodic cloud.
fn max_growth_rate(area: AreaForm, jitter: f64, seed: u64) -> f64 {
    let gas = IdealGas::default();
    let n = 40;
    let dom = Domain::periodic([0.0], [1.0]).unwrap();
    let cloud = Cloud::jittered(dom, [n], 1.5, jitter, seed).unwrap();
    let base = gas.conservative(&Primitive {
        rho: 1.0,
        u: [0.5],
        p: 1.0,
    });
    let rate = sphmls::stability::growth_rate(&options(area), &cloud, base).unwrap();
    rate.rate / n as f64
}

/// DESIGN.md 2.2b: the symmetric area grows on jittered clouds, the strong one
/// does not. Measured here for the 1D Euler system (u = 0.5, c = 1.18): the
/// strong form is stable up to +-0.35 dx on every draw tried, while at
/// +-0.4..0.5 dx some draws grow with either form (gaps of up to 2 dx leave a
/// sigma = 1.5 support nearly empty on one side); that range is not asserted.
#[test]
fn strong_area_is_linearly_stable_on_jittered_clouds() {
    for seed in [17, 1, 2, 3] {
        for jitter in [0.05, 0.1, 0.25, 0.35] {
            let strong = max_growth_rate(AreaForm::Strong, jitter, seed);
            let symmetric = max_growth_rate(AreaForm::Symmetric, jitter, seed);
            println!("seed {seed}, jitter {jitter}: max Re(lambda) dx: strong {strong:.2e}, symmetric {symmetric:.2e}");
            // Finite-difference Jacobian: 1e-8 is far below any real growth.
            assert!(
                strong < 1e-8,
                "strong form grows at jitter {jitter}, seed {seed}: {strong:e}"
            );
            if jitter >= 0.1 {
                assert!(
                    symmetric > 1e-5,
                    "symmetric form expected to grow at jitter {jitter}: {symmetric:e}"
                );
            }
        }
    }
    // On a lattice both forms coincide and are stable.
    assert!(max_growth_rate(AreaForm::Symmetric, 0.0, 17) < 1e-8);
}

/// L2 density error of a smooth wave on a periodic 1D cloud of n particles.
fn wave_error(n: usize, acoustic: bool) -> f64 {
    let gas = IdealGas::default();
    let dom = Domain::periodic([0.0], [1.0]).unwrap();
    let cloud = Cloud::lattice(dom, [n], 1.5).unwrap();
    let k = 2.0 * std::f64::consts::PI;
    let c0 = 1.4f64.sqrt();
    let eps = 1e-5;
    let exact = |x: f64, t: f64| -> Primitive<1> {
        if acoustic {
            let s = (k * (x - c0 * t)).sin();
            Primitive {
                rho: 1.0 + eps * s,
                u: [eps * c0 * s],
                p: 1.0 + eps * c0 * c0 * s,
            }
        } else {
            Primitive {
                rho: 1.0 + 0.2 * (k * (x - t)).sin(),
                u: [1.0],
                p: 1.0,
            }
        }
    };
    let states = cloud
        .x
        .iter()
        .map(|x| gas.conservative(&exact(x[0], 0.0)))
        .collect();
    let mut sim =
        Simulation::new(cloud, states, SchemeOptions::default(), Transport::Eulerian).unwrap();
    let t_end = if acoustic { 1.0 / c0 } else { 1.0 };
    sim.run_until(t_end, 0.4, |_| {}).unwrap();
    let scale = if acoustic { eps } else { 0.2 };
    let errs = sim
        .cloud
        .x
        .iter()
        .zip(&sim.states)
        .map(|(x, u)| (u.rho - exact(x[0], t_end).rho) / scale);
    sphmls::diagnostics::l2_norm(errs)
}

#[test]
fn smooth_waves_converge_at_second_order_or_better() {
    for acoustic in [false, true] {
        let e: Vec<f64> = [32, 64, 128]
            .iter()
            .map(|&n| wave_error(n, acoustic))
            .collect();
        let order = (e[1] / e[2]).log2();
        println!("acoustic = {acoustic}: errors {e:?}, order {order:.2}");
        assert!(
            order > 1.8,
            "acoustic = {acoustic}: order {order:.2}, errors {e:?}"
        );
    }
}
