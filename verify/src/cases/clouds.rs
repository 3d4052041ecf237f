//! Case `clouds` (beyond the paper, DESIGN.md 2.2b): the isentropic vortex on
//! clouds that are not lattices (jittered by +-0.25, 0.35, 0.5 dx, and a
//! relaxed random cloud), the linear stability audit of every area form with
//! and without jump damping, conservation, and Lagrangian particles without
//! shifting.

use super::common::{self, Scheme};
use super::vortex::{exact, L};
use crate::convergence::convergence;
use crate::drive::{loop_parameters, CaseData, Driver, End, Outcome};
use crate::harness::{
    fmt_num, Case, CaseReport, Cell, Context, Criterion, Figure, Gate, LinePlot, ParamSpec, Plot,
    Section, Series, Size, Style, Table,
};
use sphmls::diagnostics::{l2_norm, totals};
use sphmls::{
    AreaForm, Cloud, Domain, IdealGas, JumpResidual, SchemeOptions, Simulation, State, Transport,
};

mod audit;
use audit::{audit_section, stability_audit, AuditTable};

/// The isentropic vortex on irregular clouds.
pub struct Clouds;

const T_END: f64 = 5.0;
const CFL: f64 = 0.4;
const SIGMA: f64 = 1.5;
const SEED: u64 = 4242;
/// Jump damping of the schemes run with it (the cylinders' value).
const DAMPING: f64 = 0.5;
/// Sweeps of the relaxed random cloud's repulsion.
const SWEEPS: usize = 40;

/// A cloud of the runs.
#[derive(Clone, Copy, Debug, PartialEq)]
enum CloudKind {
    Jittered(f64),
    Relaxed,
}

impl CloudKind {
    const RUN: [Self; 5] = [
        Self::Jittered(0.0),
        Self::Jittered(0.25),
        Self::Jittered(0.35),
        Self::Jittered(0.5),
        Self::Relaxed,
    ];

    fn label(self) -> String {
        match self {
            Self::Jittered(0.0) => "lattice".into(),
            Self::Jittered(a) => format!("jittered +-{a} dx"),
            Self::Relaxed => "relaxed random".into(),
        }
    }

    fn build(self, n: usize, sigma: f64) -> anyhow::Result<Cloud<2>> {
        let domain = Domain::periodic([0.0, 0.0], [L, L])?;
        let seed = SEED + n as u64;
        Ok(match self {
            Self::Jittered(a) => Cloud::jittered(domain, [n, n], sigma, a, seed)?,
            Self::Relaxed => Cloud::relaxed_random(domain, [n, n], sigma, SWEEPS, seed)?,
        })
    }
}

/// A scheme of the comparison: an area form and a jump damping.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Reading {
    area: AreaForm,
    damping: f64,
    residual: JumpResidual,
}

impl Reading {
    /// The default on irregular clouds: stable and second order with either
    /// degree, not conservative.
    const DEFAULT: Self = Self {
        area: AreaForm::Strong,
        damping: DAMPING,
        residual: JumpResidual::Hermite,
    };
    const PAPER: Self = Self {
        area: AreaForm::Symmetric,
        damping: 0.0,
        residual: JumpResidual::Midpoint,
    };
    const CONSERVATIVE: Self = Self {
        area: AreaForm::Conservative,
        damping: DAMPING,
        residual: JumpResidual::Hermite,
    };

    /// `paper` with no switch on, else its switches (see [`sphmls::Reading`]).
    fn label(self) -> String {
        let switches = self.options(&Scheme::defaults(SIGMA)).reading().switches;
        if switches.is_empty() {
            "paper".into()
        } else {
            switches.join(" + ")
        }
    }

    fn options(self, scheme: &Scheme) -> SchemeOptions {
        self.apply(scheme.options(self.area))
    }

    /// `base` with this reading's area and damping.
    fn apply(self, base: SchemeOptions) -> SchemeOptions {
        SchemeOptions {
            area: self.area,
            jump_damping: self.damping,
            jump_residual: self.residual,
            ..base
        }
    }
}

fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![16, 32],
        Size::Small => vec![32, 64, 128],
        Size::Paper => vec![32, 64, 128, 256],
    }
}

/// One run's outcome.
struct Run {
    /// Why it stopped early, if it did.
    failure: Option<String>,
    error: f64,
    /// Largest relative drift of mass, momentum (over the mass) and energy.
    drift: f64,
    /// Smallest particle distance over dx seen during the run (Lagrangian).
    closest: f64,
}

fn run_one(
    ctx: &Context,
    scheme: &Scheme,
    reading: Reading,
    cloud_kind: CloudKind,
    n: usize,
    lagrangian: bool,
) -> anyhow::Result<Run> {
    let gas = IdealGas::default();
    let u_inf = if lagrangian { [0.0, 0.0] } else { [2.0, 0.0] };
    let cloud = cloud_kind.build(n, scheme.sigma)?;
    let states: Vec<State<2>> = cloud
        .x
        .iter()
        .map(|x| gas.conservative(&exact(&gas, x, 0.0, u_inf)))
        .collect();
    let transport = if lagrangian {
        Transport::Lagrangian
    } else {
        Transport::Eulerian
    };
    let mut sim = Simulation::new(cloud, states, reading.options(scheme), transport)?;
    let start = totals(&sim.cloud, &sim.states);
    let motion = if lagrangian { "lagrangian" } else { "eulerian" };
    let stem = format!(
        "{}-{}-{}-{motion}-{n}",
        reading.area.name(),
        reading.damping,
        cloud_kind.label().replace([' ', '+'], "")
    );
    let label = format!(
        "clouds {stem} {} t_end={T_END} cfl={CFL}",
        scheme.describe()
    );
    let (mut driver, _) = Driver::start(ctx, "clouds", &stem, label, &mut sim, End::Time(T_END))?;
    let mut closest = f64::INFINITY;
    let outcome = driver.advance_observed(&mut sim, T_END, CFL, &CaseData::new, |sim| {
        if lagrangian && sim.steps % 10 == 0 {
            closest = closest.min(sim.cloud.closest_pair().unwrap_or(f64::NAN));
        }
    })?;
    if let Outcome::BlewUp(err) = outcome {
        return Ok(Run {
            failure: Some(format!("t = {:.3}: {err}", sim.time)),
            error: f64::NAN,
            drift: f64::NAN,
            closest,
        });
    }
    driver.finish(&sim, &CaseData::new())?;
    let end = totals(&sim.cloud, &sim.states);
    let error = l2_norm(
        sim.cloud
            .x
            .iter()
            .zip(&sim.states)
            .map(|(x, u)| u.rho - exact(&gas, x, T_END, u_inf).rho),
    );
    let drift = [
        (end.mass - start.mass) / start.mass,
        (end.momentum[0] - start.momentum[0]) / start.mass,
        (end.momentum[1] - start.momentum[1]) / start.mass,
        (end.energy - start.energy) / start.energy,
    ]
    .iter()
    .fold(0.0_f64, |m, d| m.max(d.abs()));
    Ok(Run {
        failure: None,
        error,
        drift,
        closest,
    })
}

impl Case for Clouds {
    fn name(&self) -> &'static str {
        "clouds"
    }

    fn title(&self) -> &'static str {
        "Irregular clouds: stability, accuracy and conservation off the lattice"
    }

    fn paper_section(&self) -> &'static str {
        "beyond the paper (DESIGN.md 2.2b)"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| format!("{n}²")).collect();
        format!(
            "convected vortex, N = {}, on a lattice, clouds jittered by +-0.25/0.35/0.5 dx and a relaxed random cloud; stability audit in 2D (12²) and 3D (7³, 8³)",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![common::sigma(SIGMA), common::degree()];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        Scheme::new(ctx, SIGMA).check_neighbours()
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let scheme = Scheme::new(ctx, SIGMA);
        let levels = levels(ctx.size);
        let coarse = &levels[..levels.len() - 1];
        let mut runs = Vec::new();
        for kind in CloudKind::RUN {
            for &n in &levels {
                runs.push((Reading::DEFAULT, kind, n, false));
            }
        }
        for kind in [CloudKind::Jittered(0.35), CloudKind::Relaxed] {
            for reading in [Reading::PAPER, Reading::CONSERVATIVE] {
                for &n in coarse {
                    runs.push((reading, kind, n, false));
                }
            }
        }
        for reading in [Reading::DEFAULT, Reading::PAPER, Reading::CONSERVATIVE] {
            for &n in coarse {
                runs.push((reading, CloudKind::Jittered(0.0), n, true));
            }
        }
        let results = runs
            .iter()
            .map(|&(reading, kind, n, lag)| {
                Ok((
                    (reading, kind, n, lag),
                    run_one(ctx, &scheme, reading, kind, n, lag)?,
                ))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let base = scheme.options(AreaForm::Symmetric);
        let audit = stability_audit(ctx.size, &base, scheme.sigma)?;
        Ok(report(&levels, &results, &audit, &scheme))
    }
}

type Key = (Reading, CloudKind, usize, bool);

fn find(results: &[(Key, Run)], key: Key) -> Option<&Run> {
    results.iter().find(|(k, _)| *k == key).map(|(_, r)| r)
}

fn report(
    levels: &[usize],
    results: &[(Key, Run)],
    audit: &[AuditTable],
    scheme: &Scheme,
) -> CaseReport {
    let mut gates = Vec::new();
    let accuracy = accuracy_section(levels, results, &mut gates);
    robustness_gates(results, &mut gates);
    CaseReport {
        setup: setup_lines(levels, scheme),
        choices: vec![
            "Conservative area: the paper's areas corrected by the least change onto sum_j A_ij = 0, antisymmetry \
             kept (solver `conservative_area`, after Chiu, Wang, Hu and Jameson 2012); linear exactness is not \
             imposed."
                .into(),
        ],
        sections: vec![
            accuracy,
            comparison_section(levels, results),
            audit_section(audit, &mut gates),
        ],
        gates,
    }
}

/// The default scheme's errors and orders on every cloud, with a gate per
/// irregular cloud on its error against the lattice's and on its order.
fn accuracy_section(levels: &[usize], results: &[(Key, Run)], gates: &mut Vec<Gate>) -> Section {
    let h: Vec<f64> = levels.iter().map(|&n| L / n as f64).collect();
    let finest = *levels.last().unwrap_or(&0);
    let errors = |reading: Reading, kind: CloudKind| -> Vec<f64> {
        levels
            .iter()
            .filter_map(|&n| find(results, (reading, kind, n, false)).map(|r| r.error))
            .collect()
    };
    let lattice = errors(Reading::DEFAULT, CloudKind::Jittered(0.0));
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for kind in CloudKind::RUN {
        let e = errors(Reading::DEFAULT, kind);
        let conv = convergence(&h, &e, 2);
        let mut row = vec![Cell::Text(kind.label())];
        row.extend(e.iter().map(|v| Cell::Sci(*v)));
        row.extend(conv.eoc.iter().map(|o| Cell::Fixed(*o, 2)));
        let ratio =
            e.last().copied().unwrap_or(f64::NAN) / lattice.last().copied().unwrap_or(f64::NAN);
        row.push(Cell::Fixed(ratio, 2));
        rows.push(row);
        series.push(Series {
            label: kind.label(),
            points: h.iter().copied().zip(e.iter().copied()).collect(),
            style: Style::LineMarkers,
        });
        if kind != CloudKind::Jittered(0.0) {
            gates.push(Gate::new(
                format!(
                    "default, {}: error at {finest}² over the lattice's",
                    kind.label()
                ),
                ratio,
                Criterion::AtMost(1.5),
            ));
            // 16² to 32² is short of the asymptotic range (the lattice's own
            // order there is 1.1), so the order is gated from 64² on.
            if finest >= 64 {
                gates.push(Gate::new(
                    format!("default, {}: order on the two finest levels", kind.label()),
                    conv.eoc.last().copied().unwrap_or(f64::NAN),
                    Criterion::AtLeast(1.8),
                ));
            }
        }
    }
    let failures: Vec<String> = results
        .iter()
        .filter_map(|((reading, kind, n, lag), r)| {
            r.failure.as_ref().map(|f| {
                format!(
                    "{}, {}, {}, {n}²: {f}",
                    reading.label(),
                    kind.label(),
                    if *lag { "Lagrangian" } else { "Eulerian" }
                )
            })
        })
        .collect();
    let mut columns = vec!["cloud".to_string()];
    columns.extend(levels.iter().map(|n| format!("L2(rho) {n}²")));
    columns.extend(
        levels
            .windows(2)
            .map(|w| format!("order {}²-{}²", w[0], w[1])),
    );
    columns.push(format!("error / lattice's at {finest}²"));
    Section {
        heading: format!("Convected vortex on irregular clouds, default scheme ({})", Reading::DEFAULT.label()),
        paragraphs: vec![
            "The isentropic vortex of the `vortex` case convected one period (u_inf = (2, 0), t = 5), Eulerian, on \
             clouds of N² particles: a lattice, the lattice jittered uniformly by +-a dx per axis (volumes of the \
             lattice), and a relaxed random cloud (uniform random points relaxed by a soft repulsion, every particle \
             the mean volume)."
                .into(),
            if failures.is_empty() {
                format!("Every run reached t = {}.", fmt_num(T_END))
            } else {
                format!("Runs that stopped on a non-physical state: {}.", failures.join("; "))
            },
        ],
        tables: vec![Table {
            name: "errors".into(),
            caption: format!("L2^N norm of the density error at t = {} and pairwise orders.", fmt_num(T_END)),
            columns,
            rows,
        }],
        figures: vec![Figure {
            name: "errors".into(),
            caption: "L2 density error against dx, default scheme, one curve per cloud.".into(),
            plot: Plot::Lines(LinePlot {
                title: "convected vortex on irregular clouds".into(),
                x_label: "dx".into(),
                y_label: "L2(rho - rho_exact)".into(),
                log_x: true,
                log_y: true,
                series,
                slope_triangles: Vec::new(),
            }),
        }],
    }
}

/// Gates on the runs of the default scheme that blew up and on the conservative area's drift.
fn robustness_gates(results: &[(Key, Run)], gates: &mut Vec<Gate>) {
    let default_failures = results
        .iter()
        .filter(|((reading, ..), r)| *reading == Reading::DEFAULT && r.failure.is_some())
        .count();
    gates.push(Gate::new(
        "runs of the default scheme that blew up",
        default_failures as f64,
        Criterion::AtMost(0.0),
    ));
    // NaN (a run that stopped) fails the gate.
    let conservative_drift = results
        .iter()
        .filter(|((reading, ..), _)| reading.area == AreaForm::Conservative)
        .map(|(_, r)| r.drift)
        .fold(0.0_f64, |m, d| {
            if m.is_nan() || d.is_nan() {
                f64::NAN
            } else {
                m.max(d)
            }
        });
    gates.push(Gate::new(
        "conservative area: largest relative drift of mass, momentum or energy, every run",
        conservative_drift,
        Criterion::AtMost(1e-12),
    ));
}

/// The setup lines of the report: resolutions, scheme and the readings run.
fn setup_lines(levels: &[usize], scheme: &Scheme) -> Vec<String> {
    vec![
        format!(
            "Resolutions {}; basis degree {}, sigma = {}, cubic-spline weight, {} reconstruction, Rusanov flux, \
             SSP-RK3 with CFL = {}.",
            levels.iter().map(|n| format!("{n}²")).collect::<Vec<_>>().join(", "),
            scheme.degree,
            fmt_num(scheme.sigma),
            scheme.reconstruction.name(),
            fmt_num(CFL)
        ),
    ]
    .into_iter()
    .chain(common::reading_lines(
        [Reading::DEFAULT, Reading::PAPER, Reading::CONSERVATIVE]
            .map(|r| (r.label(), r.options(scheme).reading())),
    ))
    .collect()
}

/// The paper's reading and the conservative area beside the default, with the
/// conservation audit, Eulerian on two clouds and Lagrangian without shifting.
fn comparison_section(levels: &[usize], results: &[(Key, Run)]) -> Section {
    let coarse = &levels[..levels.len() - 1];
    let mut rows = Vec::new();
    for ((reading, kind, n, lag), r) in results {
        if !coarse.contains(n) || (!*lag && *kind == CloudKind::Jittered(0.0)) {
            continue;
        }
        rows.push(vec![
            Cell::Text(reading.label()),
            Cell::Text(kind.label()),
            Cell::Text(
                if *lag {
                    "Lagrangian (stationary)"
                } else {
                    "Eulerian (convected)"
                }
                .into(),
            ),
            Cell::Int(*n as i64),
            Cell::Sci(r.error),
            Cell::Sci(r.drift),
            if *lag {
                Cell::Fixed(r.closest, 3)
            } else {
                Cell::Text("-".into())
            },
            Cell::Text(r.failure.clone().unwrap_or_default()),
        ]);
    }
    Section {
        heading: "Readings compared: accuracy, conservation, Lagrangian motion".into(),
        paragraphs: vec![
            "Drift: the largest of the relative drifts of mass and energy and of the momentum over the mass, from t = 0 \
             to the end of the run. Only the conservative area conserves off the lattice; the strong area is a \
             collocation and the paper's symmetric area carries the per-particle term F_H(U_i) . sum_j A_ij, which \
             vanishes only on a lattice. Lagrangian runs: the stationary vortex, w = u, no shifting; closest: the \
             smallest particle distance over dx seen every 10 steps."
                .into(),
        ],
        tables: vec![Table {
            name: "readings".into(),
            caption: format!("L2(rho) at t = {}, largest drift, closest pair.", fmt_num(T_END)),
            columns: ["reading", "cloud", "motion", "N", "L2(rho)", "drift", "closest / dx", "stopped"]
                .map(String::from)
                .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}
