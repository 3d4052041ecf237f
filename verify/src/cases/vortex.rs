//! Case `vortex` (Section 4.2, Fig. 11): the isentropic vortex, stationary
//! and convected, Eulerian and Lagrangian, on lattices and a jittered cloud.

use super::common::{self, Scheme};
use crate::convergence::convergence;
use crate::drive::{loop_parameters, Driver, End, Outcome};
use crate::harness::{
    fmt_num, Case, CaseReport, Cell, Context, Criterion, FieldPlot, Figure, Gate, LinePlot,
    ParamKind, ParamSpec, Plot, Section, Series, Size, SlopeTriangle, Style, Table,
};
use sphmls::diagnostics::{l2_norm, totals};
use sphmls::{AreaForm, Cloud, Domain, IdealGas, Primitive, Simulation, State, Transport};
use std::time::Instant;

/// The isentropic vortex of the paper.
pub struct Vortex;

pub(super) const L: f64 = 10.0;
const K: f64 = 5.0;
const ALPHA: f64 = 1.0;
/// Default end time and CFL number; the gates on absolute errors hold for these.
const T_END: f64 = 5.0;
const CFL: f64 = 0.4;
const SIGMA: f64 = 1.5;
const JITTER: f64 = 0.25;
const SEED: u64 = 4242;

fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![16, 32],
        Size::Small => vec![16, 32, 64],
        Size::Paper => vec![16, 32, 64, 128],
    }
}

/// Settings of every run: the overrides or the defaults. `ale` and `area`
/// restrict the configurations run (`None`: all of them).
#[derive(Clone, Copy, Debug)]
struct Settings {
    t_end: f64,
    cfl: f64,
    scheme: Scheme,
    /// `Some(true)`: Lagrangian configurations only; `Some(false)`: Eulerian.
    lagrangian: Option<bool>,
    area: Option<AreaForm>,
}

impl Settings {
    fn new(ctx: &Context) -> Self {
        Settings {
            t_end: ctx.float("t_end").unwrap_or(T_END),
            cfl: ctx.float("cfl").unwrap_or(CFL),
            scheme: Scheme::new(ctx, SIGMA),
            lagrangian: ctx.choice("ale").map(|a| a == "lagrangian"),
            area: ctx.choice("area").and_then(AreaForm::from_name),
        }
    }

    /// Whether the runs use the default end time, CFL number and scheme, for
    /// which the reference errors of the gates were measured.
    fn is_default(&self) -> bool {
        self.t_end == T_END && self.cfl == CFL && self.scheme.is_default(SIGMA)
    }

    /// Whether configuration `cfg` is among those to run.
    fn runs(&self, cfg: &Config) -> bool {
        self.lagrangian.is_none_or(|l| l == cfg.lagrangian)
            && self.area.is_none_or(|a| a == cfg.area)
    }
}

/// The exact solution (Section 4.2) at x and t for free-stream velocity `u_inf`,
/// with the vortex centre taken at its nearest periodic image.
pub(super) fn exact(gas: &IdealGas, x: &[f64; 2], t: f64, u_inf: [f64; 2]) -> Primitive<2> {
    let wrap = |s: f64| s - L * (s / L).round();
    let xh = wrap(x[0] - 5.0 - u_inf[0] * t);
    let yh = wrap(x[1] - 5.0 - u_inf[1] * t);
    let r2 = xh * xh + yh * yh;
    let a2 = gas.gamma; // a_inf² = gamma p_inf / rho_inf with rho_inf = p_inf = 1
    let e = (ALPHA * (1.0 - r2) / 2.0).exp();
    let pi = std::f64::consts::PI;
    let temp = 1.0 - K * K * (gas.gamma - 1.0) / (8.0 * ALPHA * pi * pi * a2) * e * e;
    let rho = temp.powf(1.0 / (gas.gamma - 1.0));
    Primitive {
        rho,
        u: [
            u_inf[0] - K / (2.0 * pi) * yh * e,
            u_inf[1] + K / (2.0 * pi) * xh * e,
        ],
        p: rho * temp,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Config {
    convected: bool,
    lagrangian: bool,
    area: AreaForm,
    jittered: bool,
}

impl Config {
    fn label(&self) -> String {
        format!(
            "{} {} {}{}",
            if self.convected {
                "convected"
            } else {
                "stationary"
            },
            if self.lagrangian {
                "Lagrangian"
            } else {
                "Eulerian"
            },
            self.area.name(),
            if self.jittered { " jittered" } else { "" }
        )
    }

    fn file_stem(&self) -> String {
        self.label().to_lowercase().replace(' ', "-")
    }

    fn u_inf(&self) -> [f64; 2] {
        if self.convected {
            [2.0, 0.0]
        } else {
            [0.0, 0.0]
        }
    }
}

struct RunResult {
    n: usize,
    /// Why the run stopped early, if it did (the error is then NaN).
    failure: Option<String>,
    error: f64,
    steps: usize,
    wall: f64,
    /// Relative drift of mass and energy, momentum drift over the initial mass,
    /// relative drift of total volume.
    drift: [f64; 5],
    final_density: Vec<(f64, f64, f64)>,
}

fn run_one(cfg: Config, n: usize, set: Settings, ctx: &Context) -> anyhow::Result<RunResult> {
    let gas = IdealGas::default();
    let domain = Domain::periodic([0.0, 0.0], [L, L])?;
    let sigma = set.scheme.sigma;
    let cloud = if cfg.jittered {
        Cloud::jittered(domain, [n, n], sigma, JITTER, SEED + n as u64)?
    } else {
        Cloud::lattice(domain, [n, n], sigma)?
    };
    let states: Vec<State<2>> = cloud
        .x
        .iter()
        .map(|x| gas.conservative(&exact(&gas, x, 0.0, cfg.u_inf())))
        .collect();
    let options = set.scheme.options(cfg.area);
    let transport = if cfg.lagrangian {
        Transport::Lagrangian
    } else {
        Transport::Eulerian
    };
    let mut sim = Simulation::new(cloud, states, options, transport)?;
    let n_particles = sim.cloud.len();
    let start = totals(&sim.cloud, &sim.states);
    let stem = format!("{}-{n}", cfg.file_stem());
    let label = format!(
        "vortex {stem} {} t_end={} cfl={}",
        set.scheme.describe(),
        set.t_end,
        set.cfl
    );
    let (mut driver, _) =
        Driver::start(ctx, "vortex", &stem, label, &mut sim, End::Time(set.t_end))?;
    let clock = Instant::now();
    let outcome = driver.advance(&mut sim, set.t_end, set.cfl, &Vec::<f64>::new)?;
    if let Outcome::BlewUp(err) = outcome {
        let path = ctx
            .case_dir("vortex")
            .join(format!("last-good-{}-{n}.csv", cfg.file_stem()));
        std::fs::create_dir_all(ctx.case_dir("vortex"))?;
        sphmls::io::write_particles_csv(&path, &sim.cloud, &sim.states, &gas)?;
        let file = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        return Ok(RunResult {
            n,
            failure: Some(format!("{err}; last good state in {file}")),
            error: f64::NAN,
            steps: sim.steps,
            wall: clock.elapsed().as_secs_f64(),
            drift: [f64::NAN; 5],
            final_density: Vec::new(),
        });
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &[])?;
    debug_assert_eq!(n_particles, n * n);
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    let end = totals(&sim.cloud, &sim.states);
    let error = l2_norm(
        sim.cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| u.rho - exact(&gas, x, set.t_end, cfg.u_inf()).rho),
    );
    Ok(RunResult {
        n,
        failure: None,
        error,
        steps: sim.steps,
        wall,
        drift: [
            (end.mass - start.mass) / start.mass,
            (end.momentum[0] - start.momentum[0]) / start.mass,
            (end.momentum[1] - start.momentum[1]) / start.mass,
            (end.energy - start.energy) / start.energy,
            (end.volume - start.volume) / start.volume,
        ],
        final_density: sim
            .cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| (x[0], x[1], u.rho))
            .collect(),
    })
}

impl Case for Vortex {
    fn name(&self) -> &'static str {
        "vortex"
    }

    fn title(&self) -> &'static str {
        "Isentropic vortex, Eulerian and Lagrangian"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.2, Fig. 11"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| format!("{n}²")).collect();
        format!(
            "N = {}; stationary and convected, Eulerian and Lagrangian, symmetric and strong area; jittered Eulerian stationary; t = 5",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![
            ParamSpec {
                name: "n",
                help: "run only this resolution, particles per axis",
                kind: ParamKind::Int {
                    default: 32,
                    min: 8,
                    max: 1024,
                },
                unset: Some("every resolution of the size"),
            },
            common::sigma(SIGMA),
            common::degree(),
            common::reconstruction(),
            common::jump_damping(0.0),
            common::jump_residual(),
            ParamSpec {
                name: "ale",
                help: "run only the Eulerian (w = 0) or the Lagrangian (w = u) configurations",
                kind: ParamKind::Choice {
                    default: "eulerian",
                    options: &["eulerian", "lagrangian"],
                },
                unset: Some("both"),
            },
            common::area(
                "run only this area-vector form (DESIGN.md 2.2b)",
                Some("both"),
            ),
            common::cfl(CFL),
            common::t_end(T_END, None),
        ];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        Settings::new(ctx).scheme.check_neighbours()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let set = Settings::new(ctx);
        let levels = ctx
            .int("n")
            .map_or_else(|| levels(ctx.size), |n| vec![n as usize]);
        // Particle steps: N² particles, steps ~ t_end / (CFL dx / (|u| + c)) with
        // |u| + c ~ 3.2 on dx = 10 / N; six Eulerian and four Lagrangian
        // configurations. Measured cost of
        // a particle step, in thread-seconds on the 2-core development machine:
        // Eulerian ~1e-5, Lagrangian (geometry rebuilt every stage) ~4e-5.
        let work: f64 = levels
            .iter()
            .map(|&n| {
                let n = n as f64;
                n * n * set.t_end * 3.2 * n / (set.cfl * L)
            })
            .sum();
        Some(work * (6.0 * 1e-5 + 4.0 * 4e-5) / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let levels = ctx
            .int("n")
            .map_or_else(|| levels(ctx.size), |n| vec![n as usize]);
        let set = Settings::new(ctx);
        let mut configs: Vec<Config> = Vec::new();
        for convected in [false, true] {
            for lagrangian in [false, true] {
                for area in [AreaForm::Symmetric, AreaForm::Strong] {
                    configs.push(Config {
                        convected,
                        lagrangian,
                        area,
                        jittered: false,
                    });
                }
            }
        }
        for area in [AreaForm::Symmetric, AreaForm::Strong] {
            configs.push(Config {
                convected: false,
                lagrangian: false,
                area,
                jittered: true,
            });
        }
        configs.retain(|cfg| set.runs(cfg));
        let mut results: Vec<(Config, Vec<RunResult>)> = Vec::new();
        for cfg in &configs {
            let runs = levels
                .iter()
                .map(|&n| run_one(*cfg, n, set, ctx))
                .collect::<anyhow::Result<Vec<_>>>()?;
            results.push((*cfg, runs));
        }
        build_report(&levels, set, &results, ctx)
    }
}

fn spacing(n: usize) -> f64 {
    L / n as f64
}

fn find(results: &[(Config, Vec<RunResult>)], cfg: Config) -> &[RunResult] {
    results
        .iter()
        .find(|(c, _)| *c == cfg)
        .map(|(_, r)| r.as_slice())
        .unwrap_or(&[])
}

fn build_report(
    levels: &[usize],
    set: Settings,
    results: &[(Config, Vec<RunResult>)],
    ctx: &Context,
) -> anyhow::Result<CaseReport> {
    let h: Vec<f64> = levels.iter().map(|&n| spacing(n)).collect();
    let t = fmt_num(set.t_end);
    let mut gates = Vec::new();

    // Errors and orders (Fig. 11).
    let mut columns = vec!["configuration".to_string()];
    columns.extend(levels.iter().map(|n| format!("L2(rho) {n}²")));
    columns.extend(
        levels
            .windows(2)
            .map(|w| format!("order {}²-{}²", w[0], w[1])),
    );
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for (cfg, runs) in results {
        let errors: Vec<f64> = runs.iter().map(|r| r.error).collect();
        let conv = convergence(&h, &errors, 2);
        let mut row = vec![Cell::Text(cfg.label())];
        row.extend(runs.iter().map(|r| match &r.failure {
            Some(_) => Cell::Text(format!("blew up at step {}", r.steps + 1)),
            None => Cell::Sci(r.error),
        }));
        row.extend(conv.eoc.iter().map(|o| Cell::Fixed(*o, 2)));
        rows.push(row);
        if !cfg.jittered {
            series.push(Series {
                label: cfg.label(),
                points: h.iter().copied().zip(errors.iter().copied()).collect(),
                style: if cfg.area == AreaForm::Symmetric {
                    Style::LineMarkers
                } else {
                    Style::DashedLine
                },
            });
        }
    }
    let errors_of =
        |cfg: Config| -> Vec<f64> { find(results, cfg).iter().map(|r| r.error).collect() };
    let eul = |convected: bool| Config {
        convected,
        lagrangian: false,
        area: AreaForm::Symmetric,
        jittered: false,
    };
    // Gates on absolute errors hold for the default t_end and CFL at the
    // resolution they name; order gates need two levels.
    let at = |n: usize| {
        levels
            .iter()
            .position(|&m| m == n)
            .filter(|_| set.is_default())
    };
    // A configuration that `ale` or `area` left out has no errors and no gates.
    for convected in [false, true] {
        let e = errors_of(eul(convected));
        if e.is_empty() {
            continue;
        }
        let name = if convected { "convected" } else { "stationary" };
        if ctx.size == Size::Quick {
            // NumPy check of the same scheme at 32²: stationary 1.5e-2, convected 2.5e-2.
            let reference = if convected { 2.5e-2 } else { 1.5e-2 };
            if let Some(k) = at(32) {
                gates.push(Gate::new(
                    format!("Eulerian {name} L2(rho) at 32² (NumPy check {reference:.1e}, x1.5)"),
                    e[k],
                    Criterion::AtMost(1.5 * reference),
                ));
            }
        } else if levels.len() >= 2 {
            let conv = convergence(&h, &e, 2);
            gates.push(Gate::new(
                format!("Eulerian {name} order, two finest levels"),
                conv.eoc.last().copied().unwrap_or(f64::NAN),
                Criterion::AtLeast(1.8),
            ));
        }
    }
    if let (Some(k), Some(_)) = (at(64), find(results, eul(true)).first()) {
        gates.push(Gate::new(
            "convected Eulerian L2(rho) at 64²",
            errors_of(eul(true))[k],
            Criterion::AtMost(1e-2),
        ));
    }
    let mut skipped = Vec::new();
    if !set.is_default() {
        skipped.push(format!(
            "the gates on absolute errors are skipped: their bounds hold for t = {}, CFL = {}, sigma = {SIGMA}, \
             a quadratic basis and conservative reconstruction",
            fmt_num(T_END),
            fmt_num(CFL)
        ));
    }
    if levels.len() < 2 {
        skipped.push("a single resolution ran, so no order is measured or gated".to_string());
    }
    let orders_section = Section {
        heading: "L2 density error and orders (Fig. 11)".into(),
        paragraphs: vec![
            "Orders are pairwise between consecutive resolutions (dx = 10/N). On a lattice the Eulerian symmetric and \
             strong areas coincide (g_ji = -g_ij), so their rows agree to round-off; they differ once particles move \
             off the lattice (Lagrangian, jittered)."
                .into(),
            lagrangian_paragraph(results, &h),
            failures_paragraph(results, &t),
        ]
        .into_iter()
        .chain((!skipped.is_empty()).then(|| format!("With the parameters of this run, {}.", skipped.join("; "))))
        .collect(),
        tables: vec![Table {
            name: "errors".into(),
            caption: format!("L2^N norm of the density error at t = {t} and pairwise orders."),
            columns,
            rows,
        }],
        figures: vec![Figure {
            name: "fig11-errors".into(),
            caption: format!(
                "L2 density error against dx at t = {t}; solid: symmetric area (the paper's), dashed: strong area."
            ),
            plot: Plot::Lines(LinePlot {
                title: format!("isentropic vortex, t = {t}"),
                x_label: "dx".into(),
                y_label: "L2(rho - rho_exact)".into(),
                log_x: true,
                log_y: true,
                series,
                slope_triangles: vec![
                    SlopeTriangle { order: 1.0, label: "slope 1".into() },
                    SlopeTriangle { order: 2.0, label: "slope 2".into() },
                ],
            }),
        }],
    };

    // Jittered cloud.
    let mut jit_rows = Vec::new();
    for area in [AreaForm::Symmetric, AreaForm::Strong] {
        let lattice = errors_of(Config {
            convected: false,
            lagrangian: false,
            area,
            jittered: false,
        });
        let jittered = errors_of(Config {
            convected: false,
            lagrangian: false,
            area,
            jittered: true,
        });
        if lattice.is_empty() || jittered.is_empty() {
            continue;
        }
        for (k, &n) in levels.iter().enumerate() {
            let ratio = jittered[k] / lattice[k];
            jit_rows.push(vec![
                Cell::Text(area.name().into()),
                Cell::Int(n as i64),
                Cell::Sci(lattice[k]),
                Cell::Sci(jittered[k]),
                Cell::Fixed(ratio, 2),
            ]);
            if area == AreaForm::Strong && (n == 32 || n == 64) {
                gates.push(Gate::new(
                    format!("strong area, jittered / lattice error at {n}²"),
                    ratio,
                    Criterion::AtMost(1.5),
                ));
            }
        }
    }
    let jitter_section = Section {
        heading: format!("Jittered cloud (+-{JITTER} dx per axis), Eulerian stationary vortex"),
        paragraphs: vec![format!(
            "Positions perturbed uniformly in +-{JITTER} dx per axis (ChaCha8, seed {SEED} + N), volumes of the lattice. \
             DESIGN.md 2.2b predicts that the paper's symmetric area loses accuracy on such a cloud and the strong \
             (collocation) area does not."
        )],
        tables: vec![Table {
            name: "jittered".into(),
            caption: format!("L2(rho) at t = {t} on the lattice and on the jittered cloud, and their ratio."),
            columns: ["area", "N", "lattice", "jittered", "jittered / lattice"].map(String::from).to_vec(),
            rows: jit_rows,
        }],
        figures: Vec::new(),
    };

    // Conservation drift and throughput at the finest level.
    let mut drift_rows = Vec::new();
    let mut perf_rows = Vec::new();
    for (cfg, runs) in results {
        let Some(r) = runs.last() else { continue };
        let mut row = vec![Cell::Text(cfg.label()), Cell::Int(r.n as i64)];
        row.extend(r.drift.iter().map(|d| Cell::Sci(*d)));
        drift_rows.push(row);
        let updates = (r.n * r.n * 3 * r.steps) as f64;
        perf_rows.push(vec![
            Cell::Text(cfg.label()),
            Cell::Int(r.n as i64),
            Cell::Int(r.steps as i64),
            Cell::Fixed(r.wall, 2),
            Cell::Sci(updates / r.wall),
            Cell::Int(ctx.threads as i64),
        ]);
    }
    let conservation = Section {
        heading: "Conservation audit".into(),
        paragraphs: vec![
            format!("Drift from t = 0 to t = {t} at the finest level: mass, energy and volume relative to their initial totals, \
             momentum over the initial mass. The term -F_i . sum_j A_ij of eq. (10) is not pairwise conservative, so \
             drifts are expected wherever sum_j A_ij != 0 (moving or jittered particles; the strong area)."),
        ],
        tables: vec![Table {
            name: "conservation".into(),
            caption: format!("Relative drift of the totals at t = {t}."),
            columns: ["configuration", "N", "mass", "momentum x", "momentum y", "energy", "volume"]
                .map(String::from)
                .to_vec(),
            rows: drift_rows,
        }],
        figures: Vec::new(),
    };
    let performance = Section {
        heading: "Throughput".into(),
        paragraphs: vec![
            "Particle-stage updates per second of whole runs (three SSP-RK3 stages per step; Lagrangian runs rebuild \
             neighbours and MLS operators every stage). Criterion numbers for one residual are in bench/README.md."
                .into(),
        ],
        tables: vec![Table {
            name: "throughput".into(),
            caption: "Wall time and particle-stage updates per second at the finest level.".into(),
            columns: ["configuration", "N", "steps", "wall s", "updates/s", "threads"].map(String::from).to_vec(),
            rows: perf_rows,
        }],
        figures: Vec::new(),
    };

    // Density maps of the final state.
    let mut maps = Vec::new();
    for cfg in [
        eul(false),
        eul(true),
        Config {
            convected: false,
            lagrangian: true,
            area: AreaForm::Symmetric,
            jittered: false,
        },
        Config {
            convected: false,
            lagrangian: true,
            area: AreaForm::Strong,
            jittered: false,
        },
    ] {
        if let Some(r) = find(results, cfg).last() {
            maps.push(Figure {
                name: format!("density-{}", cfg.file_stem()),
                caption: format!(
                    "Density at t = {t}, {} at {}², one dot per particle.",
                    cfg.label(),
                    r.n
                ),
                plot: Plot::Field(FieldPlot {
                    title: format!("rho, {} {}²", cfg.label(), r.n),
                    value_label: "rho".into(),
                    points: r.final_density.clone(),
                    bounds: (0.0, L, 0.0, L),
                }),
            });
        }
    }
    let maps_section = Section {
        heading: format!("Density at t = {t}"),
        paragraphs: Vec::new(),
        tables: Vec::new(),
        figures: maps,
    };

    Ok(CaseReport {
        setup: vec![
            format!("Domain [0, {L}]² periodic; K = {K}, alpha = {ALPHA}, rho_inf = p_inf = 1, gamma = 1.4, centre (5, 5)."),
            "Stationary: u_inf = (0, 0); convected: u_inf = (2, 0), one period by t = 5.".into(),
            format!(
                "Resolutions {} particles; basis degree {}, sigma = {}, cubic-spline weight, {} \
                 reconstruction, Rusanov flux, SSP-RK3 with CFL = {}, t = {t}.",
                levels.iter().map(|n| format!("{n}²")).collect::<Vec<_>>().join(", "),
                set.scheme.degree,
                fmt_num(set.scheme.sigma),
                set.scheme.reconstruction.name(),
                fmt_num(set.cfl)
            ),
            "Eulerian: w = 0. Lagrangian: w = u, neighbours and MLS operators rebuilt every stage, no shifting.".into(),
            "Error: L2^N norm of rho - rho_exact over the particles at their final positions.".into(),
        ]
        .into_iter()
        .chain(common::reading_lines(
            results
                .iter()
                .map(|(cfg, _)| (cfg.label(), set.scheme.options(cfg.area).reading())),
        ))
        .collect(),
        choices: vec![
            "Weight: cubic spline M4 (DESIGN.md 2.1 [choice]).".into(),
            "Area vector: A_ij = V_i g_ij - V_j g_ji (symmetric, the paper's reading of eq. 7) and A_ij = 2 V_i g_ij \
             (strong, beyond the paper; DESIGN.md 2.2b). Pairs are the union of both supports."
                .into(),
            "Volume: dV_i/dt = sum_j (w_ij - w_i) . A_ij, the scheme applied to U = 1 (DESIGN.md 2.3 [reading]).".into(),
            "Time step: dt = CFL min_i V_i^(1/2) / (|u_i - w_i| + c_i) (DESIGN.md 2.4).".into(),
        ],
        sections: vec![orders_section, jitter_section, maps_section, conservation, performance],
        gates,
    })
}

/// Lists the runs that stopped on a non-physical state.
fn failures_paragraph(results: &[(Config, Vec<RunResult>)], t: &str) -> String {
    let failed: Vec<String> = results
        .iter()
        .flat_map(|(cfg, runs)| {
            runs.iter().filter_map(move |r| {
                r.failure
                    .as_ref()
                    .map(|f| format!("{} at {}²: {f}", cfg.label(), r.n))
            })
        })
        .collect();
    if failed.is_empty() {
        format!("Every run reached t = {t} with positive density and pressure.")
    } else {
        format!(
            "**Runs that blew up** (the solver stopped them and wrote their last good state): {}",
            failed.join("; ")
        )
    }
}

/// States the Lagrangian orders beside the paper's observation.
fn lagrangian_paragraph(results: &[(Config, Vec<RunResult>)], h: &[f64]) -> String {
    let mut parts = Vec::new();
    for convected in [false, true] {
        for area in [AreaForm::Symmetric, AreaForm::Strong] {
            let cfg = Config {
                convected,
                lagrangian: true,
                area,
                jittered: false,
            };
            let e: Vec<f64> = find(results, cfg).iter().map(|r| r.error).collect();
            let conv = convergence(h, &e, 2);
            parts.push(format!(
                "{}: {:.2}",
                cfg.label(),
                conv.eoc.last().copied().unwrap_or(f64::NAN)
            ));
        }
    }
    format!(
        "The paper observes that the Lagrangian configuration is \"first order at most\". Our Lagrangian orders on the \
         two finest levels: {}. DESIGN.md 2.2b asks whether that is a property of the symmetric area rather than of \
         Lagrangian motion: compare the symmetric and strong rows.",
        parts.join("; ")
    )
}
