//! Tests of the viscous terms: a manufactured solution of the full
//! compressible Navier-Stokes residual, and the decay of a shear wave.

use sphmls::ale::Transport;
use sphmls::physics::{viscous_normal_flux, ThermalState, Viscosity};
use sphmls::time::Source;
use sphmls::{
    AreaForm, Cloud, Domain, FaceGradient, IdealGas, Primitive, SchemeOptions, Simulation, State,
};
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Sub};
use std::sync::Arc;

/// A forward-mode dual number `v + d ε`, enough to differentiate the
/// manufactured fields exactly.
#[derive(Clone, Copy, Debug)]
struct Dual {
    v: f64,
    d: f64,
}

impl Dual {
    fn c(v: f64) -> Self {
        Dual { v, d: 0.0 }
    }
    fn sin(self) -> Self {
        Dual {
            v: self.v.sin(),
            d: self.d * self.v.cos(),
        }
    }
    fn cos(self) -> Self {
        Dual {
            v: self.v.cos(),
            d: -self.d * self.v.sin(),
        }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}
impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}
impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}
impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual {
            v: self.v / o.v,
            d: (self.d * o.v - self.v * o.d) / (o.v * o.v),
        }
    }
}

/// Manufactured primitive fields (rho, u, v, p) on the periodic unit square.
fn fields(x: Dual, y: Dual) -> [Dual; 4] {
    let k = Dual::c(2.0 * PI);
    let (sx, cx, sy, cy) = ((k * x).sin(), (k * x).cos(), (k * y).sin(), (k * y).cos());
    [
        Dual::c(1.0) + Dual::c(0.2) * sx * sy,
        Dual::c(0.4) + Dual::c(0.2) * cx * sy,
        Dual::c(-0.3) + Dual::c(0.15) * sx * cy,
        Dual::c(1.0) + Dual::c(0.1) * cx * cy,
    ]
}

const GAS_CONSTANT: f64 = 1.0;

fn primitive_at(x: &[f64; 2]) -> Primitive<2> {
    let f = fields(Dual::c(x[0]), Dual::c(x[1]));
    Primitive {
        rho: f[0].v,
        u: [f[1].v, f[2].v],
        p: f[3].v,
    }
}

/// Velocity, temperature and their exact gradients at x.
fn thermal_at(x: &[f64; 2]) -> (ThermalState<2>, [ThermalState<2>; 2]) {
    let eval = |dx: f64, dy: f64| {
        let f = fields(Dual { v: x[0], d: dx }, Dual { v: x[1], d: dy });
        let t = f[3] / (f[0] * Dual::c(GAS_CONSTANT));
        (
            ThermalState {
                u: [f[1].v, f[2].v],
                t: t.v,
            },
            ThermalState {
                u: [f[1].d, f[2].d],
                t: t.d,
            },
        )
    };
    let (value, gx) = eval(1.0, 0.0);
    let (_, gy) = eval(0.0, 1.0);
    (value, [gx, gy])
}

/// The total flux `F_Euler(U) - F_E(U, grad)` through the normal n at x.
fn total_flux(gas: &IdealGas, visc: &Viscosity, x: &[f64; 2], n: &[f64; 2]) -> State<2> {
    let prim = primitive_at(x);
    let u = gas.conservative(&prim);
    let mut f = sphmls::physics::normal_flux(&u, &prim, n, 0.0);
    let (value, grad) = thermal_at(x);
    let mut fe = viscous_normal_flux(visc, gas, &value, &grad, n);
    fe = fe.scaled(-1.0);
    sphmls::Linear::axpy(&mut f, 1.0, &fe);
    f
}

/// The steady source `S = div(F_Euler - F_E)`, the flux divergence taken by
/// sixth-order central differences of the exact flux (error ~1e-12).
fn manufactured_source(gas: IdealGas, visc: Viscosity) -> Source<2> {
    Arc::new(move |x: &[f64; 2], _t, _u| {
        let h = 1e-3;
        let c = [(1.0, 3.0 / 4.0), (2.0, -3.0 / 20.0), (3.0, 1.0 / 60.0)];
        let mut s = <State<2> as sphmls::Linear>::zero();
        for (axis, n) in [(0, [1.0, 0.0]), (1, [0.0, 1.0])] {
            for (k, w) in c {
                let mut xp = *x;
                let mut xm = *x;
                xp[axis] += k * h;
                xm[axis] -= k * h;
                sphmls::Linear::axpy(&mut s, w / h, &total_flux(&gas, &visc, &xp, &n));
                sphmls::Linear::axpy(&mut s, -w / h, &total_flux(&gas, &visc, &xm, &n));
            }
        }
        s
    })
}

/// The scheme's choices a manufactured-solution run varies.
#[derive(Clone, Copy, Debug)]
struct Variant {
    jitter: f64,
    area: AreaForm,
    face: FaceGradient,
    jump_damping: f64,
}

fn mms_simulation(n: usize, v: Variant) -> Simulation<2> {
    let gas = IdealGas::default();
    let visc = Viscosity::constant(0.02, 0.72).unwrap();
    let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud = Cloud::jittered(dom, [n, n], 1.5, v.jitter, 77 + n as u64).unwrap();
    let states = cloud
        .x
        .iter()
        .map(|x| gas.conservative(&primitive_at(x)))
        .collect();
    let options = SchemeOptions {
        area: v.area,
        viscosity: Some(visc),
        face_gradient: v.face,
        jump_damping: v.jump_damping,
        gas,
        ..SchemeOptions::default()
    };
    let mut sim = Simulation::new(cloud, states, options, Transport::Eulerian).unwrap();
    sim.source = Some(manufactured_source(gas, visc));
    sim
}

/// L2 norm of the steady residual dU/dt of the exact solution (energy row,
/// which carries every term), and the L2 density error after a short run.
fn mms_errors(n: usize, v: Variant) -> (f64, f64) {
    let mut sim = mms_simulation(n, v);
    let (rates, _) = sim.rates();
    let residual = sphmls::diagnostics::l2_norm(
        rates
            .conserved
            .iter()
            .zip(&sim.cloud.volume)
            .map(|(r, v)| (r.energy / v).abs()),
    );
    let exact: Vec<f64> = sim.cloud.x.iter().map(|x| primitive_at(x).rho).collect();
    sim.run_until(0.05, 0.4, |_| {}).unwrap();
    let drift = sphmls::diagnostics::l2_norm(sim.states.iter().zip(&exact).map(|(u, e)| u.rho - e));
    (residual, drift)
}

#[test]
fn manufactured_solution_converges_at_second_order() {
    let paper = |jitter, area| Variant {
        jitter,
        area,
        face: FaceGradient::Fit,
        jump_damping: 0.0,
    };
    // The cylinders' scheme: both odd-even fixes.
    let damped = Variant {
        jitter: 0.2,
        area: AreaForm::Strong,
        face: FaceGradient::Corrected,
        jump_damping: 0.5,
    };
    for v in [
        paper(0.0, AreaForm::Symmetric),
        paper(0.2, AreaForm::Strong),
        damped,
    ] {
        let jitter = v.jitter;
        let e: Vec<(f64, f64)> = [16, 32, 64].iter().map(|&n| mms_errors(n, v)).collect();
        let order_res = (e[1].0 / e[2].0).log2();
        let order_run = (e[1].1 / e[2].1).log2();
        println!("{v:?}: {e:?}; residual order {order_res:.2}, run order {order_run:.2}");
        assert!(
            order_res >= 1.8,
            "steady residual order {order_res:.2} (jitter {jitter}): {e:?}"
        );
        assert!(
            order_run >= 1.8,
            "time-integration order {order_run:.2} (jitter {jitter}): {e:?}"
        );
    }
}

#[test]
fn shear_wave_decays_at_the_viscous_rate() {
    // u = A sin(2 pi y), uniform rho and p: u decays as exp(-nu k² t), k = 2 pi.
    let gas = IdealGas::default();
    let mu = 0.01;
    let amplitude = 1e-3;
    let n = 32;
    let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud = Cloud::lattice(dom, [n, n], 1.5).unwrap();
    let states = cloud
        .x
        .iter()
        .map(|x| {
            gas.conservative(&Primitive {
                rho: 1.0,
                u: [amplitude * (2.0 * PI * x[1]).sin(), 0.0],
                p: 1.0,
            })
        })
        .collect();
    let options = SchemeOptions {
        viscosity: Some(Viscosity::constant(mu, 0.72).unwrap()),
        ..SchemeOptions::default()
    };
    let mut sim = Simulation::new(cloud, states, options, Transport::Eulerian).unwrap();
    let t_end = 0.5;
    sim.run_until(t_end, 0.4, |_| {}).unwrap();
    let decay = (-mu * 4.0 * PI * PI * t_end).exp();
    let err = sphmls::diagnostics::l2_norm(
        sim.cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| u.mom[0] / u.rho - amplitude * decay * (2.0 * PI * x[1]).sin()),
    ) / (amplitude * decay / 2f64.sqrt());
    println!("shear wave: relative L2 error {err:.3e} (decay factor {decay:.4})");
    assert!(err < 5e-3, "relative error {err:e}");
}

/// A periodic 16² cloud with `jitter` and the odd-even sign `(-1)^(i + j)`
/// of each particle's lattice cell.
fn odd_even_cloud(jitter: f64) -> (Cloud<2>, Vec<f64>) {
    let n = 16;
    let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud = Cloud::jittered(dom, [n, n], 1.5, jitter, 5).unwrap();
    let cell = |c: f64| (c * n as f64 - 0.5).round() as i64;
    let signs = cloud
        .x
        .iter()
        .map(|x| {
            if (cell(x[0]) + cell(x[1])) % 2 == 0 {
                1.0
            } else {
                -1.0
            }
        })
        .collect();
    (cloud, signs)
}

/// The viscous part of `sum_i u_i . d(m_i)/dt` for an odd-even velocity mode
/// `u = eps (-1)^(i + j) (1, 1)` on a uniform gas: the rate at which the
/// viscous terms change the mode's kinetic energy (negative: they damp it).
fn odd_even_viscous_power(jitter: f64, face: FaceGradient) -> f64 {
    let gas = IdealGas::default();
    let (cloud, signs) = odd_even_cloud(jitter);
    let velocity = |k: usize| [1e-3 * signs[k]; 2];
    let states: Vec<State<2>> = (0..cloud.len())
        .map(|k| {
            gas.conservative(&Primitive {
                rho: 1.0,
                u: velocity(k),
                p: 1.0,
            })
        })
        .collect();
    let power = |viscosity: Option<Viscosity>| {
        let options = SchemeOptions {
            viscosity,
            face_gradient: face,
            ..SchemeOptions::default()
        };
        let sim =
            Simulation::new(cloud.clone(), states.clone(), options, Transport::Eulerian).unwrap();
        let (rates, _) = sim.rates();
        rates
            .conserved
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let u = velocity(k);
                u[0] * r.mom[0] + u[1] * r.mom[1]
            })
            .sum::<f64>()
    };
    power(Some(Viscosity::constant(0.01, 0.72).unwrap())) - power(None)
}

#[test]
fn corrected_face_gradient_damps_the_odd_even_mode() {
    for jitter in [0.0, 0.2] {
        let fit = odd_even_viscous_power(jitter, FaceGradient::Fit);
        let corrected = odd_even_viscous_power(jitter, FaceGradient::Corrected);
        println!("jitter {jitter}: viscous power of the odd-even mode: fit {fit:.3e}, corrected {corrected:.3e}");
        assert!(
            corrected < 0.0,
            "jitter {jitter}: the corrected viscous terms feed the odd-even mode ({corrected:e})"
        );
        assert!(
            corrected < fit,
            "jitter {jitter}: corrected {corrected:e} damps less than the fit's {fit:e}"
        );
    }
}

/// `sum_i s_i d(V_i phi_i)/dt` for an odd-even mode `s_i = (-1)^(i + j)`
/// of 1e-3 in one field (velocity, density or pressure) on a uniform stream
/// at Mach 0.1 (Euler): positive where the scheme feeds the mode.
fn odd_even_inviscid_power(
    jitter: f64,
    riemann: sphmls::RiemannSolver,
    jump_damping: f64,
    field: usize,
) -> f64 {
    let gas = IdealGas::default();
    let (cloud, signs) = odd_even_cloud(jitter);
    let p0 = 1.0 / (gas.gamma * 0.01);
    let states: Vec<State<2>> = signs
        .iter()
        .map(|sign| {
            let e = 1e-3 * sign;
            let du = if field == 0 { e } else { 0.0 };
            gas.conservative(&Primitive {
                rho: 1.0 + if field == 1 { e } else { 0.0 },
                u: [1.0 + du, du],
                p: p0 * (1.0 + if field == 2 { e } else { 0.0 }),
            })
        })
        .collect();
    let options = SchemeOptions {
        riemann,
        area: AreaForm::Strong,
        jump_damping,
        ..SchemeOptions::default()
    };
    let sim = Simulation::new(cloud, states, options, Transport::Eulerian).unwrap();
    let (rates, _) = sim.rates();
    rates
        .conserved
        .iter()
        .zip(&signs)
        .map(|(r, sign)| {
            sign * match field {
                0 => r.mom[0] + r.mom[1],
                1 => r.rho,
                _ => r.energy,
            }
        })
        .sum()
}

#[test]
fn jump_damping_damps_the_odd_even_mode() {
    use sphmls::RiemannSolver::{Rusanov, RusanovLowMach};
    for jitter in [0.0, 0.2] {
        for riemann in [Rusanov, RusanovLowMach] {
            for (field, name) in ["velocity", "density", "pressure"].iter().enumerate() {
                let paper = odd_even_inviscid_power(jitter, riemann, 0.0, field);
                let damped = odd_even_inviscid_power(jitter, riemann, 0.5, field);
                println!("jitter {jitter} {riemann:?} {name}: power without damping {paper:.3e}, with 0.5 {damped:.3e}");
                assert!(
                    damped < 0.0 && damped < paper,
                    "jitter {jitter} {riemann:?} {name}: {damped:e} (without: {paper:e})"
                );
            }
        }
    }
}

/// A smooth state in which every component varies along every axis.
fn wavy_state<const D: usize>(cloud: &Cloud<D>, gas: &IdealGas) -> Vec<State<D>> {
    cloud
        .x
        .iter()
        .map(|x| {
            let phase: f64 = (0..D).map(|d| (d as f64 + 1.0) * 2.0 * PI * x[d]).sum();
            gas.conservative(&Primitive {
                rho: 1.0 + 0.1 * phase.sin(),
                u: std::array::from_fn(|d| 0.3 * (phase + d as f64).cos()),
                p: 1.0 + 0.05 * (2.0 * phase).cos(),
            })
        })
        .collect()
}

/// Five Navier-Stokes steps (eq. 10 with the viscous flux of eq. 17) of
/// [`wavy_state`] on `cloud` with the MLS basis of `degree`: the states and
/// positions bit for bit the same with one thread and with two.
fn assert_thread_count_does_not_matter<const D: usize>(
    cloud: &Cloud<D>,
    degree: usize,
    transport: Transport<D>,
) {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let gas = IdealGas::default();
            let options = SchemeOptions {
                degree,
                viscosity: Some(Viscosity::constant(0.01, 0.71).unwrap()),
                ..SchemeOptions::default()
            };
            let states = wavy_state(cloud, &gas);
            let mut sim =
                Simulation::new(cloud.clone(), states, options, transport.clone()).unwrap();
            for _ in 0..5 {
                let dt = sim.stable_dt(0.4);
                sim.step(dt).unwrap();
            }
            (sim.states, sim.cloud.x)
        })
    };
    assert!(
        run(1) == run(2),
        "D = {D}, degree {degree}, {}: results differ between 1 and 2 threads",
        transport.name()
    );
}

#[test]
fn same_result_with_one_and_two_threads_in_2d_and_3d() {
    let square = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud_2d = Cloud::jittered(square, [16, 16], 1.5, 0.2, 5).unwrap();
    let cube = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
    let cloud_3d = Cloud::jittered(cube, [8, 8, 8], 1.5, 0.1, 6).unwrap();
    for degree in [2, 3] {
        for transport in [Transport::Eulerian, Transport::Lagrangian] {
            assert_thread_count_does_not_matter(&cloud_2d, degree, transport);
        }
        assert_thread_count_does_not_matter(&cloud_3d, degree, Transport::Eulerian);
    }
}
