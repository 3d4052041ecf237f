//! Case `walls` (issue #5, DESIGN.md 3): the wall verification before the
//! cylinder. Start-up plane Couette flow and body-force-driven Poiseuille flow
//! between no-slip walls against their analytic series, the steady linear
//! Couette profile, and uniform flow along slip walls, all with the mirror
//! (ghost) particles of `sphmls::boundary`.

use super::common::{self, Scheme};
use crate::convergence::convergence;
use crate::drive::{loop_parameters, Driver, End, Outcome, StepSize};
use crate::harness::{
    fmt_num, Case, CaseReport, Cell, Context, Criterion, Figure, Gate, LinePlot, ParamKind,
    ParamSpec, Plot, Section, Series, Size, SlopeTriangle, Style, Table,
};
use anyhow::bail;
use sphmls::boundary::{NoSlipGhosts, Segment, Wall, WallKind};
use sphmls::diagnostics::l2_norm;
use sphmls::physics::Viscosity;
use sphmls::time::{body_force, VISCOUS_NUMBER};
use sphmls::{
    AreaForm, Cloud, Domain, FaceGradient, IdealGas, Primitive, RiemannSolver, SchemeOptions,
    Simulation, State, Transport,
};
use std::f64::consts::PI;
use std::time::Instant;

/// Couette and Poiseuille channels and a slip-wall free stream.
pub struct Walls;

/// Channel height H, density, reference speed U (Couette wall speed,
/// Poiseuille centre-line speed), and Reynolds number U H / nu.
const HEIGHT: f64 = 1.0;
const RHO: f64 = 1.0;
const SPEED: f64 = 1.0;
const RE: f64 = 10.0;
/// Default Mach number U/c **[choice]**: low enough that the compressible
/// start-up flows match the incompressible series they are compared with.
/// A 1D compressible finite-volume solution of the Couette start-up
/// (1600 cells, the same gas and adiabatic walls) differs from the series at
/// nu t/H² = 0.05 by L2 9.4e-5 U at Mach 0.1 (the viscous heating thins the
/// fluid at the moving wall), 6.3e-6 at 0.05 and 7.2e-7 at 0.025; at Mach
/// 0.1 that floor held the errors at 128 across to 9.3e-5 (Rusanov flux)
/// and 1.0e-4 (low-Mach flux), so the finer orders measured the physics, not
/// the scheme. At 0.025 it is under 4 % of the error at 128 across.
const MACH: f64 = 0.025;
const PRANDTL: f64 = 0.72;
const SIGMA: f64 = 1.5;
const CFL: f64 = 0.4;
/// Default viscous time `T = nu t / H²` of the start-up comparison: well
/// before the steady state (the slowest mode is still exp(-pi² T) = 0.61 of
/// its start).
const T_VISC: f64 = 0.05;
/// Steps of the steady-Couette and slip-wall checks.
const HOLD_STEPS: usize = 100;
/// Particles across the channel of the steady-Couette and slip-wall checks,
/// unless `n` is set.
const HOLD_N: usize = 16;
/// Wall time of the small size with 2 threads (commit 719c58b, reports/, in
/// part next to a paper-size run): the unit of [`Walls::estimated_seconds`].
const SMALL_SECONDS_2_THREADS: f64 = 150.0;

/// Particles across the channel of the start-up runs **[choice]**: from 32
/// up, where the errors are in their asymptotic range. At 8 across only the
/// two middle rows have supports (radius 3 dx) free of ghosts, and the
/// orders of coarser channels are pre-asymptotic: at Mach 0.025, L2 orders of the
/// low-Mach flux over 8, 16, 32, 64, 128 across are 1.51, 1.77, 1.91, 1.92
/// (Couette) and 1.52, 1.71, 1.86, 1.93 (Poiseuille), commit 3d7f1bd with
/// the corrected face gradient.
fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![32, 64],
        Size::Small => vec![32, 64, 128],
        Size::Paper => vec![32, 64, 128, 256],
    }
}

/// What the case runs: resolutions, physics, scheme and fluxes, each
/// overridable (`verify list`).
#[derive(Clone, Debug)]
struct Settings {
    levels: Vec<usize>,
    /// Particles across of the exact-state checks.
    hold_n: usize,
    re: f64,
    mach: f64,
    /// End of the start-up runs in viscous time `nu t / H²`.
    t_visc: f64,
    cfl: f64,
    scheme: Scheme,
    area: AreaForm,
    riemann: Vec<RiemannSolver>,
    /// How the no-slip ghosts continue the velocity.
    ghosts: NoSlipGhosts,
    /// Face gradient of the viscous flux (eq. 17 or corrected).
    face_gradient: FaceGradient,
    /// Odd-even damping of the reconstruction.
    jump_damping: f64,
}

impl Settings {
    fn new(ctx: &Context) -> Self {
        let n = ctx.int("n").map(|n| n as usize);
        Settings {
            levels: n.map_or_else(|| levels(ctx.size), |n| vec![n]),
            hold_n: n.unwrap_or(HOLD_N),
            re: ctx.float("re").unwrap_or(RE),
            mach: ctx.float("mach").unwrap_or(MACH),
            t_visc: ctx.float("t_end").unwrap_or(T_VISC),
            cfl: ctx.float("cfl").unwrap_or(CFL),
            scheme: Scheme::new(ctx, SIGMA),
            area: ctx
                .choice("area")
                .and_then(AreaForm::from_name)
                .unwrap_or(AreaForm::Symmetric),
            riemann: common::riemann_override(ctx).map_or(FLUXES.to_vec(), |r| vec![r]),
            ghosts: common::wall_ghosts_choice(ctx),
            face_gradient: ctx
                .choice("face_gradient")
                .and_then(FaceGradient::from_name)
                .unwrap_or(FaceGradient::Corrected),
            jump_damping: ctx.float("jump_damping").unwrap_or(0.0),
        }
    }

    /// Kinematic viscosity `nu = U H / Re`.
    fn nu(&self) -> f64 {
        SPEED * HEIGHT / self.re
    }

    /// The settings in a run's checkpoint label.
    fn describe(&self) -> String {
        format!(
            "re={} mach={} t_visc={} cfl={} {} area={} face_gradient={} jump_damping={} wall_ghosts={}",
            self.re,
            self.mach,
            self.t_visc,
            self.cfl,
            self.scheme.describe(),
            self.area.name(),
            self.face_gradient.name(),
            self.jump_damping,
            self.ghosts.name()
        )
    }

    /// Particle steps of the whole case: start-up runs to `t_visc` with the
    /// acoustic or viscous step, whichever is smaller (DESIGN.md 2.4), and
    /// the exact-state checks, on the fluid and two ghost layers of 4h.
    fn work(&self) -> f64 {
        let gas = IdealGas::default();
        let cols = columns(self.scheme.sigma) as f64;
        let particles = |n: usize| cols * (n as f64 + 8.0 * self.scheme.sigma);
        let start_up: f64 = self
            .levels
            .iter()
            .map(|&n| {
                let dx = HEIGHT / n as f64;
                let acoustic = self.cfl * dx / (SPEED + SPEED / self.mach);
                let diffusivity = self.nu() * (gas.gamma / PRANDTL).max(1.0);
                let dt = acoustic.min(VISCOUS_NUMBER * dx * dx / diffusivity);
                particles(n) * self.t_visc * HEIGHT * HEIGHT / self.nu() / dt
            })
            .sum();
        2.0 * self.riemann.len() as f64 * start_up
            + 3.0 * HOLD_STEPS as f64 * particles(self.hold_n)
    }
}

/// Columns of the periodic strip: the flow does not depend on x, and the
/// support 2h = 2 sigma dx must stay below half the period (8 at the
/// default sigma).
fn columns(sigma: f64) -> usize {
    8.max((4.0 * sigma).floor() as usize + 1)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Flow {
    Couette,
    Poiseuille,
}

impl Flow {
    fn name(self) -> &'static str {
        match self {
            Flow::Couette => "Couette",
            Flow::Poiseuille => "Poiseuille",
        }
    }

    /// The analytic start-up solution from rest, `s = y/H`, `T = nu t / H²`:
    /// Couette `u = U [s + sum_n 2 (-1)^n / (n pi) sin(n pi s) e^(-n² pi² T)]`,
    /// Poiseuille (`G = 8 nu U / H²`)
    /// `u = 4 U [s (1 - s) - sum_{n odd} 8 / (n pi)³ sin(n pi s) e^(-n² pi² T)]`.
    fn exact(self, y: f64, t_visc: f64) -> f64 {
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

/// The paper's Rusanov flux and the low-Mach correction (DESIGN.md 2.2a).
const FLUXES: [RiemannSolver; 2] = [RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach];

/// The scheme of a channel run with `riemann`, viscous or not.
fn options(set: &Settings, riemann: RiemannSolver, viscous: bool) -> anyhow::Result<SchemeOptions> {
    let viscosity = if viscous {
        Some(Viscosity::constant(RHO * set.nu(), PRANDTL)?)
    } else {
        None
    };
    Ok(SchemeOptions {
        riemann,
        face_gradient: set.face_gradient,
        jump_damping: set.jump_damping,
        viscosity,
        ..set.scheme.options(set.area)
    })
}

/// The readings of the case's runs: the start-up flows and the steady
/// Couette between no-slip walls, the free streams between slip walls and a
/// far field (no no-slip ghost).
fn readings(set: &Settings) -> anyhow::Result<Vec<String>> {
    let mut runs = Vec::new();
    for &riemann in &set.riemann {
        let reading = options(set, riemann, true)?
            .reading()
            .with_walls(set.ghosts);
        runs.push((format!("start-up flows, {}", riemann.label()), reading));
    }
    let rusanov = RiemannSolver::Rusanov;
    let steady = options(set, rusanov, true)?
        .reading()
        .with_walls(set.ghosts);
    runs.push(("steady Couette".to_string(), steady));
    runs.push((
        "slip-wall free streams".to_string(),
        options(set, rusanov, false)?.reading(),
    ));
    Ok(common::reading_lines(runs))
}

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
fn channel_sim(
    set: &Settings,
    n: usize,
    riemann: RiemannSolver,
    viscous: bool,
    walls: impl FnOnce(State<2>) -> [WallKind<2>; 2],
    u: impl Fn(f64) -> f64,
) -> anyhow::Result<Simulation<2>> {
    let gas = IdealGas::default();
    let cloud = strip(n, set.scheme.sigma)?;
    let states = parallel_flow(&cloud, &gas, set.mach, u);
    let [bottom, top] = walls(states[0]);
    let walls = channel(&cloud, bottom, top)?;
    Ok(Simulation::with_walls(
        cloud,
        states,
        options(set, riemann, viscous)?,
        Transport::Eulerian,
        walls,
    )?)
}

/// The run `stem` of `sim` through the driver, to `end`: `advance` takes its
/// steps. A blown-up state stops the case with its error.
fn drive(
    ctx: &Context,
    set: &Settings,
    stem: &str,
    sim: &mut Simulation<2>,
    end: End,
) -> anyhow::Result<()> {
    let label = format!("walls {stem} {}", set.describe());
    let (mut driver, _) = Driver::start(ctx, "walls", stem, label, sim, end)?;
    let outcome = match end {
        End::Time(t) => driver.advance(sim, t, set.cfl, &Vec::new)?,
        End::Steps(steps) => driver.advance_steps(sim, steps, StepSize::Cfl(set.cfl), &Vec::new)?,
    };
    if let Outcome::BlewUp(e) = outcome {
        bail!("walls {stem}: {e}");
    }
    driver.finish(sim, &[])
}

/// The start-up runs of one flow: per Riemann solver, one run per level.
type FlowRuns = Vec<(RiemannSolver, Vec<Run>)>;

/// One start-up run.
struct Run {
    n: usize,
    l2: f64,
    max: f64,
    ghosts: usize,
    steps: usize,
    wall: f64,
    /// (y, u) of the particles of the first column.
    profile: Vec<(f64, f64)>,
}

fn start_up(
    flow: Flow,
    riemann: RiemannSolver,
    n: usize,
    set: &Settings,
    ctx: &Context,
) -> anyhow::Result<Run> {
    let top = match flow {
        Flow::Couette => SPEED,
        Flow::Poiseuille => 0.0,
    };
    let walls = |_| {
        [
            WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts: set.ghosts,
            },
            WallKind::NoSlip {
                velocity: [top, 0.0],
                ghosts: set.ghosts,
            },
        ]
    };
    let mut sim = channel_sim(set, n, riemann, true, walls, |_| 0.0)?;
    if flow == Flow::Poiseuille {
        sim.source = Some(body_force([
            8.0 * set.nu() * SPEED / (HEIGHT * HEIGHT),
            0.0,
        ]));
    }
    let clock = Instant::now();
    let stem = format!("{}-{}-{n}", flow.name().to_lowercase(), riemann.name());
    let t_end = set.t_visc * HEIGHT * HEIGHT / set.nu();
    drive(ctx, set, &stem, &mut sim, End::Time(t_end))?;
    let errors: Vec<f64> = sim
        .fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .map(|(u, x)| (u.mom[0] / u.rho - flow.exact(x[1], set.t_visc)) / SPEED)
        .collect();
    let x0 = sim.cloud.x[0][0];
    let profile = sim
        .fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .filter(|(_, x)| x[0] == x0)
        .map(|(u, x)| (x[1], u.mom[0] / u.rho))
        .collect();
    Ok(Run {
        n,
        l2: l2_norm(errors.iter().copied()),
        max: errors.iter().fold(0.0f64, |m, e| m.max(e.abs())),
        ghosts: sim.boundary().map_or(0, |b| b.ghosts().len()),
        steps: sim.steps,
        wall: clock.elapsed().as_secs_f64(),
        profile,
    })
}

/// The steady Couette profile `u = U y / H` after [`HOLD_STEPS`] steps: the
/// largest deviation of u and of v, relative to U.
fn steady_couette(set: &Settings, ctx: &Context) -> anyhow::Result<(f64, f64)> {
    let n = set.hold_n;
    let walls = |_| {
        [
            WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts: set.ghosts,
            },
            WallKind::NoSlip {
                velocity: [SPEED, 0.0],
                ghosts: set.ghosts,
            },
        ]
    };
    let mut sim = channel_sim(set, n, RiemannSolver::Rusanov, true, walls, |y| {
        SPEED * y / HEIGHT
    })?;
    let stem = format!("steady-couette-{n}");
    drive(ctx, set, &stem, &mut sim, End::Steps(HOLD_STEPS))?;
    let mut du: f64 = 0.0;
    let mut dv: f64 = 0.0;
    for (u, x) in sim.fluid_states().iter().zip(&sim.cloud.x) {
        du = du.max((u.mom[0] / u.rho - SPEED * x[1] / HEIGHT).abs() / SPEED);
        dv = dv.max((u.mom[1] / u.rho).abs() / SPEED);
    }
    Ok((du, dv))
}

/// Uniform inviscid flow `u = (U, 0)` between slip walls (bottom) and a slip
/// wall or far field (top): the largest relative change of any component.
fn uniform_slip(set: &Settings, far_field: bool, ctx: &Context) -> anyhow::Result<f64> {
    let n = set.hold_n;
    let walls = |state| {
        let top = if far_field {
            WallKind::FarField { state }
        } else {
            WallKind::Slip
        };
        [WallKind::Slip, top]
    };
    let mut sim = channel_sim(set, n, RiemannSolver::Rusanov, false, walls, |_| SPEED)?;
    let start = sim.fluid_states().to_vec();
    let stem = format!("slip-{}{n}", if far_field { "far-field-" } else { "" });
    drive(ctx, set, &stem, &mut sim, End::Steps(HOLD_STEPS))?;
    let mut worst: f64 = 0.0;
    for (u, e) in sim.fluid_states().iter().zip(&start) {
        let scale = [RHO, SPEED, SPEED, e.energy];
        for ((a, b), s) in u.to_vec().into_iter().zip(e.to_vec()).zip(scale) {
            worst = worst.max((a - b).abs() / s);
        }
    }
    Ok(worst)
}

impl Case for Walls {
    fn name(&self) -> &'static str {
        "walls"
    }

    fn title(&self) -> &'static str {
        "Walls by mirror particles: Couette, Poiseuille and slip-wall free stream"
    }

    fn paper_section(&self) -> &'static str {
        "beyond the paper (issue #5, DESIGN.md 3), before Sections 4.4-4.5"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| n.to_string()).collect();
        format!(
            "Couette and Poiseuille start-up to nu t/H² = {T_VISC} at {} particles across; \
             steady Couette and slip-wall free stream for {HOLD_STEPS} steps",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![
            common::resolution(
                HOLD_N as i64,
                1024,
                "run only this resolution, particles across the channel (also of the exact-state checks)",
            ),
            common::sigma(SIGMA),
            common::degree(),
            common::reconstruction(),
            common::area("area-vector form (DESIGN.md 2.2b)", None),
            common::reynolds(RE, "Reynolds number U H / nu"),
            common::mach(MACH, "Mach number U / c (sets the pressure)"),
            ParamSpec {
                name: "t_end",
                help: "end of the start-up runs in viscous time nu t / H² (t = 0.5 at Re = 10)",
                kind: ParamKind::Float {
                    default: T_VISC,
                    min: 1e-6,
                    max: 100.0,
                },
                unset: None,
            },
            common::cfl(CFL),
            common::riemann(),
            common::wall_ghosts(),
            common::face_gradient("corrected"),
            common::jump_damping(0.0),
        ];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        let set = Settings::new(ctx);
        // The ghosts must complete every support and the no-slip ghosts' fits
        // be buildable: try the coarsest channel, slip and no-slip walls.
        let n = set
            .levels
            .iter()
            .copied()
            .chain([set.hold_n])
            .min()
            .unwrap_or(HOLD_N);
        set.scheme.check_sigma(|scheme| {
            scheme.lattices_2d()?;
            let set = Settings {
                scheme: *scheme,
                ..set.clone()
            };
            let no_slip = WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts: set.ghosts,
            };
            let walls = |_| [WallKind::Slip, no_slip];
            channel_sim(&set, n, RiemannSolver::Rusanov, true, walls, |_| SPEED).map(|_| ())
        })
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let small = Settings::new(&Context {
            overrides: Default::default(),
            size: Size::Small,
            ..ctx.clone()
        });
        let scale = Settings::new(ctx).work() / small.work();
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let set = Settings::new(ctx);
        let mut runs = Vec::new();
        for flow in [Flow::Couette, Flow::Poiseuille] {
            let mut variants = Vec::new();
            for &riemann in &set.riemann {
                let r = set
                    .levels
                    .iter()
                    .map(|&n| start_up(flow, riemann, n, &set, ctx))
                    .collect::<anyhow::Result<Vec<_>>>()?;
                variants.push((riemann, r));
            }
            runs.push((flow, variants));
        }
        let steady = steady_couette(&set, ctx)?;
        let slip = [
            uniform_slip(&set, false, ctx)?,
            uniform_slip(&set, true, ctx)?,
        ];
        build_report(&set, &runs, steady, slip)
    }
}

fn build_report(
    set: &Settings,
    runs: &[(Flow, FlowRuns)],
    steady: (f64, f64),
    slip: [f64; 2],
) -> anyhow::Result<CaseReport> {
    let readings = readings(set)?;
    let levels = &set.levels;
    let hold_n = set.hold_n;
    let t_visc = fmt_num(set.t_visc);
    let mut gates = Vec::new();
    let mut sections = Vec::new();
    let h: Vec<f64> = levels.iter().map(|&n| HEIGHT / n as f64).collect();
    let mut error_series = Vec::new();
    for (flow, variants) in runs {
        let mut tables = Vec::new();
        for (riemann, rs) in variants {
            let label = format!("{}, {}", flow.name(), riemann.label());
            let l2: Vec<f64> = rs.iter().map(|r| r.l2).collect();
            let max: Vec<f64> = rs.iter().map(|r| r.max).collect();
            let c = convergence(&h, &l2, levels.len());
            let cm = convergence(&h, &max, levels.len());
            if levels.len() >= 2 {
                gates.push(Gate::new(
                    format!("{label}: fitted order of the L2 velocity error"),
                    c.fitted,
                    Criterion::AtLeast(1.8),
                ));
            }
            if levels.len() > 2 {
                gates.push(Gate::new(
                    format!("{label}: order of the L2 velocity error, finest pair"),
                    c.eoc.last().copied().unwrap_or(f64::NAN),
                    Criterion::AtLeast(1.8),
                ));
            }
            let rows = rs
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    let order = |v: &[f64]| if k == 0 { f64::NAN } else { v[k - 1] };
                    vec![
                        Cell::Int(r.n as i64),
                        Cell::Sci(r.l2),
                        Cell::Fixed(order(&c.eoc), 2),
                        Cell::Sci(r.max),
                        Cell::Fixed(order(&cm.eoc), 2),
                        Cell::Int(r.ghosts as i64),
                        Cell::Int(r.steps as i64),
                        Cell::Fixed(r.wall, 2),
                    ]
                })
                .collect();
            tables.push(Table {
            name: format!("{}-{}-errors", flow.name().to_lowercase(), riemann.name()),
            caption: format!(
                "{label}: velocity error relative to U at nu t/H² = {t_visc} against the start-up series, \
                 with its order per refinement (fitted over all levels: L2 {:.2}, max {:.2}); ghosts, steps and wall seconds.",
                c.fitted,
                cm.fitted
            ),
            columns: ["n across", "L2 error", "L2 order", "max error", "max order", "ghosts", "steps", "wall s"]
                .map(String::from)
                .to_vec(),
            rows,
        });
            error_series.push(Series {
                label: format!("{label} L2"),
                points: h.iter().copied().zip(l2.iter().copied()).collect(),
                style: Style::LineMarkers,
            });
            error_series.push(Series {
                label: format!("{label} max"),
                points: h.iter().copied().zip(max.iter().copied()).collect(),
                style: Style::DashedLine,
            });
        }
        // The profiles of the first flux (Rusanov unless `riemann` is set).
        let (shown, rs) = &variants[0];
        let finest = rs.last().expect("at least one level");
        let exact = Series {
            label: "analytic".into(),
            points: (0..=200)
                .map(|k| {
                    let y = HEIGHT * k as f64 / 200.0;
                    (flow.exact(y, set.t_visc), y)
                })
                .collect(),
            style: Style::Line,
        };
        let steady_curve = Series {
            label: "steady".into(),
            points: (0..=200)
                .map(|k| {
                    let y = HEIGHT * k as f64 / 200.0;
                    (flow.exact(y, f64::INFINITY), y)
                })
                .collect(),
            style: Style::DashedLine,
        };
        let coarse = &rs[0];
        let particles = |r: &Run| Series {
            label: format!("SPH-MLS n = {}", r.n),
            points: r.profile.iter().map(|&(y, u)| (u, y)).collect(),
            style: Style::Markers,
        };
        let mut series = vec![exact, steady_curve, particles(finest)];
        if rs.len() > 1 {
            series.push(particles(coarse));
        }
        sections.push(Section {
            heading: format!("{} start-up flow", flow.name()),
            paragraphs: vec![match flow {
                Flow::Couette => "From rest, the top wall set moving at U at t = 0, the bottom wall at rest: \
                    u = U [s + sum_n 2 (-1)^n / (n pi) sin(n pi s) exp(-n² pi² T)], s = y/H, T = nu t/H². \
                    The impulsive start is a jump in the ghost velocities at t = 0."
                    .into(),
                Flow::Poiseuille => "From rest between walls at rest, driven by the body force G = 8 nu U/H² per unit \
                    mass (the solver's `body_force` source): u = 4U [s (1 - s) - sum_{n odd} 8/(n pi)³ sin(n pi s) exp(-n² pi² T)]; \
                    its steady state is u = G y (H - y)/(2 nu)."
                    .into(),
            }],
            tables,
            figures: vec![Figure {
                name: format!("{}-profile", flow.name().to_lowercase()),
                caption: format!(
                    "{}: u across the channel at nu t/H² = {t_visc} (one column of particles, {}) against \
                     the start-up series, and the steady profile (dashed).",
                    flow.name(),
                    shown.label()
                ),
                plot: Plot::Lines(LinePlot {
                    title: format!("{} profile, nu t/H² = {t_visc}", flow.name()),
                    x_label: "u / U".into(),
                    y_label: "y / H".into(),
                    log_x: false,
                    log_y: false,
                    series,
                    slope_triangles: Vec::new(),
                }),
            }],
        });
    }
    sections.push(Section {
        heading: "Convergence".into(),
        paragraphs: vec![
            "Errors of both flows against the particle spacing dx = H/n, on uniform lattices. The Rusanov \
             dissipation scales with the sound speed (DESIGN.md 2.2a): halving the Mach number to 0.05 \
             doubled the Rusanov errors in a side run, so at these resolutions they are dominated by the flux \
             dissipation, which converges faster than the second-order viscous discretisation; the low-Mach rows \
             show the latter more directly."
                .into(),
        ]
        .into_iter()
        .chain((levels.len() < 2).then(|| {
            "A single resolution ran (`n` is set), so no order is measured or gated.".to_string()
        }))
        .collect(),
        tables: Vec::new(),
        figures: vec![Figure {
            name: "convergence".into(),
            caption: "Velocity errors relative to U against dx/H (L2 solid, max dashed).".into(),
            plot: Plot::Lines(LinePlot {
                title: "wall flows: velocity error".into(),
                x_label: "dx / H".into(),
                y_label: "error / U".into(),
                log_x: true,
                log_y: true,
                series: error_series,
                slope_triangles: vec![SlopeTriangle {
                    order: 2.0,
                    label: "2".into(),
                }],
            }),
        }],
    });
    gates.push(Gate::new(
        format!("steady Couette: max |u - U y/H| / U after {HOLD_STEPS} steps"),
        steady.0,
        Criterion::AtMost(1e-12),
    ));
    gates.push(Gate::new(
        format!("steady Couette: max |v| / U after {HOLD_STEPS} steps"),
        steady.1,
        Criterion::AtMost(1e-12),
    ));
    gates.push(Gate::new(
        "uniform flow between slip walls: max relative change",
        slip[0],
        Criterion::AtMost(1e-12),
    ));
    gates.push(Gate::new(
        "uniform flow, slip wall and far field: max relative change",
        slip[1],
        Criterion::AtMost(1e-12),
    ));
    sections.push(Section {
        heading: "Exact states".into(),
        paragraphs: vec![format!(
            "At n = {hold_n} across, {HOLD_STEPS} steps. The linear Couette profile and its odd continuation into \
             the ghosts are reproduced exactly by the quadratic fits, and the adiabatic walls heat the fluid uniformly, \
             so u = U y/H stays an exact solution: max |u - U y/H| / U = {:.2e}, max |v| / U = {:.2e}. \
             A uniform inviscid stream along slip walls (normal velocity reversed in the ghosts) changes by at most \
             {:.2e} (relative, any component) between two slip walls, and {:.2e} with a far field on top.",
            steady.0, steady.1, slip[0], slip[1]
        )],
        tables: Vec::new(),
        figures: Vec::new(),
    });
    Ok(CaseReport {
        setup: vec![
            format!(
                "Channel of height H = {HEIGHT} between walls at y = 0 and y = H, periodic in x over {} columns \
                 (the flow does not depend on x); cell-centred lattices of n = {} particles across.",
                columns(set.scheme.sigma),
                levels.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
            ),
            format!(
                "rho = {RHO}, U = {SPEED}, Mach U/c = {}, Re = U H / nu = {}, Pr = {PRANDTL}, gamma = 1.4, constant viscosity.",
                fmt_num(set.mach),
                fmt_num(set.re)
            ),
            format!(
                "Eulerian, basis degree {}, cubic spline, sigma = {}, {} area, {} reconstruction, {} face \
                 gradient of the viscous flux, odd-even damping alpha = {}, SSP-RK3 with CFL = {} and the \
                 viscous limit; the start-up flows with the {} flux, the exact-state checks with the Rusanov one.",
                set.scheme.degree,
                fmt_num(set.scheme.sigma),
                set.area.name(),
                set.scheme.reconstruction.name(),
                set.face_gradient.name(),
                fmt_num(set.jump_damping),
                fmt_num(set.cfl),
                set.riemann
                    .iter()
                    .map(|r| r.label())
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
            "Walls: mirror (ghost) particles of every fluid particle within 4h of a wall (two supports), \
             same volume and h; no-slip adiabatic u_g = 2 u_wall - u_m (plus the Taylor term, see the choices) with rho, p, T even; slip: normal velocity reversed; \
             far field: the free-stream state. Ghost states refreshed before every Runge-Kutta stage, never updated."
                .into(),
        ]
        .into_iter()
        .chain(readings)
        .collect(),
        choices: vec![
            "Mirror particles for walls (DESIGN.md 3 [choice]; the paper gives no wall formula).".into(),
            common::wall_ghosts_text(set.ghosts),
            format!(
                "Mach {} [choice]: the compressible runs are compared with the incompressible analytic \
                 solutions, which the viscous heating of the adiabatic walls perturbs (the heated fluid at the \
                 moving wall is thinner, so nu is larger there). A 1D compressible finite-volume solution of the \
                 Couette start-up (verify/scripts/couette_compressible_1d.py, 1600 cells) differs from the series \
                 at nu t/H² = 0.05 by L2 9.4e-5 U at Mach 0.1, 6.3e-6 at 0.05 and 7.2e-7 at 0.025. At Mach 0.1 \
                 (the default of reports of commit 3d7f1bd and earlier) that floor held the errors at 128 across \
                 to 9.3e-5 (Rusanov) and 1.0e-4 (low-Mach Rusanov), so the finest orders measured the physics: 0.42 \
                 for the low-Mach flux between 64 and 128. Against the 1D compressible solution the same runs \
                 (Taylor ghosts, low-Mach flux, fits' face gradient) converge at 1.95 and 1.98 over 32, 64, 128 \
                 across. Resolutions from 32 across: at 8 and 16 the orders are pre-asymptotic (Mach 0.025, \
                 low-Mach flux, L2 orders over 8, 16, 32, 64, 128: Couette 1.51, 1.77, 1.91, 1.92, Poiseuille \
                 1.52, 1.71, 1.86, 1.93). The low-Mach correction is the Thornber one of DESIGN.md 2.2a.",
                fmt_num(set.mach)
            ),
            format!(
                "Face gradient of the viscous flux: {} (`--set face_gradient=fit|corrected`; `fit` is eq. 17, \
                 `corrected` our fix that the cylinders also use). With the fits' gradients the Taylor ghosts let \
                 an odd-even mode grow at the walls with the Rusanov flux on fine channels at low Mach: at 128 \
                 across and Mach 0.05 the Couette L2 error rose to 7.4e-4 (1.7e-4 at 64), a sawtooth of 5e-3 \
                 at the first particles, and at Mach 0.025 the run stopped at step 6498 with a negative \
                 pressure next to the moving wall. The corrected face gradient (1.6e-5 at 128 across, Mach \
                 0.05), or the odd-even damping of the reconstruction alone (`--set jump_damping=0.5`, 1.3e-5), \
                 removes it; the odd ghosts with the fits' gradients stayed stable to 128 across. The default \
                 has no odd-even damping (alpha = {}): at low Mach its dissipation scales with the sound speed.",
                set.face_gradient.name(),
                fmt_num(set.jump_damping)
            ),
            "On jittered clouds the viscous scheme grows a slow mode even without walls (periodic shear wave, \
             +-0.2 dx, both area forms): this case stays on lattices; the cylinder's polar cloud is smooth, not jittered."
                .into(),
        ],
        sections,
        gates,
    })
}
