//! Cases `cylinder-40`, `cylinder-100` and `cylinder-185` (Sections 4.4-4.5,
//! Figs. 14-18, Tables 1-2): compressible viscous flow past a circular
//! cylinder of radius R = 0.5 on a polar (O-type) cloud, Eulerian, no-slip
//! adiabatic wall by mirror particles and a free-stream far field on the
//! outer circle (`sphmls::boundary`), forces from `sphmls::forces`.
//! Re = 40 is run to a steady state with local time stepping; Re = 100 and
//! 185 from a perturbed start until the wake sheds. Every run goes through
//! [`crate::drive`]; the clock of a steady run, which its output and
//! checkpoint times count, advances by the smallest local step.

use super::common::{self, Scheme};
use crate::drive::{loop_parameters, Driver, End, Outcome};
use crate::harness::{
    Case, CaseReport, Cell, Context, Criterion, FieldPlot, Figure, Gate, LinePlot, ParamKind,
    ParamSpec, Plot, Section, Series, Size, Style, Table,
};
use anyhow::{anyhow, bail, Context as _};
use sphmls::boundary::{Circle, NoSlipGhosts, Side, Wall, WallKind};
use sphmls::forces::{circle_points, BodyForce, WallFit, WallSampler};
use sphmls::physics::{ThermalState, Viscosity};
use sphmls::time::VISCOUS_NUMBER;
use sphmls::{
    AreaForm, FaceGradient, IdealGas, JumpResidual, Linear, PolarCloud, Primitive, RiemannSolver,
    SchemeOptions, Simulation, State, Transport,
};
use std::cell::RefCell;
use std::f64::consts::PI;
use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

/// Body radius (Section 4.4), free-stream density and speed, Prandtl number.
const RADIUS: f64 = 0.5;
const RHO: f64 = 1.0;
const SPEED: f64 = 1.0;
const PRANDTL: f64 = 0.72;
const SIGMA: f64 = 1.5;
/// Courant number (section 2.4) of the local steps of the steady case.
const STEADY_CFL: f64 = 0.4;
/// Courant number of the shedding runs' global step **[choice; the paper
/// gives none]**: the acoustic step at Mach 0.1 is ten times the convective
/// one, so it sets the cost. At the paper cloud the impulsive start is stable
/// at 0.4, 0.8 and 1.2 and C_D at t U/D = 1.5 agrees to 5 digits
/// (1.51290, 1.51289, 1.51290), and the small Re = 100 and 185 runs give the
/// same St, mean C_D and C_L amplitude to four digits at 0.4 and 0.8 (final
/// C_D 1.2053494 and 1.2053493 at Re = 100). 0.8 leaves a margin below 1.2
/// and halves the paper run of 0.4.
const UNSTEADY_CFL: f64 = 0.8;
/// The convective time unit D / U.
const UNIT: f64 = 2.0 * RADIUS / SPEED;
/// Fluid-particle steps per second with 2 threads, the unit of
/// [`Cylinder::estimated_seconds`] of all three cases (their global and local
/// steps cost about the same): cylinder-40 at the paper size on the 20 D
/// cloud (commit dc9f683, reports/paper/cylinder-40: 10800 fluid particles,
/// 10948 + 17075 local steps in 20 min 13 s, alone on a 2-core host; the
/// Rusanov flux ran at 2.8e5, the low-Mach one at 2.3e5).
const PARTICLE_STEPS_PER_SECOND_2_THREADS: f64 = 2.5e5;
/// Local steps a steady paper-size run takes to the residual
/// [`STEADY_TOLERANCE`]: the mean of that run's two fluxes.
const STEADY_STEPS_PAPER: f64 = 14012.0;
/// Outer radius of the small and paper clouds **[choice]**: 20 D. The paper
/// gives 120 points around and 10800 in all, i.e. 90 rings, and no outer
/// radius; with the count fixed, the radius sets the radial spacing. Square
/// cells would reach `R e^(3 pi / 2)` = 55.7 D; at 20 D the cells near the
/// wall are 0.78 times as deep as wide, which resolves the boundary layer
/// better, and the far field is still far (see the report's choices).
const PAPER_OUTER_RADIUS: f64 = 20.0;

/// Rings of the small and paper clouds for `n_theta` points around: the
/// paper's ratio, 90 rings for 120 around.
fn paper_rings(n_theta: usize) -> usize {
    3 * n_theta / 4
}

/// One of the three cylinder cases.
pub struct Cylinder {
    re: f64,
}

/// The three registered cases.
pub fn cases() -> [Cylinder; 3] {
    [
        Cylinder { re: 40.0 },
        Cylinder { re: 100.0 },
        Cylinder { re: 185.0 },
    ]
}

impl Cylinder {
    fn steady(&self) -> bool {
        self.re < 47.0
    }

    /// The Courant number unless `--set cfl=`: local steps when steady.
    fn default_cfl(&self) -> f64 {
        if self.steady() {
            STEADY_CFL
        } else {
            UNSTEADY_CFL
        }
    }
}

/// What a run does, from the size and the overrides.
#[derive(Clone, Debug)]
struct Plan {
    n_theta: usize,
    outer_radius: f64,
    /// Rings between the body and `outer_radius`; `None`: square cells.
    n_rings: Option<usize>,
    mach: f64,
    /// Steady: the most local time steps; unsteady: unused.
    steps: usize,
    /// Unsteady: end time in convective units D/U.
    t_end: f64,
    area: AreaForm,
    face_gradient: FaceGradient,
    jump_damping: f64,
    /// How the wall pressure and shear are fitted for the forces.
    wall_fit: WallFit,
    /// How the no-slip ghosts continue the velocity.
    wall_ghosts: NoSlipGhosts,
    /// Courant number of the time step (section 2.4; local steps when steady).
    cfl: f64,
    riemann: Vec<RiemannSolver>,
    /// Sigma and the basis degree (`--set sigma=`, `--set degree=`).
    scheme: Scheme,
}

impl Plan {
    fn new(case: &Cylinder, ctx: &Context) -> Self {
        let (n_theta, outer_radius, mach, steps, t_end) = match (ctx.size, case.steady()) {
            (Size::Quick, true) => (40, 8.0, 0.2, 300, 0.0),
            (Size::Quick, false) => (40, 8.0, 0.3, 0, 2.0),
            (Size::Small, true) => (60, PAPER_OUTER_RADIUS, 0.2, 1500, 0.0),
            (Size::Small, false) => (60, PAPER_OUTER_RADIUS, 0.3, 0, 60.0),
            (Size::Paper, true) => (120, PAPER_OUTER_RADIUS, 0.1, 60000, 0.0),
            (Size::Paper, false) => (120, PAPER_OUTER_RADIUS, 0.1, 0, 100.0),
        };
        let n_theta = ctx.int("n_theta").map_or(n_theta, |n| n as usize);
        // The quick cloud keeps square cells (its few rings reach 8 D).
        let n_rings = match ctx.int("n_rings") {
            Some(n) => Some(n as usize),
            None if ctx.size == Size::Quick => None,
            None => Some(paper_rings(n_theta)),
        };
        let riemann = match common::riemann_override(ctx) {
            Some(r) => vec![r],
            None if low_mach_only(ctx.size, case.steady()) => {
                vec![RiemannSolver::RusanovLowMach]
            }
            None => vec![RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach],
        };
        Plan {
            n_theta,
            outer_radius: ctx.float("outer_radius").unwrap_or(outer_radius),
            n_rings,
            mach: ctx.float("mach").unwrap_or(mach),
            steps: ctx.int("steps").map_or(steps, |n| n as usize),
            t_end: ctx.float("t_end").unwrap_or(t_end),
            area: ctx
                .choice("area")
                .and_then(AreaForm::from_name)
                .unwrap_or(AreaForm::Strong),
            face_gradient: ctx
                .choice("face_gradient")
                .and_then(FaceGradient::from_name)
                .unwrap_or(FaceGradient::Corrected),
            jump_damping: ctx.float("jump_damping").unwrap_or(JUMP_DAMPING),
            wall_fit: ctx
                .choice("wall_fit")
                .and_then(WallFit::from_name)
                .unwrap_or_default(),
            wall_ghosts: common::wall_ghosts_choice(ctx),
            cfl: ctx.float("cfl").unwrap_or(case.default_cfl()),
            riemann,
            scheme: Scheme::new(ctx, SIGMA),
        }
    }

    /// The settings in a run's checkpoint label (sigma and the degree only
    /// where they are not the defaults, which keeps the labels of earlier
    /// checkpoints).
    fn describe(&self) -> String {
        format!(
            "n_theta={} outer_radius={} n_rings={} mach={} area={} face_gradient={} jump_damping={} wall_fit={} wall_ghosts={} steps={} t_end={} cfl={}{}",
            self.n_theta,
            self.outer_radius,
            self.n_rings.map_or("square".to_string(), |n| n.to_string()),
            self.mach,
            self.area.name(),
            self.face_gradient.name(),
            self.jump_damping,
            self.wall_fit.name(),
            self.wall_ghosts.name(),
            self.steps,
            self.t_end,
            self.cfl,
            self.scheme.changes(SIGMA) + &self.residual_change()
        )
    }

    /// ` jump_residual=..` where the residual is not the midpoint one and the
    /// scheme's own label does not name it already.
    fn residual_change(&self) -> String {
        let residual = self.scheme.jump_residual;
        if residual == JumpResidual::Midpoint || self.scheme.jump_damping > 0.0 {
            String::new()
        } else {
            format!(" jump_residual={}", residual.name())
        }
    }

    /// The cloud: `n_rings` rings, or square cells (aspect 1).
    fn polar(&self) -> anyhow::Result<PolarCloud> {
        Ok(match self.n_rings {
            Some(n) => PolarCloud::with_rings(self.n_theta, RADIUS, self.outer_radius, n)?,
            None => PolarCloud::new(self.n_theta, RADIUS, self.outer_radius, 1.0)?,
        })
    }
}

/// The odd-even damping of the reconstruction the cylinders use
/// (`SchemeOptions::jump_damping`): without it the polar cloud, a lattice
/// near the body, lets the Riemann solver feed the odd-even mode.
const JUMP_DAMPING: f64 = 0.5;

/// Whether a size runs the low-Mach flux alone by default: the small
/// shedding runs. There the Rusanov flux damps the wake to a steady one (60
/// points around, Mach 0.3, t U/D = 60: final C_L below 1e-4), and both
/// fluxes would not fit the small size's 5 minutes. The paper size runs both
/// (DESIGN.md 2.2a: the Rusanov number is the paper's flux), about 55 min
/// each at [`UNSTEADY_CFL`] on 2 threads alone (55 min 48 s, Re = 100).
fn low_mach_only(size: Size, steady: bool) -> bool {
    size == Size::Small && !steady
}

/// Fluid-particle steps of `case` run as `plan`: particles times steps, for
/// each flux. A steady run takes `plan.steps`, or fewer when it converges
/// first (as the paper-size run did after [`STEADY_STEPS_PAPER`]); an unsteady one
/// `t_end / dt` with the stable step of the first ring (the smallest
/// particles) in the free stream, `CFL dx / (U + c)` or the viscous limit.
fn work(case: &Cylinder, plan: &Plan) -> anyhow::Result<f64> {
    let polar = plan.polar()?;
    let steps = if case.steady() {
        (plan.steps as f64).min(STEADY_STEPS_PAPER)
    } else {
        let gas = IdealGas::default();
        let dx = polar.build(plan.scheme.sigma)?.spacing(0);
        let nu = SPEED * 2.0 * RADIUS / case.re;
        let diffusivity = nu * (gas.gamma / PRANDTL).max(1.0);
        let acoustic = plan.cfl * dx / (SPEED + SPEED / plan.mach);
        plan.t_end * UNIT / acoustic.min(VISCOUS_NUMBER * dx * dx / diffusivity)
    };
    Ok(plan.riemann.len() as f64 * polar.len() as f64 * steps)
}

/// The free stream: rho = 1, u = (U, 0), c = U / Mach.
fn free_stream(gas: &IdealGas, mach: f64) -> State<2> {
    gas.conservative(&Primitive {
        rho: RHO,
        u: [SPEED, 0.0],
        p: RHO * (SPEED / mach).powi(2) / gas.gamma,
    })
}

/// Half of `rho U² D`, the scale of C_D, C_L; `rho U² / 2` that of C_p.
fn dynamic_pressure() -> f64 {
    0.5 * RHO * SPEED * SPEED
}

/// The scheme of a run at Reynolds number `re` with `riemann`.
fn options(re: f64, plan: &Plan, riemann: RiemannSolver) -> anyhow::Result<SchemeOptions> {
    Ok(SchemeOptions {
        face_gradient: plan.face_gradient,
        jump_damping: plan.jump_damping,
        riemann,
        viscosity: Some(Viscosity::constant(
            RHO * SPEED * 2.0 * RADIUS / re,
            PRANDTL,
        )?),
        ..plan.scheme.options(plan.area)
    })
}

/// The set-up of one run: the simulation and its wall sampler.
fn set_up(
    re: f64,
    plan: &Plan,
    riemann: RiemannSolver,
    perturb: bool,
) -> anyhow::Result<(Simulation<2>, WallSampler<2>, PolarCloud)> {
    let gas = IdealGas::default();
    let polar = plan.polar()?;
    let cloud = polar.build(plan.scheme.sigma)?;
    let inf = free_stream(&gas, plan.mach);
    let options = options(re, plan, riemann)?;
    let body = Circle::new([0.0, 0.0], RADIUS, Side::Outside)?;
    let walls = vec![
        Wall::new(
            WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts: plan.wall_ghosts,
            },
            body,
        ),
        Wall::new(
            WallKind::FarField { state: inf },
            Circle::new([0.0, 0.0], polar.outer_radius(), Side::Inside)?,
        ),
    ];
    // The impulsive start: free stream everywhere, the no-slip ghosts make
    // the wall. The unsteady runs add a transverse bump behind the body
    // (even in y, so it breaks the symmetry of the wake).
    let p_inf = gas.pressure(&inf);
    let states: Vec<State<2>> = cloud
        .x
        .iter()
        .map(|x| {
            let bump = if perturb {
                0.3 * SPEED * (-((x[0] - 1.5).powi(2) + x[1] * x[1]) / 0.5).exp()
            } else {
                0.0
            };
            gas.conservative(&Primitive {
                rho: RHO,
                u: [SPEED, bump],
                p: p_inf,
            })
        })
        .collect();
    let sim = Simulation::with_walls(cloud, states, options, Transport::Eulerian, walls)
        .context("cylinder set-up")?;
    let sampler = WallSampler::new(&sim, circle_points(&body, plan.n_theta)?, plan.wall_fit)?;
    Ok((sim, sampler, polar))
}

/// Drag and lift coefficients, pressure and viscous parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Coefficients {
    cd_pressure: f64,
    cd_viscous: f64,
    cl: f64,
}

impl Coefficients {
    fn of(f: &BodyForce<2>) -> Self {
        let scale = dynamic_pressure() * 2.0 * RADIUS;
        let t = f.total();
        Coefficients {
            cd_pressure: f.pressure[0] / scale,
            cd_viscous: f.viscous[0] / scale,
            cl: t[1] / scale,
        }
    }
    fn cd(&self) -> f64 {
        self.cd_pressure + self.cd_viscous
    }
}

/// `C_p(theta)` on the wall, theta from the rear stagnation point (the
/// positive x axis), for theta in [0, pi].
fn pressure_coefficient(f: &BodyForce<2>, p_inf: f64) -> Vec<(f64, f64)> {
    f.samples
        .iter()
        .filter_map(|s| {
            let theta = s.point.x[1].atan2(s.point.x[0]);
            (theta >= -1e-12).then(|| (theta.abs(), (s.p - p_inf) / dynamic_pressure()))
        })
        .collect()
}

/// The largest mirror asymmetry of the fluid about y = 0 (the polar cloud is
/// symmetric: particle k of a ring mirrors particle n - k), relative to the
/// free stream: density, u, and v (odd).
fn asymmetry(sim: &Simulation<2>, n_theta: usize, gas: &IdealGas) -> f64 {
    let fluid = sim.fluid_states();
    let mut worst: f64 = 0.0;
    for (i, u) in fluid.iter().enumerate() {
        let (ring, k) = (i / n_theta, i % n_theta);
        let j = ring * n_theta + (n_theta - k) % n_theta;
        let (a, b) = (gas.primitive(u), gas.primitive(&fluid[j]));
        worst = worst
            .max((a.rho - b.rho).abs() / RHO)
            .max((a.u[0] - b.u[0]).abs() / SPEED)
            .max((a.u[1] + b.u[1]).abs() / SPEED);
    }
    worst
}

/// A finished run of one Riemann solver.
struct Run {
    riemann: RiemannSolver,
    /// (convective time or step, coefficients).
    history: Vec<(f64, Coefficients)>,
    /// Steady: (step, residual relative to the first step).
    residual: Vec<(f64, f64)>,
    final_coefficients: Coefficients,
    cp: Vec<(f64, f64)>,
    /// Steady: the forces of the final state by the other wall fit.
    other_fit: Option<WallForces>,
    /// Steady: (distance from the wall / D, C_p) of the fluid particles on
    /// the upstream axis, nearest first.
    stagnation_line: Vec<(f64, f64)>,
    asymmetry: f64,
    steps: usize,
    wall: f64,
    /// (x, y, |u|/U) and (x, y, vorticity D/U) of the fluid particles.
    speed: Vec<(f64, f64, f64)>,
    vorticity: Vec<(f64, f64, f64)>,
    particles: usize,
    ghosts: usize,
}

impl Run {
    /// The wall pressure coefficient at the sample nearest to `theta`
    /// (radians from the rear stagnation point): C_p(0) at the base, C_p(pi)
    /// at the front of Table 1.
    fn cp_at(&self, theta: f64) -> f64 {
        nearest_cp(&self.cp, theta)
    }
}

/// The drag, lift and wall C_p of one state by one wall fit.
struct WallForces {
    fit: WallFit,
    coefficients: Coefficients,
    cp: Vec<(f64, f64)>,
}

impl WallForces {
    /// The forces of `sim` at the wall points of `sampler`, fitted by `fit`.
    fn of(
        sim: &Simulation<2>,
        sampler: &WallSampler<2>,
        fit: WallFit,
        p_inf: f64,
    ) -> anyhow::Result<Self> {
        let f = WallSampler::new(sim, sampler.points().to_vec(), fit)?.sample(sim);
        Ok(WallForces {
            fit,
            coefficients: Coefficients::of(&f),
            cp: pressure_coefficient(&f, p_inf),
        })
    }
}

/// The wall point nearest to `theta` (radians from the rear stagnation point)
/// in a `C_p(theta)` curve.
fn nearest_cp(cp: &[(f64, f64)], theta: f64) -> f64 {
    cp.iter()
        .min_by(|a, b| (a.0 - theta).abs().total_cmp(&(b.0 - theta).abs()))
        .map_or(f64::NAN, |p| p.1)
}

/// (distance from the wall / D, C_p) of the fluid particles on the upstream
/// axis (y = 0, x < 0) within half a diameter of the wall, nearest first.
fn stagnation_line(sim: &Simulation<2>, p_inf: f64) -> Vec<(f64, f64)> {
    let gas = sim.options.gas;
    let mut line: Vec<(f64, f64)> = sim
        .cloud
        .x
        .iter()
        .zip(sim.fluid_states())
        .filter(|(x, _)| x[0] < 0.0 && x[1].abs() <= 1e-9 && -x[0] - RADIUS < 0.5 * UNIT)
        .map(|(x, u)| {
            (
                (-x[0] - RADIUS) / UNIT,
                (gas.pressure(u) - p_inf) / dynamic_pressure(),
            )
        })
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    line
}

/// How far the first particle's C_p on a line of particles lies above the
/// straight line through the second and the third (zero for a linear profile).
fn first_point_excess(line: &[(f64, f64)]) -> Option<f64> {
    let [(d1, c1), (d2, c2), (d3, c3)] = line.get(..3)? else {
        return None;
    };
    Some(c1 - (c2 + (c3 - c2) * (d1 - d2) / (d3 - d2)))
}

/// The vorticity `dv/dx - du/dy` of every fluid particle from its MLS fit.
fn vorticity(sim: &Simulation<2>) -> Vec<f64> {
    let gas = sim.options.gas;
    let g = sim.geometry();
    let values: Vec<ThermalState<2>> = sim
        .states
        .iter()
        .map(|u| {
            let w = gas.primitive(u);
            ThermalState { u: w.u, t: 0.0 }
        })
        .collect();
    let m = g.operators.terms();
    let mut a = vec![ThermalState::zero(); m];
    (0..sim.n_fluid())
        .map(|i| {
            g.operators.coefficients(&g.neighbours, i, &values, &mut a);
            (a[1].u[1] - a[2].u[0]) / sim.cloud.h[i]
        })
        .collect()
}

/// What a run records as it goes. Its checkpoints carry it, so a resumed
/// run reports its whole history.
#[derive(Clone, Debug, Default, PartialEq)]
struct Record {
    /// (convective time or step, coefficients).
    history: Vec<(f64, Coefficients)>,
    /// Steady: (step, RMS over the fluid of the change of rho over each
    /// particle's local step).
    residual: Vec<(f64, f64)>,
}

impl Record {
    /// The residual relative to that of the first step.
    fn relative_residual(&self) -> Vec<(f64, f64)> {
        let r0 = self.residual.first().map_or(f64::NAN, |p| p.1);
        self.residual
            .iter()
            .map(|&(step, r)| (step, r / r0))
            .collect()
    }

    /// Whether the last residual is below [`STEADY_TOLERANCE`] of the first.
    fn converged(&self) -> bool {
        match (self.residual.first(), self.residual.last()) {
            (Some(first), Some(last)) => last.1 / first.1 < STEADY_TOLERANCE,
            _ => false,
        }
    }

    /// As checkpoint data: the number of history rows and the rows (time or
    /// step, pressure C_D, viscous C_D, C_L), then the number of residual
    /// rows and the rows (step, residual).
    fn encode(&self) -> Vec<f64> {
        let mut data = vec![self.history.len() as f64];
        for (t, c) in &self.history {
            data.extend([*t, c.cd_pressure, c.cd_viscous, c.cl]);
        }
        data.push(self.residual.len() as f64);
        for (step, r) in &self.residual {
            data.extend([*step, *r]);
        }
        data
    }

    /// The inverse of [`Record::encode`]; `None` if the data do not have its
    /// layout.
    fn decode(data: &[f64]) -> Option<Self> {
        let (&n, rest) = data.split_first()?;
        let (rows, rest) = rest.split_at_checked((n as usize).checked_mul(4)?)?;
        let history = rows
            .chunks_exact(4)
            .map(|r| {
                let c = Coefficients {
                    cd_pressure: r[1],
                    cd_viscous: r[2],
                    cl: r[3],
                };
                (r[0], c)
            })
            .collect();
        let (&m, rows) = rest.split_first()?;
        if rows.len() != (m as usize).checked_mul(2)? {
            return None;
        }
        let residual = rows.chunks_exact(2).map(|r| (r[0], r[1])).collect();
        Some(Record { history, residual })
    }
}

/// One local time step of a steady run of at most `plan.steps` steps, at
/// Courant number `plan.cfl`: records its residual and, at steps 1, 11, 21,
/// ..., at the last step and once more on convergence, the coefficients.
/// Breaks when the residual has fallen below [`STEADY_TOLERANCE`] of the first.
fn steady_step(
    sim: &mut Simulation<2>,
    sampler: &WallSampler<2>,
    plan: &Plan,
    record: &mut Record,
) -> sphmls::Result<ControlFlow<()>> {
    let before: Vec<f64> = sim.fluid_states().iter().map(|u| u.rho).collect();
    let dts = sim.stable_dts(plan.cfl);
    sim.step_local(plan.cfl)?;
    let r = (sim
        .fluid_states()
        .iter()
        .zip(&before)
        .zip(&dts)
        .map(|((u, b), dt)| ((u.rho - b) / dt).powi(2))
        .sum::<f64>()
        / before.len() as f64)
        .sqrt();
    let step = sim.steps;
    record.residual.push((step as f64, r));
    let converged = record.converged();
    let sample = || (step as f64, Coefficients::of(&sampler.sample(sim)));
    if step % 10 == 1 || step == plan.steps {
        record.history.push(sample());
    }
    if converged {
        record.history.push(sample());
        return Ok(ControlFlow::Break(()));
    }
    Ok(ControlFlow::Continue(()))
}

/// The run of `case` with `riemann` through the driver: the steady case in
/// local time steps to a steady state or `plan.steps`, the unsteady ones to
/// `plan.t_end`.
fn run_one(
    case: &Cylinder,
    plan: &Plan,
    riemann: RiemannSolver,
    ctx: &Context,
) -> anyhow::Result<Run> {
    let gas = IdealGas::default();
    let (mut sim, sampler, _) = set_up(case.re, plan, riemann, !case.steady())?;
    let p_inf = gas.pressure(&free_stream(&gas, plan.mach));
    let clock = Instant::now();
    let name = case.name();
    let stem = format!("{}-{}", riemann.name(), plan.n_theta);
    let t_end = plan.t_end * UNIT;
    let end = if case.steady() {
        End::Steps(plan.steps)
    } else {
        End::Time(t_end)
    };
    let label = format!("{name} {stem} {}", plan.describe());
    let (mut driver, saved) = Driver::start(ctx, name, &stem, label, &mut sim, end)?;
    let record = RefCell::new(match saved {
        Some(data) => Record::decode(&data)
            .ok_or_else(|| anyhow!("{name} {stem}: the checkpoint's history is damaged"))?,
        None => Record::default(),
    });
    let extra = || record.borrow().encode();
    let outcome = if !case.steady() {
        driver.advance_observed(&mut sim, t_end, plan.cfl, &extra, |s| {
            let c = Coefficients::of(&sampler.sample(s));
            record.borrow_mut().history.push((s.time / UNIT, c));
        })?
    } else if record.borrow().converged() {
        // A resumed run that had reached its steady state.
        Outcome::Reached
    } else {
        driver.advance_steps_with(&mut sim, plan.steps, &extra, |sim| {
            steady_step(sim, &sampler, plan, &mut record.borrow_mut())
        })?
    };
    if let Outcome::BlewUp(e) = outcome {
        bail!("{name} {stem}: step {}: {e}", sim.steps);
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &extra())?;
    let record = record.into_inner();
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    let f = sampler.sample(&sim);
    let other_fit = match [WallFit::Ghosts, WallFit::OneSided]
        .into_iter()
        .find(|&fit| fit != plan.wall_fit)
    {
        Some(fit) if case.steady() => Some(WallForces::of(&sim, &sampler, fit, p_inf)?),
        _ => None,
    };
    let omega = vorticity(&sim);
    let speed = sim
        .fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .map(|(u, x)| {
            let w = gas.primitive(u);
            (x[0], x[1], w.u[0].hypot(w.u[1]) / SPEED)
        })
        .collect();
    let vort = sim
        .cloud
        .x
        .iter()
        .zip(&omega)
        .map(|(x, w)| (x[0], x[1], w * 2.0 * RADIUS / SPEED))
        .collect();
    Ok(Run {
        riemann,
        residual: record.relative_residual(),
        history: record.history,
        final_coefficients: Coefficients::of(&f),
        cp: pressure_coefficient(&f, p_inf),
        other_fit,
        stagnation_line: if case.steady() {
            stagnation_line(&sim, p_inf)
        } else {
            Vec::new()
        },
        asymmetry: asymmetry(&sim, plan.n_theta, &gas),
        steps: sim.steps,
        wall,
        speed,
        vorticity: vort,
        particles: sim.n_fluid(),
        ghosts: sim.boundary().map_or(0, |b| b.ghosts().len()),
    })
}

/// Relative density residual at which the steady runs stop early.
const STEADY_TOLERANCE: f64 = 1e-6;

/// Mean C_D, C_L amplitude and rms, and the Strouhal number from the lift
/// signal over whole periods: between the first and the last upward zero
/// crossing of C_L - mean in the second half of the run. `None` with fewer
/// than two crossings or a lift amplitude below [`MIN_SHEDDING_AMPLITUDE`]
/// (no shedding yet).
#[derive(Debug)]
struct Shedding {
    mean_cd: f64,
    /// The viscous part of `mean_cd` (the rest is the pressure part).
    mean_cd_viscous: f64,
    cl_amplitude: f64,
    cl_rms: f64,
    strouhal: f64,
    periods: usize,
    window: (f64, f64),
    /// Half the peak-to-peak C_L of the window's first and of its last
    /// period: equal once the shedding has saturated, the last larger while
    /// it still grows (the statistics then belong to the transient).
    period_amplitudes: (f64, f64),
}

impl Shedding {
    /// Whether the last period's lift amplitude is within 5 % of the first's.
    fn saturated(&self) -> bool {
        let (first, last) = self.period_amplitudes;
        (last - first).abs() <= 0.05 * first
    }
}

/// Lift amplitude below which the zero crossings of C_L are the ripples of a
/// decaying perturbation, not shedding (the paper's amplitudes are 0.3-0.45).
const MIN_SHEDDING_AMPLITUDE: f64 = 0.01;

fn shedding(history: &[(f64, Coefficients)]) -> Option<Shedding> {
    let t_last = history.last()?.0;
    let tail: Vec<&(f64, Coefficients)> =
        history.iter().filter(|(t, _)| *t >= 0.5 * t_last).collect();
    let mean_cl = tail.iter().map(|(_, c)| c.cl).sum::<f64>() / tail.len().max(1) as f64;
    let mut ups = Vec::new();
    for w in tail.windows(2) {
        let (a, b) = (w[0].1.cl - mean_cl, w[1].1.cl - mean_cl);
        if a < 0.0 && b >= 0.0 {
            ups.push(w[0].0 + (w[1].0 - w[0].0) * (-a) / (b - a));
        }
    }
    if ups.len() < 2 {
        return None;
    }
    let (t0, t1) = (ups[0], *ups.last()?);
    let periods = ups.len() - 1;
    let amplitude_within = |a: f64, b: f64| {
        let (lo, hi) = tail
            .iter()
            .filter(|(t, _)| *t >= a && *t <= b)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, c)| {
                (l.min(c.cl), h.max(c.cl))
            });
        0.5 * (hi - lo)
    };
    let cl_amplitude = amplitude_within(t0, t1);
    if cl_amplitude < MIN_SHEDDING_AMPLITUDE {
        return None;
    }
    let window: Vec<&Coefficients> = tail
        .iter()
        .filter(|(t, _)| *t >= t0 && *t <= t1)
        .map(|(_, c)| c)
        .collect();
    let n = window.len() as f64;
    Some(Shedding {
        mean_cd: window.iter().map(|c| c.cd()).sum::<f64>() / n,
        mean_cd_viscous: window.iter().map(|c| c.cd_viscous).sum::<f64>() / n,
        cl_amplitude,
        cl_rms: (window.iter().map(|c| c.cl * c.cl).sum::<f64>() / n).sqrt(),
        // St = f D / U with t in units of D / U.
        strouhal: periods as f64 / (t1 - t0),
        periods,
        window: (t0, t1),
        period_amplitudes: (
            amplitude_within(ups[0], ups[1]),
            amplitude_within(ups[periods - 1], ups[periods]),
        ),
    })
}

/// Rows of a reference CSV of `reference-data/` (comment lines skipped).
fn reference_rows(file: &str) -> anyhow::Result<Vec<Vec<String>>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../reference-data")
        .join(file);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("reading the reference table {}", path.display()))?;
    Ok(text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .map(|l| l.split(',').map(|c| c.trim().to_string()).collect())
        .collect())
}

/// The paper's own row of Table 1 (Re = 40).
struct PaperRow {
    cd: f64,
    cp_base: f64,
    cp_front: f64,
}

/// The "Present Method" row of Table 1 as read by [`reference_rows`].
fn paper_row(table1: &[Vec<String>]) -> anyhow::Result<PaperRow> {
    let row = table1
        .iter()
        .find(|r| r.first().is_some_and(|m| m.starts_with("Present Method")))
        .ok_or_else(|| {
            anyhow!("reference table of Re = 40 lacks the paper's \"Present Method\" row")
        })?;
    let value = |k: usize, name: &str| {
        row.get(k)
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| {
                anyhow!("reference table of Re = 40: the paper's {name} is not a number")
            })
    };
    Ok(PaperRow {
        cd: value(1, "C_D")?,
        cp_base: value(2, "C_p(0)")?,
        cp_front: value(3, "C_p(pi)")?,
    })
}

fn cell(v: &str) -> Cell {
    match v.parse::<f64>() {
        Ok(x) => Cell::Fixed(x, 4),
        Err(_) => Cell::Text(if v.is_empty() { "-".into() } else { v.into() }),
    }
}

/// The digitised C_p(theta) curves of the reference directory, theta in
/// radians from the rear stagnation point: (label, points). Missing files
/// are skipped (reported by the caller).
fn digitised_cp(ctx: &Context, re: f64) -> Vec<(String, Vec<(f64, f64)>)> {
    let Some(dir) = &ctx.reference_dir else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let read = |p: &Path| std::fs::read_to_string(p).ok();
    // Li et al. 2016 (PetIBM): degrees from the front stagnation point.
    let li = dir.join(format!(
        "cylinder_petibm/li_et_al_2016_cylinder2dRe{}_cp.csv",
        re as i64
    ));
    if let Some(text) = read(&li) {
        let pts = parse_pairs(&text)
            .into_iter()
            .map(|(deg, cp)| (PI - deg.to_radians(), cp))
            .collect();
        out.push(("Li et al. 2016 (digitised)".to_string(), pts));
    }
    if re == 40.0 {
        // Kou et al. 2022 (mesoflow): radians from the front stagnation point
        // (C_p = 1.13 at the first point, the last near pi).
        if let Some(text) = read(&dir.join("cylinder_mesoflow/cpcyl40.dat")) {
            let pts = parse_pairs(&text)
                .into_iter()
                .map(|(s, cp)| (PI - s, cp))
                .collect();
            out.push(("Kou et al. 2022 (digitised)".to_string(), pts));
        }
    }
    out
}

/// A curve's value at `x` by linear interpolation between its points (sorted
/// by x); `None` outside them.
fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let k = points.partition_point(|p| p.0 < x);
    if k == 0 {
        return (points.first()?.0 == x).then(|| points[0].1);
    }
    let (a, b) = (points[k - 1], *points.get(k)?);
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

/// How far a run's C_p(theta) lies from a digitised reference curve: the RMS
/// and the largest |difference| at the reference's points inside the run's
/// angles, and how many points that is; `None` when no point is inside.
fn curve_difference(run: &[(f64, f64)], reference: &[(f64, f64)]) -> Option<(f64, f64, usize)> {
    let mut sorted = run.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let diffs: Vec<f64> = reference
        .iter()
        .filter_map(|&(theta, cp)| Some((interpolate(&sorted, theta)? - cp).abs()))
        .collect();
    if diffs.is_empty() {
        return None;
    }
    let rms = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    let max = diffs.iter().copied().fold(0.0, f64::max);
    Some((rms, max, diffs.len()))
}

fn parse_pairs(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(|l| {
            let mut it = l
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .map(|s| s.parse::<f64>());
            match (it.next(), it.next()) {
                (Some(Ok(a)), Some(Ok(b))) => Some((a, b)),
                _ => None,
            }
        })
        .collect()
}

impl Case for Cylinder {
    fn name(&self) -> &'static str {
        match self.re as i64 {
            40 => "cylinder-40",
            100 => "cylinder-100",
            _ => "cylinder-185",
        }
    }

    fn title(&self) -> &'static str {
        match self.re as i64 {
            40 => "Steady flow past a cylinder at Re = 40",
            100 => "Vortex shedding behind a cylinder at Re = 100",
            _ => "Vortex shedding behind a cylinder at Re = 185",
        }
    }

    fn paper_section(&self) -> &'static str {
        if self.steady() {
            "Section 4.4, Figs. 14-16, Table 1"
        } else {
            "Section 4.5, Figs. 17-18, Table 2"
        }
    }

    fn describe_size(&self, size: Size) -> String {
        let (n, m, work) = match (size, self.steady()) {
            (Size::Quick, true) => (40, 0.2, "300 local steps"),
            (Size::Quick, false) => (40, 0.3, "t U/D = 2"),
            (Size::Small, true) => (60, 0.2, "up to 1500 local steps"),
            (Size::Small, false) => (60, 0.3, "t U/D = 60"),
            (Size::Paper, true) => (120, 0.1, "up to 60000 local steps"),
            (Size::Paper, false) => (120, 0.1, "t U/D = 100"),
        };
        let fluxes = if low_mach_only(size, self.steady()) {
            "the low-Mach Rusanov flux only (the Rusanov one, `--set riemann=rusanov`, \
             damps the wake to a steady one at this size)"
        } else {
            "both Riemann solvers"
        };
        format!("polar cloud of {n} points around, Mach {m}, {work}, {fluxes}")
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![
            common::sigma(SIGMA),
            common::degree(),
            ParamSpec {
                name: "n_theta",
                help: "points around the cylinder (the paper: 120)",
                kind: ParamKind::Int {
                    default: 60,
                    min: 40,
                    max: 1000,
                },
                unset: Some("the size's: 40, 60, 120"),
            },
            ParamSpec {
                name: "outer_radius",
                help: "radius of the far-field circle",
                kind: ParamKind::Float {
                    default: PAPER_OUTER_RADIUS,
                    min: 2.0,
                    max: 1000.0,
                },
                unset: Some("8 at quick, 20 otherwise"),
            },
            ParamSpec {
                name: "n_rings",
                help: "rings of particles out to outer_radius (the paper's 10800 = 120 x 90)",
                kind: ParamKind::Int {
                    default: 90,
                    min: 2,
                    max: 10_000,
                },
                unset: Some("3/4 of n_theta (square cells at quick)"),
            },
            ParamSpec {
                name: "mach",
                help: "free-stream Mach number",
                kind: ParamKind::Float {
                    default: 0.1,
                    min: 0.01,
                    max: 0.6,
                },
                unset: Some("the size's"),
            },
            ParamSpec {
                name: "area",
                help: "area form of DESIGN.md 2.2b",
                kind: ParamKind::Choice {
                    default: "strong",
                    options: &["symmetric", "strong"],
                },
                unset: None,
            },
            common::face_gradient("corrected"),
            ParamSpec {
                name: "wall_fit",
                help: "fit of the wall pressure and shear for the forces: through the ghosts, or one-sided (second order)",
                kind: ParamKind::Choice {
                    default: "ghosts",
                    options: &["ghosts", "one-sided"],
                },
                unset: None,
            },
            common::jump_damping(JUMP_DAMPING),
            common::jump_residual(),
            common::riemann(),
            common::wall_ghosts(),
            common::cfl(self.default_cfl()),
        ];
        if self.steady() {
            p.push(ParamSpec {
                name: "steps",
                help: "most local time steps towards the steady state",
                kind: ParamKind::Int {
                    default: 1500,
                    min: 1,
                    max: 10_000_000,
                },
                unset: Some("the size's"),
            });
        } else {
            p.push(common::t_end(60.0, Some("the size's, in units D/U")));
        }
        p.extend(loop_parameters());
        p
    }

    /// Refuses a sigma too small for the degree on this size's cloud: the
    /// set-up builds the polar cloud, its ghosts, the MLS fits of all of
    /// them, the Taylor terms of the no-slip ghosts and the wall fits of the
    /// forces.
    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        let plan = Plan::new(self, ctx);
        plan.scheme.check_sigma(|scheme| {
            let plan = Plan {
                scheme: *scheme,
                ..plan.clone()
            };
            let (sim, sampler, _) = set_up(self.re, &plan, plan.riemann[0], false)?;
            for fit in [WallFit::Ghosts, WallFit::OneSided] {
                WallSampler::new(&sim, sampler.points().to_vec(), fit)?;
            }
            Ok(())
        })
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let steps = work(self, &Plan::new(self, ctx)).ok()?;
        Some(steps / PARTICLE_STEPS_PER_SECOND_2_THREADS * 2.0 / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(self, ctx);
        let runs = plan
            .riemann
            .iter()
            .map(|&r| run_one(self, &plan, r, ctx))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let (sim, _, polar) = set_up(self.re, &plan, plan.riemann[0], false)?;
        let cloud_points: Vec<(f64, f64, f64)> = sim
            .cloud
            .x
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let role = if i < sim.n_fluid() { 1.0 } else { 0.0 };
                (x[0], x[1], role)
            })
            .collect();
        report(self, ctx, &plan, &polar, &runs, cloud_points)
    }
}

fn report(
    case: &Cylinder,
    ctx: &Context,
    plan: &Plan,
    polar: &PolarCloud,
    runs: &[Run],
    cloud_points: Vec<(f64, f64, f64)>,
) -> anyhow::Result<CaseReport> {
    let mut sections = Vec::new();
    let mut gates = Vec::new();
    let first = &runs[0];
    sections.push(Section {
        heading: "The cloud (Fig. 14)".into(),
        paragraphs: vec![format!(
            "{} fluid particles: {} around, {} rings from R = {RADIUS} to {:.2} growing by q = {:.4} \
             (cell aspect, radial over circumferential spacing, ln q / dtheta = {:.3}); {} ghosts (body and \
             far field).",
            first.particles,
            polar.n_theta,
            polar.n_rings,
            polar.outer_radius(),
            polar.growth,
            polar.aspect(),
            first.ghosts
        )],
        tables: Vec::new(),
        figures: vec![Figure {
            name: "fig14-cloud".into(),
            caption: "Particles near the body: fluid (1) and the mirror ghosts inside the body (0)."
                .into(),
            plot: Plot::Field(FieldPlot {
                title: format!("polar cloud, {} around", polar.n_theta),
                value_label: "fluid (1) / ghost (0)".into(),
                points: cloud_points
                    .into_iter()
                    .filter(|p| p.0.abs() < 1.5 && p.1.abs() < 1.5)
                    .collect(),
                bounds: (-1.5, 1.5, -1.5, 1.5),
            }),
        }],
    });
    for r in runs {
        gates.push(Gate::new(
            format!(
                "{}: drag coefficient is finite and positive",
                r.riemann.label()
            ),
            r.final_coefficients.cd(),
            Criterion::AtLeast(0.0),
        ));
    }
    if case.steady() {
        steady_report(ctx, plan, runs, &mut sections, &mut gates)?;
    } else {
        shedding_report(case, plan, runs, &mut sections, &mut gates)?;
    }
    let walls: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "{}: {} steps in {:.1} s",
                r.riemann.label(),
                r.steps,
                r.wall
            )
        })
        .collect();
    let readings = common::reading_lines(
        runs.iter()
            .map(|r| {
                let reading = options(case.re, plan, r.riemann)?.reading();
                Ok((
                    r.riemann.label().to_string(),
                    reading.with_walls(plan.wall_ghosts),
                ))
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
    );
    Ok(CaseReport {
        setup: vec![
            format!(
                "Cylinder of radius R = {RADIUS} (D = 1) at the origin, free stream rho = {RHO}, u = ({SPEED}, 0), \
                 Mach {}, Re = rho U D / mu = {}, Pr = {PRANDTL}, gamma = 1.4, constant viscosity.",
                plan.mach, case.re
            ),
            format!(
                "Polar cloud of {} around and {} rings ({} particles), outer radius {:.2}; Eulerian; MLS basis degree {}, \
                 cubic spline, sigma = {}, {} area, conservative reconstruction, SSP-RK3 at CFL {} with the \
                 viscous limit.",
                polar.n_theta,
                polar.n_rings,
                polar.len(),
                polar.outer_radius(),
                plan.scheme.degree,
                plan.scheme.sigma,
                plan.area.name(),
                plan.cfl
            ),
            if case.steady() {
                format!(
                    "Impulsive start from the free stream, local time stepping (each particle at its own stable step) \
                     for at most {} steps, stopping when the density residual falls below {STEADY_TOLERANCE:.0e} of \
                     its first value.",
                    plan.steps
                )
            } else {
                format!(
                    "Impulsive start from the free stream plus a transverse bump v = 0.3 U exp(-|x - (1.5, 0)|²/0.5) \
                     behind the body to trigger shedding; global time step to t U/D = {}.",
                    plan.t_end
                )
            },
            format!("Wall times: {}.", walls.join("; ")),
        ]
        .into_iter()
        .chain(readings)
        .collect(),
        choices: vec![
            "No-slip adiabatic wall and far field by mirror particles (DESIGN.md 3 [choice]): ghosts at the radial \
             reflection of every fluid particle within 4h of the wall, volumes scaled by the area element \
             (R - d)/(R + d), state u_g = -u_m (plus the Taylor term, next line) with rho, p, T even; far-field \
             ghosts (reflections through the outer circle) hold the free stream (the paper: \"free-stream \
             variables are fixed at the outer boundary\")."
                .into(),
            common::wall_ghosts_text(plan.wall_ghosts),
            "Cloud [choice]: the paper's 120 x 90 = 10800 particles (small: 60 x 45), outer radius 20 D; the \
             paper's Fig. 14 is not available to us and it gives no outer radius. With the count fixed, the radius \
             sets the radial spacing: square cells would reach R e^(3 pi/2) = 55.7 D, and 20 D makes the cells 0.78 \
             times as deep as wide. What moves the shedding is the radial spacing, not the far field: Re = 100, \
             small size (60 around, Mach 0.3, low-Mach flux, t U/D = 60, commit 587b5af plus the n_rings setting), \
             mean C_D / St over the last periods: 55.7 D with 45 rings (square) 1.1791 / 0.1358; 20 D with 35 rings \
             (square) 1.1850 / 0.1363; 55.7 D with 60 rings (aspect 0.75) 1.2342 / 0.1444; 20 D with 45 rings \
             (aspect 0.78) 1.2355 / 0.1442; 15 D with 45 rings (aspect 0.72) 1.2546 / 0.1467. At Re = 40 (60 \
             around, Mach 0.2, square cells, steady) the far field at 15 D gave C_D 1.5260 against 1.4901 at 55.7 D. \
             The paper-size runs at 55.7 D with square cells (the earlier default; reports of commits 830bdbe, \
             cb0ca74 and a464f5e) read low: low-Mach C_D 1.4990 at Re = 40, mean C_D 1.2908 and St 0.1603 at \
             Re = 100, 1.2545 and 0.1871 at Re = 185."
                .into(),
            format!(
                "Forces: F = sum_b S_b (-p_b n_b + tau_b . n_b) at the wall points at the angles of the particles \
                 (sphmls::forces), p and grad u fitted by `{}` (`--set wall_fit=ghosts|one-sided`): `ghosts`, the \
                 default and the only fit of reports of commit 24b9684 and earlier, evaluates the MLS fit of the \
                 nearest fluid particle, whose support holds the ghosts, on the wall; the odd ghosts get the wall \
                 shear wrong by O(h dp/ds), first order (solver test \
                 wall_shear_stress_of_a_curved_profile_converges_at_second_order: orders 1.04, 1.02), the \
                 Taylor ghosts get it to second order (1.97, 2.02). `one-sided` \
                 fits the fluid particles alone, centred on the wall point, the velocity fit holding the wall point \
                 at rest: second order (2.25) on the same test. The flow is the same for both.",
                plan.wall_fit.name()
            ),
            "Known error at the wall [finding, mended in part by the Taylor ghosts]: the first particle off the \
             wall carries a pressure error, seen as the first-point excess on the stagnation line (the \
             stagnation-line figure of the Re = 40 report). At Re = 40 on the paper-size clouds (Mach 0.1, commit 12cb631, report sets \
             cylinder-40-n60 and -n90, summarised in reports/paper/variants.md) it is, Rusanov / low-Mach Rusanov flux, 0.256 / 0.201 at 60 around, 0.137 / 0.105 \
             at 90 and 0.082 / 0.063 at 120: order 1.5 to 1.8, so it shrinks like h². It roughly halves at Mach \
             0.2 (Rusanov, 60 around: 0.143), and with a slip wall and no viscosity it changes sign (-0.173, \
             where C_p(pi) reads 0.915 against 1 + M²/4 = 1.0025). Our reading, still a hypothesis: on a curved \
             wall, and on a no-slip wall where u_n grows like d², the odd mirror of the normal velocity misses \
             twice its part quadratic in the wall distance d, so the mass flux of the first ring is off by O(rho \
             U (h/R)²); the Riemann mass dissipation, whose speed is the sound speed in both fluxes, balances \
             that with a density excess, which costs a pressure error of O(rho c U (h/R)²), large at low Mach. In \
             support: doubling the dissipation speed of the Rusanov flux (a probe, 60 around) halves the excess, \
             0.256 to 0.120, as that balance predicts. Two probes did not remove it: zero velocity on the face \
             between a particle and its own ghost (0.243 against 0.256), and even ghosts for the normal velocity \
             (the wall leaks: 0.076 U through the first ring). Both wall fits inherit the error: the ghost fit \
             reads about the first particle's pressure, the one-sided fit extrapolates the excess. The C_D of \
             both converges to the same limit (Rusanov flux, three-point Richardson over 60, 90, 120 around: \
             ghost fit 1.548 at order 2.7, one-sided 1.555 at order 1.9), within 1.5 % of the paper's 1.570. \
             The numbers above are of the odd ghosts (`--set wall_ghosts=odd`, paper report set \
             cylinder-40-odd, summarised in reports/paper/variants.md). The Taylor ghosts, the default since commit eb48cbe (first run at commit \
             3a29d5b, paper report set cylinder-40), continue the quadratic part of the velocity, and at 120 \
             around the excess falls to 0.041 / 0.042, Rusanov / low-Mach Rusanov (60 around, Rusanov: 0.179). C_D \
             reads 1.5998 / 1.5467 and C_p(pi) 1.1993 / 1.1645 by the ghost fit, 1.6221 / 1.5674 and 1.2476 / \
             1.2070 by the one-sided fit, and the viscous drag of both fits now agrees (0.534 / 0.533 against \
             0.483 / 0.493 with odd ghosts, Rusanov flux). What remains of the excess is, we think, the \
             curvature part of the normal velocity, which the slip-wall probe isolates."
                .into(),
            format!(
                "Area form {} (DESIGN.md 2.2b). The polar cloud is not a lattice, but it is smooth (no jitter): \
                 the strong area, consistent on any cloud, is the default here and stays stable over the \
                 small-size runs with viscosity; the paper's symmetric area (`--set area=symmetric`) also ran \
                 600 local steps at the small size without growth, but was not run to a steady state.",
                plan.area.name()
            ),
            format!(
                "Face gradient of the viscous flux: {} (a fix of ours beside eq. 17, `--set face_gradient=fit|corrected`). \
                 The fits' own gradients at the midpoint (eq. 17, `fit`) feed an odd-even mode: on a lattice its \
                 viscous power is positive (solver test corrected_face_gradient_damps_the_odd_even_mode), and at \
                 120 around, Re = 40, where the cell Reynolds number is about 1, that mode grew in the \
                 recirculation zone until the Rusanov run went non-physical at local step 5422 (r = 1.01 on the \
                 axis behind the body). `corrected` replaces the component along x_j - x_i of the two sides' mean \
                 gradient by the difference of the particle values over |x_j - x_i|: exact for quadratic fields \
                 like the fits, and it damps the mode.",
                plan.face_gradient.name()
            ),
            format!(
                "Odd-even damping of the reconstruction: alpha = {} (a fix of ours beside eq. 16, \
                 `--set jump_damping=0` for the paper's scheme): each side's midpoint value moves by -+ alpha r / 2 \
                 with r = (U_j - U_i) - (grad_i + grad_j) . (x_j - x_i) / 2, which is zero for quadratic fields and \
                 O(1) on an odd-even mode. Without it the quadratic fits alias the reconstructed jump of that mode to \
                 the wrong sign on a lattice, so the Rusanov dissipation feeds it (solver test \
                 jump_damping_damps_the_odd_even_mode), and the polar cloud is a lattice locally: with the corrected \
                 face gradient alone, the Rusanov run at 120 around still went non-physical at local step 8276.",
                plan.jump_damping
            ),
        ],
        sections,
        gates,
    })
}

fn steady_report(
    ctx: &Context,
    plan: &Plan,
    runs: &[Run],
    sections: &mut Vec<Section>,
    gates: &mut Vec<Gate>,
) -> anyhow::Result<()> {
    let table1 = reference_rows("ramirez2022-cylinder-re40.csv")?;
    let paper = paper_row(&table1)?;
    let mut rows: Vec<Vec<Cell>> = runs
        .iter()
        .map(|r| {
            vec![
                Cell::Text(format!(
                    "this run, {} around, Mach {}, {}",
                    plan.n_theta,
                    plan.mach,
                    r.riemann.label()
                )),
                Cell::Fixed(r.final_coefficients.cd(), 4),
                Cell::Fixed(r.cp_at(0.0), 4),
                Cell::Fixed(r.cp_at(PI), 4),
            ]
        })
        .collect();
    for row in &table1 {
        rows.push(row.iter().map(|v| cell(v)).collect());
    }
    let parts: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "{}: C_D = {:.4} (pressure {:.4}, viscous {:.4}), C_L = {:.2e}, residual {:.1e} after {} steps",
                r.riemann.label(),
                r.final_coefficients.cd(),
                r.final_coefficients.cd_pressure,
                r.final_coefficients.cd_viscous,
                r.final_coefficients.cl,
                r.residual.last().map_or(f64::NAN, |p| p.1),
                r.steps
            )
        })
        .collect();
    let mut cp_series: Vec<Series> = runs
        .iter()
        .map(|r| Series {
            label: format!("SPH-MLS {}", r.riemann.label()),
            points: r.cp.clone(),
            style: Style::LineMarkers,
        })
        .collect();
    cp_series.push(Series {
        label: "paper, Table 1".into(),
        points: vec![(0.0, paper.cp_base), (PI, paper.cp_front)],
        style: Style::Markers,
    });
    let digitised = digitised_cp(ctx, 40.0);
    let note = if digitised.is_empty() {
        "The digitised curves of the reference directory were not found: their comparison is skipped."
    } else {
        "Digitised curves from the reference directory, read at run time."
    };
    let mut difference_rows = Vec::new();
    for (l, pts) in &digitised {
        for r in runs {
            if let Some((rms, max, n)) = curve_difference(&r.cp, pts) {
                difference_rows.push(vec![
                    Cell::Text(r.riemann.label().into()),
                    Cell::Text(l.clone()),
                    Cell::Int(n as i64),
                    Cell::Fixed(rms, 4),
                    Cell::Fixed(max, 4),
                ]);
            }
        }
    }
    for (l, pts) in digitised {
        cp_series.push(Series {
            label: l,
            points: pts,
            style: Style::DashedLine,
        });
    }
    let mut tables = vec![Table {
        name: "table1".into(),
        caption: "C_D, C_p(0) (base) and C_p(pi) (front) beside the paper's Table 1.".into(),
        columns: ["method", "C_D", "C_p(0)", "C_p(pi)"]
            .map(String::from)
            .to_vec(),
        rows,
    }];
    if !difference_rows.is_empty() {
        tables.push(Table {
            name: "cp-difference".into(),
            caption: "C_p(theta) of each run against the digitised curves, at the curves' points \
                      (the run's wall values interpolated linearly in theta)."
                .into(),
            columns: ["run", "reference", "points", "RMS |dC_p|", "max |dC_p|"]
                .map(String::from)
                .to_vec(),
            rows: difference_rows,
        });
    }
    let mut fit_rows = Vec::new();
    for r in runs {
        let chosen = (plan.wall_fit, &r.final_coefficients, &r.cp[..]);
        let other = r
            .other_fit
            .as_ref()
            .map(|o| (o.fit, &o.coefficients, &o.cp[..]));
        for (fit, c, cp) in std::iter::once(chosen).chain(other) {
            fit_rows.push(vec![
                Cell::Text(r.riemann.label().into()),
                Cell::Text(fit.name().into()),
                Cell::Fixed(c.cd(), 4),
                Cell::Fixed(c.cd_pressure, 4),
                Cell::Fixed(c.cd_viscous, 4),
                Cell::Fixed(nearest_cp(cp, 0.0), 4),
                Cell::Fixed(nearest_cp(cp, PI), 4),
            ]);
        }
    }
    tables.push(Table {
        name: "wall-fits".into(),
        caption: format!(
            "The forces of each run's final state by both wall fits (the flow is the same; Table 1 and the \
             gates use `{}`).",
            plan.wall_fit.name()
        ),
        columns: [
            "run",
            "wall fit",
            "C_D",
            "pressure",
            "viscous",
            "C_p(0)",
            "C_p(pi)",
        ]
        .map(String::from)
        .to_vec(),
        rows: fit_rows,
    });
    let excess: Vec<String> = runs
        .iter()
        .filter_map(|r| {
            let e = first_point_excess(&r.stagnation_line)?;
            Some(format!("{} {e:+.4}", r.riemann.label()))
        })
        .collect();
    let stagnation_note = format!(
        "Near the front stagnation point (the stagnation-line figure) the first particle off the wall holds a \
         pressure above the straight line through the next two: C_p excess {}. The ghost fit, whose pressure \
         ghosts are even, reads the wall pressure close to that first particle's; the one-sided fit extrapolates \
         the excess to the wall.",
        excess.join(", ")
    );
    let mut stagnation_series: Vec<Series> = runs
        .iter()
        .map(|r| Series {
            label: format!("particles, {}", r.riemann.label()),
            points: r.stagnation_line.clone(),
            style: Style::LineMarkers,
        })
        .collect();
    for r in runs {
        let wall_values = std::iter::once((plan.wall_fit, r.cp_at(PI)))
            .chain(r.other_fit.as_ref().map(|o| (o.fit, nearest_cp(&o.cp, PI))));
        for (fit, cp) in wall_values {
            stagnation_series.push(Series {
                label: format!("wall, {} fit, {}", fit.name(), r.riemann.label()),
                points: vec![(0.0, cp)],
                style: Style::Markers,
            });
        }
    }
    sections.push(Section {
        heading: "Table 1 and C_p (Fig. 16)".into(),
        paragraphs: vec![parts.join(". ") + ".", note.into(), stagnation_note],
        tables,
        figures: vec![
            Figure {
                name: "fig16-cp".into(),
                caption: "Wall pressure coefficient against theta from the rear stagnation point.".into(),
                plot: Plot::Lines(LinePlot {
                    title: "C_p at Re = 40".into(),
                    x_label: "theta (rad, 0 = base)".into(),
                    y_label: "C_p".into(),
                    log_x: false,
                    log_y: false,
                    series: cp_series,
                    slope_triangles: Vec::new(),
                }),
            },
            Figure {
                name: "residual".into(),
                caption: "Density residual (RMS of d rho/dt over the fluid, relative to the first step) of the \
                          local time steps."
                    .into(),
                plot: Plot::Lines(LinePlot {
                    title: "steady-state residual".into(),
                    x_label: "step".into(),
                    y_label: "residual".into(),
                    log_x: false,
                    log_y: true,
                    series: runs
                        .iter()
                        .map(|r| Series {
                            label: r.riemann.label().into(),
                            points: r.residual.clone(),
                            style: Style::Line,
                        })
                        .collect(),
                    slope_triangles: Vec::new(),
                }),
            },
            Figure {
                name: "drag-history".into(),
                caption: "C_D during the local time steps.".into(),
                plot: Plot::Lines(LinePlot {
                    title: "C_D".into(),
                    x_label: "step".into(),
                    y_label: "C_D".into(),
                    log_x: false,
                    log_y: false,
                    series: runs
                        .iter()
                        .map(|r| Series {
                            label: r.riemann.label().into(),
                            points: r.history.iter().map(|(t, c)| (*t, c.cd())).collect(),
                            style: Style::Line,
                        })
                        .collect(),
                    slope_triangles: Vec::new(),
                }),
            },
            Figure {
                name: "stagnation-line".into(),
                caption: "C_p of the fluid particles on the upstream axis against their distance from the \
                          wall, and the wall values C_p(pi) of both wall fits (at distance 0)."
                    .into(),
                plot: Plot::Lines(LinePlot {
                    title: "C_p on the stagnation line".into(),
                    x_label: "distance from the wall / D".into(),
                    y_label: "C_p".into(),
                    log_x: false,
                    log_y: false,
                    series: stagnation_series,
                    slope_triangles: Vec::new(),
                }),
            },
            speed_figure(&runs[0]),
        ],
    });
    for r in runs {
        gates.push(Gate::new(
            format!("{}: mirror asymmetry about y = 0", r.riemann.label()),
            r.asymmetry,
            Criterion::AtMost(1e-8),
        ));
        if plan.n_theta >= 120 && plan.mach <= 0.1 {
            gates.push(Gate::new(
                format!(
                    "{}: C_D against the paper's {:.3}",
                    r.riemann.label(),
                    paper.cd
                ),
                r.final_coefficients.cd(),
                Criterion::WithinRelative {
                    expected: paper.cd,
                    relative: 0.03,
                },
            ));
            gates.push(Gate::new(
                format!(
                    "{}: C_p(pi) against the paper's {:.3}",
                    r.riemann.label(),
                    paper.cp_front
                ),
                r.cp_at(PI),
                Criterion::WithinRelative {
                    expected: paper.cp_front,
                    relative: 0.05,
                },
            ));
        }
    }
    Ok(())
}

fn speed_figure(r: &Run) -> Figure {
    Figure {
        name: "fig15-speed".into(),
        caption: format!("Speed |u|/U near the body ({}).", r.riemann.label()),
        plot: Plot::Field(FieldPlot {
            title: "|u| / U".into(),
            value_label: "|u|/U".into(),
            points: r
                .speed
                .iter()
                .copied()
                .filter(|p| p.0 > -2.0 && p.0 < 5.0 && p.1.abs() < 2.5)
                .collect(),
            bounds: (-2.0, 5.0, -2.5, 2.5),
        }),
    }
}

fn shedding_report(
    case: &Cylinder,
    plan: &Plan,
    runs: &[Run],
    sections: &mut Vec<Section>,
    gates: &mut Vec<Gate>,
) -> anyhow::Result<()> {
    let table2 = reference_rows("ramirez2022-cylinder-shedding.csv")?;
    let col = if case.re == 100.0 { 1 } else { 4 };
    let mut rows = Vec::new();
    let mut parts = Vec::new();
    for r in runs {
        let s = shedding(&r.history);
        let cells = match &s {
            Some(s) => {
                parts.push(format!(
                    "{}: {} periods in t U/D = [{:.1}, {:.1}], mean C_D = {:.4} (pressure {:.4}, viscous {:.4}), C_L +-{:.4} (rms {:.4}), St = {:.4}; C_L amplitude of the first and last period {:.4} and {:.4} ({})",
                    r.riemann.label(),
                    s.periods,
                    s.window.0,
                    s.window.1,
                    s.mean_cd,
                    s.mean_cd - s.mean_cd_viscous,
                    s.mean_cd_viscous,
                    s.cl_amplitude,
                    s.cl_rms,
                    s.strouhal,
                    s.period_amplitudes.0,
                    s.period_amplitudes.1,
                    if s.saturated() {
                        "saturated: within 5 %"
                    } else {
                        "not saturated: the statistics are of the growing transient"
                    }
                ));
                vec![
                    Cell::Fixed(s.mean_cd, 4),
                    Cell::Fixed(s.cl_amplitude, 4),
                    Cell::Fixed(s.cl_rms, 4),
                    Cell::Fixed(s.strouhal, 4),
                ]
            }
            None => {
                parts.push(format!(
                    "{}: no shedding period by t U/D = {} (final C_D = {:.4}, C_L = {:.2e})",
                    r.riemann.label(),
                    plan.t_end,
                    r.final_coefficients.cd(),
                    r.final_coefficients.cl
                ));
                vec![Cell::Text("-".into()); 4]
            }
        };
        let mut row = vec![Cell::Text(format!(
            "this run, {} around, Mach {}, {}",
            plan.n_theta,
            plan.mach,
            r.riemann.label()
        ))];
        row.extend(cells);
        rows.push(row);
        if plan.n_theta >= 120 && plan.mach <= 0.1 {
            let (cd, st) = if case.re == 100.0 {
                (1.3587, 0.1653)
            } else {
                (1.3398, 0.1937)
            };
            // A run that does not shed reads NaN, which fails its gates.
            let (mean_cd, strouhal) = s
                .as_ref()
                .map_or((f64::NAN, f64::NAN), |s| (s.mean_cd, s.strouhal));
            if r.riemann == RiemannSolver::RusanovLowMach {
                for (name, measured, expected) in
                    [("mean C_D", mean_cd, cd), ("Strouhal number", strouhal, st)]
                {
                    gates.push(Gate::new(
                        format!("{}: {name}", r.riemann.label()),
                        measured,
                        Criterion::WithinRelative {
                            expected,
                            relative: 0.03,
                        },
                    ));
                }
            } else if s.is_some() {
                // A Rusanov run that does not shed says so above.
                parts.push(format!(
                    "{}, not gated (DESIGN.md 2.2a; the gates hold the low-Mach flux, as in tgv-2d): mean C_D \
                     {:+.1} % and St {:+.1} % from the paper's {cd} and {st}; its dissipation, scaled by the \
                     sound speed, damps the wake at Mach {}",
                    r.riemann.label(),
                    100.0 * (mean_cd / cd - 1.0),
                    100.0 * (strouhal / st - 1.0),
                    plan.mach
                ));
            }
        }
    }
    for row in &table2 {
        let v = |k: usize| row.get(k).map_or(Cell::Text("-".into()), |s| cell(s));
        // Re = 100 gives the amplitude, Re = 185 the rms.
        let (amp, rms) = if col == 1 {
            (v(2), Cell::Text("-".into()))
        } else {
            (Cell::Text("-".into()), v(col + 1))
        };
        rows.push(vec![v(0), v(col), amp, rms, v(col + 2)]);
    }
    let history = |f: fn(&Coefficients) -> f64, name: &str| -> Figure {
        Figure {
            name: format!("fig17-{}", name.to_lowercase().replace('_', "")),
            caption: format!("{name} against t U/D."),
            plot: Plot::Lines(LinePlot {
                title: format!("{name}, Re = {}", case.re),
                x_label: "t U / D".into(),
                y_label: name.into(),
                log_x: false,
                log_y: false,
                series: runs
                    .iter()
                    .map(|r| Series {
                        label: r.riemann.label().into(),
                        points: r.history.iter().map(|(t, c)| (*t, f(c))).collect(),
                        style: Style::Line,
                    })
                    .collect(),
                slope_triangles: Vec::new(),
            }),
        }
    };
    let r0 = &runs[0];
    sections.push(Section {
        heading: "Table 2, forces and wake (Figs. 17-18)".into(),
        paragraphs: vec![parts.join(". ") + "."],
        tables: vec![Table {
            name: "table2".into(),
            caption: format!(
                "Mean C_D, C_L amplitude and rms, Strouhal number at Re = {} beside the paper's Table 2.",
                case.re
            ),
            columns: ["method", "mean C_D", "C_L amplitude", "C_L rms", "St"]
                .map(String::from)
                .to_vec(),
            rows,
        }],
        figures: vec![
            history(Coefficients::cd, "C_D"),
            history(|c| c.cl, "C_L"),
            Figure {
                name: "fig18-vorticity".into(),
                caption: format!(
                    "Vorticity omega D/U at the end of the run ({}).",
                    r0.riemann.label()
                ),
                plot: Plot::Field(FieldPlot {
                    title: format!("vorticity, Re = {}", case.re),
                    value_label: "omega D/U".into(),
                    points: r0
                        .vorticity
                        .iter()
                        .copied()
                        .filter(|p| p.0 > -2.0 && p.0 < 10.0 && p.1.abs() < 3.0)
                        .map(|(x, y, w)| (x, y, w.clamp(-5.0, 5.0)))
                        .collect(),
                    bounds: (-2.0, 10.0, -3.0, 3.0),
                }),
            },
        ],
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_reads_back_from_its_checkpoint_data_and_knows_when_it_converged() {
        let c = Coefficients {
            cd_pressure: 1.2,
            cd_viscous: 0.4,
            cl: -1e-9,
        };
        let mut record = Record {
            history: vec![(1.0, c), (11.0, Coefficients::default())],
            residual: vec![(1.0, 2.0), (2.0, 1.0)],
        };
        assert_eq!(Record::decode(&record.encode()), Some(record.clone()));
        assert_eq!(record.relative_residual(), [(1.0, 1.0), (2.0, 0.5)]);
        assert!(!record.converged());
        record.residual.push((3.0, 1e-6));
        assert!(record.converged());
        assert_eq!(
            Record::decode(&Record::default().encode()),
            Some(Record::default())
        );
        let data = record.encode();
        assert_eq!(Record::decode(&data[..data.len() - 1]), None);
        assert_eq!(Record::decode(&[5.0, 1.0]), None);
        assert!(!Record::default().converged());
    }

    #[test]
    fn first_point_excess_is_zero_on_a_line_and_finds_a_raised_first_point() {
        let line = [(0.01, 1.2), (0.03, 1.1), (0.06, 0.95), (0.1, 0.7)];
        assert!(first_point_excess(&line).unwrap().abs() < 1e-12);
        let raised = [(0.01, 1.3), (0.03, 1.1), (0.06, 0.95)];
        assert!((first_point_excess(&raised).unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(first_point_excess(&line[..2]), None);
    }

    #[test]
    fn curve_difference_interpolates_the_run_at_the_reference_points() {
        // The run holds C_p = theta at 0, 1, 2 (unsorted); the reference
        // lies 0.1 above at 0.5 and 0.3 below at 1.5; its point at 3 is
        // outside the run's angles and is left out.
        let run = [(2.0, 2.0), (0.0, 0.0), (1.0, 1.0)];
        let reference = [(0.5, 0.6), (1.5, 1.2), (3.0, 0.0)];
        let (rms, max, n) = curve_difference(&run, &reference).unwrap();
        assert_eq!(n, 2);
        assert!((rms - (0.05f64).sqrt()).abs() < 1e-12, "rms {rms}");
        assert!((max - 0.3).abs() < 1e-12, "max {max}");
        assert_eq!(interpolate(&[(0.0, 1.0), (1.0, 3.0)], 0.0), Some(1.0));
        assert_eq!(interpolate(&[(0.0, 1.0), (1.0, 3.0)], 1.0), Some(3.0));
        assert_eq!(interpolate(&[(0.0, 1.0), (1.0, 3.0)], -0.1), None);
        assert_eq!(curve_difference(&run, &[(5.0, 1.0)]), None);
    }

    /// A lift signal `a(t) sin(2 pi St t)` sampled every 0.01 D/U to
    /// t U/D = 100, with drag `1.35 + 0.02 cos(4 pi St t)`.
    fn signal(strouhal: f64, amplitude: impl Fn(f64) -> f64) -> Vec<(f64, Coefficients)> {
        (0..=10_000)
            .map(|k| {
                let t = 0.01 * k as f64;
                let phase = 2.0 * PI * strouhal * t;
                let c = Coefficients {
                    cd_pressure: 1.0 + 0.02 * (2.0 * phase).cos(),
                    cd_viscous: 0.35,
                    cl: amplitude(t) * phase.sin(),
                };
                (t, c)
            })
            .collect()
    }

    #[test]
    fn shedding_statistics_of_a_saturated_lift_signal() {
        let s = shedding(&signal(0.165, |_| 0.3)).unwrap();
        assert!((s.strouhal / 0.165 - 1.0).abs() < 1e-3, "{s:?}");
        assert!((s.cl_amplitude / 0.3 - 1.0).abs() < 1e-3, "{s:?}");
        assert!((s.cl_rms / (0.3 / 2f64.sqrt()) - 1.0).abs() < 1e-2, "{s:?}");
        assert!((s.mean_cd - 1.35).abs() < 1e-3, "{s:?}");
        assert!((s.mean_cd_viscous - 0.35).abs() < 1e-12, "{s:?}");
        // Upward crossings in t U/D in [50, 100]: k / St for k = 9..=16.
        assert_eq!(s.periods, 7, "{s:?}");
        assert!(s.window.0 >= 50.0 && s.window.1 <= 100.0, "{s:?}");
        assert!(s.saturated(), "{s:?}");
    }

    #[test]
    fn a_growing_lift_signal_is_not_saturated_and_a_ripple_is_no_shedding() {
        let s = shedding(&signal(0.14, |t| 0.01 * (0.03 * t).exp())).unwrap();
        assert!(s.period_amplitudes.1 > 1.5 * s.period_amplitudes.0, "{s:?}");
        assert!(!s.saturated(), "{s:?}");
        assert!(shedding(&signal(0.14, |_| 0.005)).is_none());
    }

    /// A paper-size run of `riemann` with the force `history`.
    fn shedding_run(riemann: RiemannSolver, history: Vec<(f64, Coefficients)>) -> Run {
        Run {
            riemann,
            final_coefficients: history.last().map_or(Coefficients::default(), |h| h.1),
            history,
            residual: Vec::new(),
            cp: Vec::new(),
            other_fit: None,
            stagnation_line: Vec::new(),
            asymmetry: 0.0,
            steps: 0,
            wall: 0.0,
            speed: Vec::new(),
            vorticity: Vec::new(),
            particles: 10800,
            ghosts: 0,
        }
    }

    fn paper_plan() -> Plan {
        Plan {
            n_theta: 120,
            outer_radius: PAPER_OUTER_RADIUS,
            n_rings: None,
            mach: 0.1,
            steps: 0,
            t_end: 100.0,
            area: AreaForm::Strong,
            face_gradient: FaceGradient::Corrected,
            jump_damping: 0.0,
            wall_fit: WallFit::Ghosts,
            wall_ghosts: NoSlipGhosts::Taylor,
            cfl: UNSTEADY_CFL,
            riemann: vec![RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach],
            scheme: Scheme::defaults(SIGMA),
        }
    }

    #[test]
    fn shedding_gates_hold_the_low_mach_flux_and_fail_a_wake_that_does_not_shed() {
        let case = Cylinder { re: 100.0 };
        let gates = |runs: &[Run]| {
            let (mut sections, mut gates) = (Vec::new(), Vec::new());
            shedding_report(&case, &paper_plan(), runs, &mut sections, &mut gates).unwrap();
            (sections, gates)
        };
        // The Rusanov flux sheds 20 % slow: reported, not gated.
        let (sections, shed) = gates(&[
            shedding_run(RiemannSolver::Rusanov, signal(0.1336, |_| 0.2)),
            shedding_run(RiemannSolver::RusanovLowMach, signal(0.165, |_| 0.3)),
        ]);
        assert_eq!(shed.len(), 2, "{shed:?}");
        assert!(
            shed.iter()
                .all(|g| g.passed() && g.name.starts_with("low-Mach")),
            "{shed:?}"
        );
        let text = sections[0].paragraphs.join(" ");
        assert!(
            text.contains("Rusanov, not gated") && text.contains("St -19.2 %"),
            "{text}"
        );
        // A low-Mach wake that does not shed fails both gates; a Rusanov
        // one is reported without a NaN deviation.
        let (sections, steady) = gates(&[
            shedding_run(RiemannSolver::Rusanov, signal(0.165, |_| 0.001)),
            shedding_run(RiemannSolver::RusanovLowMach, signal(0.165, |_| 0.001)),
        ]);
        assert_eq!(steady.len(), 2, "{steady:?}");
        assert!(steady.iter().all(|g| !g.passed()), "{steady:?}");
        let text = sections[0].paragraphs.join(" ");
        assert!(
            text.contains("no shedding period") && !text.contains("NaN"),
            "{text}"
        );
    }
}
