//! Case `tgv-2d` (Section 4.3, Figs. 12-13): the viscous Taylor-Green vortex
//! at Re = 100, Eulerian and Lagrangian with particle shifting, with the
//! paper's Rusanov flux and the low-Mach correction (DESIGN.md 2.2a).

use super::common::{self, Scheme};
use crate::convergence::convergence;
use crate::drive::{loop_parameters, Driver, End, Outcome};
use crate::harness::{
    Case, CaseReport, Cell, Context, Criterion, FieldPlot, Figure, Gate, LinePlot, ParamKind,
    ParamSpec, Plot, Section, Series, Size, Style, Table,
};
use sphmls::physics::Viscosity;
use sphmls::{
    AreaForm, Cloud, Domain, IdealGas, Primitive, RiemannSolver, SchemeOptions, Simulation,
    Transport,
};
use std::f64::consts::PI;
use std::time::Instant;

/// The 2D Taylor-Green vortex of the paper.
pub struct TaylorGreen2d;

const RE: f64 = 100.0;
const MACH: f64 = 0.1;
const U0: f64 = 1.0;
const RHO0: f64 = 1.0;
const PRANDTL: f64 = 0.72;
const SIGMA: f64 = 1.5;
const CFL: f64 = 0.4;
/// Particle-shifting coefficient C of DESIGN.md 2.3: the smallest of 0.1,
/// 0.15 and 0.2 for which the low-Mach Lagrangian kinetic-energy error at
/// t = 1 falls from 25² to 50² (see the choices of the report).
const SHIFT: f64 = 0.2;
/// Interval of the sampled time series.
const SAMPLE: f64 = 0.02;

/// What the case runs: the size's resolutions and end time, the physical and
/// scheme settings, and which variants (`None`: all), each overridable.
struct Plan {
    levels: Vec<usize>,
    t_end: f64,
    re: f64,
    mach: f64,
    cfl: f64,
    shift: f64,
    scheme: Scheme,
    lagrangian: Option<bool>,
    riemann: Option<RiemannSolver>,
}

/// Resolutions and end time of a size.
fn size_plan(size: Size) -> (Vec<usize>, f64) {
    match size {
        Size::Quick => (vec![20], 0.2),
        // t = 1 carries the acceptance checks; t = 2 is run at the paper size.
        Size::Small => (vec![25, 50], 1.0),
        Size::Paper => (vec![25, 50, 100], 2.0),
    }
}

impl Plan {
    fn new(ctx: &Context) -> Self {
        let (levels, t_end) = size_plan(ctx.size);
        Plan {
            levels: ctx.int("n").map_or(levels, |n| vec![n as usize]),
            t_end: ctx.float("t_end").unwrap_or(t_end),
            re: ctx.float("re").unwrap_or(RE),
            mach: ctx.float("mach").unwrap_or(MACH),
            cfl: ctx.float("cfl").unwrap_or(CFL),
            shift: ctx.float("shift").unwrap_or(SHIFT),
            scheme: Scheme::new(ctx, SIGMA),
            lagrangian: ctx.choice("ale").map(|a| a == "lagrangian-shifting"),
            riemann: common::riemann_override(ctx),
        }
    }

    /// Whether the physics and scheme are the defaults the gates were set for.
    fn is_default(&self) -> bool {
        self.re == RE
            && self.mach == MACH
            && self.cfl == CFL
            && self.shift == SHIFT
            && self.scheme.is_default(SIGMA)
    }

    fn runs(&self, v: &Variant) -> bool {
        self.lagrangian.is_none_or(|l| l == v.lagrangian)
            && self.riemann.is_none_or(|r| r == v.riemann)
    }
}

/// The resolution the figures and the acceptance gates use (the paper's 50²).
fn main_level(levels: &[usize]) -> usize {
    if levels.contains(&50) {
        50
    } else {
        *levels.last().unwrap_or(&0)
    }
}

fn p0(mach: f64) -> f64 {
    let c0 = U0 / mach;
    RHO0 * c0 * c0 / IdealGas::default().gamma
}

fn initial(x: &[f64; 2], mach: f64) -> Primitive<2> {
    let (kx, ky) = (2.0 * PI * x[0], 2.0 * PI * x[1]);
    Primitive {
        rho: RHO0,
        u: [U0 * kx.sin() * ky.cos(), -U0 * kx.cos() * ky.sin()],
        p: p0(mach) + RHO0 * U0 * U0 * ((2.0 * kx).cos() + (2.0 * ky).cos()) / 4.0,
    }
}

/// Exact decay of the maximum speed and of the kinetic energy at Reynolds number re.
fn exact_speed(t: f64, re: f64) -> f64 {
    (-8.0 * PI * PI * t / re).exp()
}
fn exact_energy(t: f64, re: f64) -> f64 {
    (-16.0 * PI * PI * t / re).exp()
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Variant {
    lagrangian: bool,
    riemann: RiemannSolver,
}

impl Variant {
    fn label(&self) -> String {
        format!(
            "{} {}",
            if self.lagrangian {
                "Lagrangian+shifting"
            } else {
                "Eulerian"
            },
            self.riemann.label()
        )
    }

    /// The scheme of this variant: the plan's, with its flux and the viscosity of Re.
    fn options(&self, plan: &Plan) -> anyhow::Result<SchemeOptions> {
        Ok(SchemeOptions {
            riemann: self.riemann,
            viscosity: Some(Viscosity::constant(RHO0 * U0 / plan.re, PRANDTL)?),
            ..plan.scheme.options(AreaForm::Symmetric)
        })
    }
    fn stem(&self) -> String {
        format!(
            "{}-{}",
            if self.lagrangian {
                "lagrangian"
            } else {
                "eulerian"
            },
            self.riemann.name()
        )
    }
}

fn variants() -> Vec<Variant> {
    let mut v = Vec::new();
    for lagrangian in [false, true] {
        for riemann in [RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach] {
            v.push(Variant {
                lagrangian,
                riemann,
            });
        }
    }
    v
}

/// One sample of the time series.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    max_speed: f64,
    energy: f64,
    /// Minimum neighbour distance over the mean spacing.
    min_distance: f64,
}

/// A |u| map: its time and (x, y, |u|) per particle.
type Map = (f64, Vec<(f64, f64, f64)>);

struct Run {
    n: usize,
    re: f64,
    samples: Vec<Sample>,
    /// |u| maps with particle positions at t = 0, 1, 2 (those reached).
    maps: Vec<Map>,
    wall: f64,
    steps: usize,
}

impl Run {
    /// Relative error of the normalised kinetic energy at time t (the sample nearest t).
    fn energy_error(&self, t: f64) -> f64 {
        self.at(t)
            .map_or(f64::NAN, |s| s.energy / exact_energy(s.t, self.re) - 1.0)
    }
    fn speed_error(&self, t: f64) -> f64 {
        self.at(t)
            .map_or(f64::NAN, |s| s.max_speed / exact_speed(s.t, self.re) - 1.0)
    }
    fn at(&self, t: f64) -> Option<&Sample> {
        self.samples.iter().find(|s| (s.t - t).abs() < 1e-9)
    }
    fn min_distance(&self) -> f64 {
        self.samples
            .iter()
            .map(|s| s.min_distance)
            .fold(f64::INFINITY, f64::min)
    }
}

fn sample(sim: &Simulation<2>, e0: f64) -> Sample {
    let gas = sim.options.gas;
    let mut energy = 0.0;
    let mut volume = 0.0;
    let mut max_speed: f64 = 0.0;
    for (u, v) in sim.states.iter().zip(&sim.cloud.volume) {
        let p = gas.primitive(u);
        let s2 = p.u[0] * p.u[0] + p.u[1] * p.u[1];
        energy += v * 0.5 * p.rho * s2;
        volume += v;
        max_speed = max_speed.max(s2.sqrt());
    }
    let nb = &sim.geometry().neighbours;
    let mean_spacing = (volume / sim.cloud.len() as f64).sqrt();
    let mut min_d = f64::INFINITY;
    for i in 0..sim.cloud.len() {
        for (&j, s) in nb.of(i).iter().zip(nb.separations(i)) {
            if j as usize != i {
                min_d = min_d.min((s[0] * s[0] + s[1] * s[1]).sqrt());
            }
        }
    }
    Sample {
        t: sim.time,
        max_speed: max_speed / U0,
        energy: energy / volume / e0.max(f64::MIN_POSITIVE),
        min_distance: min_d / mean_spacing,
    }
}

fn speed_map(sim: &Simulation<2>) -> Vec<(f64, f64, f64)> {
    sim.cloud
        .x
        .iter()
        .zip(&sim.states)
        .map(|(x, u)| {
            (
                x[0],
                x[1],
                (u.mom[0].powi(2) + u.mom[1].powi(2)).sqrt() / u.rho,
            )
        })
        .collect()
}

/// The samples, the sample counter and the maps of a run, as checkpoint data.
fn encode(k: usize, samples: &[Sample], maps: &[Map]) -> Vec<f64> {
    let mut data = vec![k as f64, samples.len() as f64];
    for s in samples {
        data.extend([s.t, s.max_speed, s.energy, s.min_distance]);
    }
    data.push(maps.len() as f64);
    for (t, points) in maps {
        data.extend([*t, points.len() as f64]);
        data.extend(points.iter().flat_map(|&(x, y, v)| [x, y, v]));
    }
    data
}

/// The inverse of [`encode`]; `None` if the data do not have its layout.
fn decode(data: &[f64]) -> Option<(usize, Vec<Sample>, Vec<Map>)> {
    let mut it = data.iter().copied();
    let mut next = || it.next();
    let k = next()? as usize;
    let samples = (0..next()? as usize)
        .map(|_| {
            Some(Sample {
                t: next()?,
                max_speed: next()?,
                energy: next()?,
                min_distance: next()?,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    let maps = (0..next()? as usize)
        .map(|_| {
            let t = next()?;
            let points = (0..next()? as usize)
                .map(|_| Some((next()?, next()?, next()?)))
                .collect::<Option<Vec<_>>>()?;
            Some((t, points))
        })
        .collect::<Option<Vec<_>>>()?;
    next().is_none().then_some((k, samples, maps))
}

fn run_one(variant: Variant, n: usize, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let gas = IdealGas::default();
    let domain = Domain::periodic([0.0, 0.0], [1.0, 1.0])?;
    let cloud = Cloud::lattice(domain, [n, n], plan.scheme.sigma)?;
    let states = cloud
        .x
        .iter()
        .map(|x| gas.conservative(&initial(x, plan.mach)))
        .collect();
    let options = variant.options(plan)?;
    let transport = if variant.lagrangian {
        Transport::Shifted {
            coefficient: plan.shift,
        }
    } else {
        Transport::Eulerian
    };
    let mut sim = Simulation::new(cloud, states, options, transport)?;
    let e0 = {
        let s = sample(&sim, 1.0);
        s.energy
    };
    let mut samples = vec![sample(&sim, e0)];
    let mut maps = vec![(0.0, speed_map(&sim))];
    let mut k = 1;
    let stem = format!("{}-{n}", variant.stem());
    let label = format!(
        "tgv-2d {stem} re={} mach={} cfl={} shift={} {} t_end={}",
        plan.re,
        plan.mach,
        plan.cfl,
        plan.shift,
        plan.scheme.describe(),
        plan.t_end
    );
    let (mut driver, saved) =
        Driver::start(ctx, "tgv-2d", &stem, label, &mut sim, End::Time(plan.t_end))?;
    if let Some(data) = saved {
        (k, samples, maps) = decode(&data).ok_or_else(|| {
            anyhow::anyhow!("tgv-2d {stem}: the checkpoint's time series is damaged")
        })?;
    }
    let clock = Instant::now();
    while sim.time < plan.t_end * (1.0 - 1e-12) {
        let target = (k as f64 * SAMPLE).min(plan.t_end);
        let outcome = driver.advance(&mut sim, target, plan.cfl, &|| encode(k, &samples, &maps))?;
        if let Outcome::BlewUp(e) = outcome {
            anyhow::bail!("tgv-2d {} at {n}²: {e}", variant.label());
        }
        samples.push(Sample {
            t: target,
            ..sample(&sim, e0)
        });
        if (target - target.round()).abs() < 1e-9 && target > 0.0 {
            maps.push((target.round(), speed_map(&sim)));
        }
        k += 1;
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &encode(k, &samples, &maps))?;
    Ok(Run {
        n,
        re: plan.re,
        samples,
        maps,
        wall: earlier_wall + clock.elapsed().as_secs_f64(),
        steps: sim.steps,
    })
}

impl Case for TaylorGreen2d {
    fn name(&self) -> &'static str {
        "tgv-2d"
    }

    fn title(&self) -> &'static str {
        "2D viscous Taylor-Green vortex, Re = 100"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.3, Figs. 12-13"
    }

    fn describe_size(&self, size: Size) -> String {
        let (levels, t_end) = size_plan(size);
        let l: Vec<String> = levels.iter().map(|n| format!("{n}²")).collect();
        format!(
            "N = {}, t = 0..{t_end}; Eulerian and Lagrangian+shifting, Rusanov and low-Mach Rusanov",
            l.join(", "),
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![
            common::resolution(50, 1024, "run only this resolution, particles per axis"),
            common::sigma(SIGMA),
            common::degree(),
            common::reconstruction(),
            common::jump_damping(0.0),
            common::jump_residual(),
            common::reynolds(RE, "Reynolds number rho0 U L / mu"),
            common::mach(MACH, "Mach number U / c0 (sets the background pressure p0)"),
            ParamSpec {
                name: "ale",
                help: "run only the Eulerian or the Lagrangian+shifting variants",
                kind: ParamKind::Choice {
                    default: "eulerian",
                    options: &["eulerian", "lagrangian-shifting"],
                },
                unset: Some("both"),
            },
            ParamSpec {
                name: "shift",
                help: "particle-shifting coefficient C of the Lagrangian variants (DESIGN.md 2.3)",
                kind: ParamKind::Float {
                    default: SHIFT,
                    min: 0.0,
                    max: 1.0,
                },
                unset: None,
            },
            common::riemann(),
            common::cfl(CFL),
            common::t_end(
                1.0,
                Some("the end time of the size (quick 0.2, small 1, paper 2)"),
            ),
        ];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        Plan::new(ctx).scheme.check_neighbours()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let plan = Plan::new(ctx);
        // Steps are set by the sound speed U / Mach: dt ~ CFL dx Mach / U.
        // Cost of a particle step in thread-seconds, taken from the vortex
        // case's inviscid ones plus half for the viscous fluxes: Eulerian
        // ~1.5e-5, Lagrangian+shifting ~6e-5; two variants of each.
        let work: f64 = plan
            .levels
            .iter()
            .map(|&n| {
                let n = n as f64;
                n * n * plan.t_end * n * (1.0 + plan.mach) / (plan.cfl * plan.mach)
            })
            .sum();
        Some(work * 2.0 * (1.5e-5 + 6e-5) / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(ctx);
        let mut runs: Vec<(Variant, Vec<Run>)> = Vec::new();
        for v in variants().into_iter().filter(|v| plan.runs(v)) {
            let r = plan
                .levels
                .iter()
                .map(|&n| run_one(v, n, &plan, ctx))
                .collect::<anyhow::Result<Vec<_>>>()?;
            runs.push((v, r));
        }
        build_report(&plan, &runs, ctx)
    }
}

fn build_report(
    plan: &Plan,
    runs: &[(Variant, Vec<Run>)],
    ctx: &Context,
) -> anyhow::Result<CaseReport> {
    let main = main_level(&plan.levels);
    let readings = common::reading_lines(
        runs.iter()
            .map(|(v, _)| Ok((v.label(), v.options(plan)?.reading())))
            .collect::<anyhow::Result<Vec<_>>>()?,
    );
    let rusanov_reading = Variant {
        lagrangian: false,
        riemann: RiemannSolver::Rusanov,
    }
    .options(plan)?
    .reading();
    let check_times: Vec<f64> = [1.0, 2.0]
        .into_iter()
        .filter(|t| *t <= plan.t_end + 1e-9)
        .collect();
    let check_times = if check_times.is_empty() {
        vec![plan.t_end]
    } else {
        check_times
    };
    let mut gates = Vec::new();

    // Errors at t = 1 and 2 for every variant and resolution.
    let mut columns = vec!["variant".to_string(), "N".to_string()];
    for t in &check_times {
        columns.push(format!("Ek error t={t}"));
        columns.push(format!("max|u| error t={t}"));
    }
    columns.extend(["min distance / spacing", "steps", "wall s"].map(String::from));
    let mut rows = Vec::new();
    for (v, rs) in runs {
        for r in rs {
            let mut row = vec![Cell::Text(v.label()), Cell::Int(r.n as i64)];
            for &t in &check_times {
                row.push(Cell::Fixed(100.0 * r.energy_error(t), 2));
                row.push(Cell::Fixed(100.0 * r.speed_error(t), 2));
            }
            row.push(Cell::Fixed(r.min_distance(), 3));
            row.push(Cell::Int(r.steps as i64));
            row.push(Cell::Fixed(r.wall, 1));
            rows.push(row);
        }
    }
    let t_gate = check_times[0];
    // The gates hold for the default physics and scheme, with every variant.
    let gated = plan.is_default() && plan.lagrangian.is_none() && plan.riemann.is_none();
    for (v, rs) in runs.iter().filter(|_| gated) {
        let Some(r) = rs.iter().find(|r| r.n == main) else {
            continue;
        };
        if v.riemann == RiemannSolver::RusanovLowMach && main == 50 {
            gates.push(Gate::new(
                format!("{}: |Ek error| at t={t_gate}, {main}² (%)", v.label()),
                100.0 * r.energy_error(t_gate).abs(),
                Criterion::AtMost(2.0),
            ));
            if rs.len() >= 2 {
                let coarse = rs[rs.len() - 2].energy_error(t_gate).abs();
                let fine = rs
                    .iter()
                    .find(|r| r.n == main)
                    .map_or(f64::NAN, |r| r.energy_error(t_gate).abs());
                gates.push(Gate::new(
                    format!(
                        "{}: Ek error ratio {}²/{}² at t={t_gate}",
                        v.label(),
                        main,
                        rs[rs.len() - 2].n
                    ),
                    fine / coarse,
                    Criterion::AtMost(1.0),
                ));
            }
        }
        if v.lagrangian {
            gates.push(Gate::new(
                format!("{}: min neighbour distance / spacing, {main}²", v.label()),
                r.min_distance(),
                Criterion::AtLeast(0.5),
            ));
        }
    }
    if ctx.size == Size::Quick && gated {
        // At the quick size the correction must beat the paper's flux.
        for lagrangian in [false, true] {
            let err = |riemann| {
                runs.iter()
                    .find(|(v, _)| v.lagrangian == lagrangian && v.riemann == riemann)
                    .and_then(|(_, rs)| rs.last())
                    .map_or(f64::NAN, |r| r.energy_error(plan.t_end).abs())
            };
            gates.push(Gate::new(
                format!(
                    "{}: low-Mach Rusanov / Rusanov |Ek error| at t={}",
                    if lagrangian {
                        "Lagrangian+shifting"
                    } else {
                        "Eulerian"
                    },
                    plan.t_end
                ),
                err(RiemannSolver::RusanovLowMach) / err(RiemannSolver::Rusanov),
                Criterion::AtMost(1.0),
            ));
        }
    }
    let rusanov_note = runs
        .iter()
        .filter(|(v, _)| v.riemann == RiemannSolver::Rusanov)
        .filter_map(|(v, rs)| {
            rs.iter()
                .find(|r| r.n == main)
                .map(|r| format!("{} {:.1}%", v.label(), 100.0 * r.energy_error(t_gate)))
        })
        .collect::<Vec<_>>()
        .join(", ");
    let errors = Section {
        heading: "Kinetic energy and maximum speed against the exact decay".into(),
        paragraphs: vec![
            format!(
                "Errors are relative, in percent: Ek(t)/Ek(0) / exp(-16 pi² t / Re) - 1 and max|u|(t)/U / exp(-8 pi² t / Re) - 1. \
                 The paper reports a perfect match with the exact decay. With the Rusanov flux (reading {}) at {main}² and t = {t_gate} \
                 the kinetic-energy errors are: {rusanov_note}. {}",
                rusanov_reading,
                if rusanov_note.contains('-') {
                    format!("That reading therefore misses the paper's claim: the Rusanov dissipation, which scales with the sound speed, removes kinetic energy at Mach {} (DESIGN.md 2.2a); the low-Mach rows show the project's fix.", plan.mach)
                } else {
                    String::new()
                }
            ),
        ],
        tables: vec![Table {
            name: "errors".into(),
            caption: "Relative errors (%) of the kinetic energy and maximum speed, the smallest neighbour distance over the mean spacing over the run, steps and wall time.".into(),
            columns,
            rows,
        }],
        figures: history_figures(runs, main, plan.re),
    };

    // Convergence of the kinetic-energy error.
    let mut conv_rows = Vec::new();
    if plan.levels.len() >= 2 {
        let h: Vec<f64> = plan.levels.iter().map(|&n| 1.0 / n as f64).collect();
        for (v, rs) in runs {
            let e: Vec<f64> = rs.iter().map(|r| r.energy_error(t_gate).abs()).collect();
            let c = convergence(&h, &e, 2);
            let mut row = vec![Cell::Text(v.label())];
            row.extend(e.iter().map(|x| Cell::Sci(*x)));
            row.push(Cell::Fixed(c.eoc.last().copied().unwrap_or(f64::NAN), 2));
            conv_rows.push(row);
        }
    }
    let mut conv_cols = vec!["variant".to_string()];
    conv_cols.extend(plan.levels.iter().map(|n| format!("|Ek error| {n}²")));
    conv_cols.push("order (finest pair)".into());
    let convergence_section = Section {
        heading: format!("Convergence of the kinetic-energy error at t = {t_gate}"),
        paragraphs: vec![if plan.levels.len() < 2 {
            "Only one resolution at this size.".into()
        } else {
            "Absolute relative error of Ek at the check time per resolution.".into()
        }],
        tables: if conv_rows.is_empty() {
            Vec::new()
        } else {
            vec![Table {
                name: "convergence".into(),
                caption: "Kinetic-energy error against resolution.".into(),
                columns: conv_cols,
                rows: conv_rows,
            }]
        },
        figures: Vec::new(),
    };

    // Velocity-magnitude maps with particle positions (Fig. 12).
    let mut maps = Vec::new();
    for (v, rs) in runs
        .iter()
        .filter(|(v, _)| v.riemann == RiemannSolver::RusanovLowMach)
    {
        if let Some(r) = rs.iter().find(|r| r.n == main) {
            for (t, points) in &r.maps {
                maps.push(Figure {
                    name: format!("speed-{}-t{t}", v.stem()),
                    caption: format!(
                        "|u| at t = {t}, {} at {main}², one dot per particle at its position.",
                        v.label()
                    ),
                    plot: Plot::Field(FieldPlot {
                        title: format!("|u|, {} t = {t}", v.label()),
                        value_label: "|u|".into(),
                        points: points.clone(),
                        bounds: (0.0, 1.0, 0.0, 1.0),
                    }),
                });
            }
        }
    }
    let maps_section = Section {
        heading: "Velocity magnitude and particle positions (Fig. 12)".into(),
        paragraphs: vec![format!(
            "Particle shifting coefficient C = {} (DESIGN.md 2.3 [choice]).",
            plan.shift
        )],
        tables: Vec::new(),
        figures: maps,
    };

    Ok(CaseReport {
        setup: vec![
            "Domain [0, 1]² periodic; u = U sin 2 pi x cos 2 pi y, v = -U cos 2 pi x sin 2 pi y, p = p0 + rho0 U² (cos 4 pi x + cos 4 pi y)/4, rho = rho0 = 1, U = 1.".into(),
            format!("Re = rho0 U L / mu = {} (L = 1), Mach U/c0 = {} (p0 = {:.3}), Pr = {PRANDTL}, gamma = 1.4.", plan.re, plan.mach, p0(plan.mach)),
            format!(
                "Resolutions {}; basis degree {}, sigma = {}, symmetric area, {} reconstruction, SSP-RK3 with CFL = {} and the viscous limit; t = 0..{}.",
                plan.levels.iter().map(|n| format!("{n}²")).collect::<Vec<_>>().join(", "),
                plan.scheme.degree,
                plan.scheme.sigma,
                plan.scheme.reconstruction.name(),
                plan.cfl,
                plan.t_end
            ),
            format!("Variants: Eulerian (w = 0) and Lagrangian with particle shifting (C = {}), each with the paper's Rusanov flux and with the low-Mach correction.", plan.shift),
        ]
        .into_iter()
        .chain(readings)
        .collect(),
        choices: vec![
            "The paper writes the domain as [0, 2 pi]² with the decay rates exp(-8 pi² t/Re) and exp(-16 pi² t/Re), which fit the unit square with wavenumber 2 pi: we use [0, 1]² (DESIGN.md 4).".into(),
            format!("Mach {} ({}; the paper does not give it).", plan.mach, chosen(plan.mach, MACH, "DESIGN.md 4")),
            "Low-Mach correction of the Riemann states after Thornber et al. 2008 (DESIGN.md 2.2a, beyond the paper).".into(),
            format!(
                "Particle shifting w = u + C U_max sum_j (rbar_i/r_ij)² e_ji with C = {} ({}). DESIGN.md \
                 suggests 0.01-0.05; with this normalisation C = 0.02 let particles clump below half the spacing by t = 0.2 at 20² \
                 (pure Lagrangian motion compresses the lattice at the hyperbolic points), C = 0.05 let the kinetic energy grow by 55% \
                 at 25². Measured at commit e35b1e6 (low-Mach, t = 1, sampled every 0.25): C = 0.1 gave Ek errors -0.34% at 25² and +0.64% at 50² (the \
                 error grows with resolution: too little shifting leaves an anti-dissipative disorder), C = 0.15 +0.50% at 50², \
                 C = 0.2 -1.17% at 25² and +0.19% at 50²; we use C = 0.2, the smallest value whose error falls with resolution.",
                plan.shift,
                chosen(plan.shift, SHIFT, "DESIGN.md 2.3"),
            ),
            "Kinetic energy is volume-averaged, sum_i V_i rho_i |u_i|²/2 / sum_i V_i; max speed is the largest particle speed.".into(),
        ],
        sections: vec![errors, convergence_section, maps_section],
        gates,
    })
}

/// Where a parameter's value comes from: `<design> [choice]` for the
/// default, the command line (naming the default) otherwise.
fn chosen(value: f64, default: f64, design: &str) -> String {
    if value == default {
        format!("{design} [choice]")
    } else {
        format!("set on the command line; {design} chooses {default}")
    }
}

/// Fig. 13: max speed and kinetic energy against time with the exact curves,
/// and the particle-disorder measure of the Lagrangian runs.
fn history_figures(runs: &[(Variant, Vec<Run>)], main: usize, re: f64) -> Vec<Figure> {
    let mut speed = Vec::new();
    let mut energy = Vec::new();
    let mut disorder = Vec::new();
    let mut t_max: f64 = 0.0;
    for (v, rs) in runs {
        let Some(r) = rs.iter().find(|r| r.n == main) else {
            continue;
        };
        t_max = t_max.max(r.samples.last().map_or(0.0, |s| s.t));
        let style = if v.riemann == RiemannSolver::Rusanov {
            Style::DashedLine
        } else {
            Style::Line
        };
        speed.push(Series {
            label: v.label(),
            points: r.samples.iter().map(|s| (s.t, s.max_speed)).collect(),
            style,
        });
        energy.push(Series {
            label: v.label(),
            points: r.samples.iter().map(|s| (s.t, s.energy)).collect(),
            style,
        });
        if v.lagrangian {
            disorder.push(Series {
                label: v.label(),
                points: r.samples.iter().map(|s| (s.t, s.min_distance)).collect(),
                style,
            });
        }
    }
    let exact = |f: &dyn Fn(f64) -> f64| Series {
        label: "exact".into(),
        points: (0..=100)
            .map(|k| k as f64 * t_max / 100.0)
            .map(|t| (t, f(t)))
            .collect(),
        style: Style::Markers,
    };
    speed.push(exact(&|t| exact_speed(t, re)));
    energy.push(exact(&|t| exact_energy(t, re)));
    let line = |name: &str, title: &str, y: &str, series: Vec<Series>, log_y: bool| Figure {
        name: name.into(),
        caption: format!(
            "{title} against time at {main}²; dashed: Rusanov, solid: low-Mach Rusanov."
        ),
        plot: Plot::Lines(LinePlot {
            title: format!("{title}, {main}²"),
            x_label: "t".into(),
            y_label: y.into(),
            log_x: false,
            log_y,
            series,
            slope_triangles: Vec::new(),
        }),
    };
    vec![
        line(
            "fig13-max-speed",
            "maximum speed / U",
            "max |u| / U",
            speed,
            true,
        ),
        line(
            "fig13-kinetic-energy",
            "kinetic energy / Ek(0)",
            "Ek / Ek(0)",
            energy,
            true,
        ),
        line(
            "particle-disorder",
            "minimum neighbour distance / mean spacing",
            "min r_ij / dx",
            disorder,
            false,
        ),
    ]
}
