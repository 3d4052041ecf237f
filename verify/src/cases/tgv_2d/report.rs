//! The tgv-2d report: which reading reproduces the paper's decay, the errors
//! of every run, their convergence, and Figs. 12-13. No gate is built here.

use super::gates::MAIN;
use super::plan::{Fix, Plan, Variant, DEFAULT, MACH, MATCH_PERCENT, PRANDTL, SAMPLE, SHIFT};
use super::run::Run;
use super::setup::{exact_energy, exact_speed, p0};
use crate::cases::common;
use crate::convergence::convergence;
use crate::harness::{Cell, FieldPlot, Figure, LinePlot, Plot, Section, Series, Style, Table};

/// The runs of the case, each with its label.
pub struct Runs<'a> {
    pub plan: &'a Plan,
    pub runs: Vec<(Variant, String, Vec<Run>)>,
}

impl Runs<'_> {
    /// The run of `v` at the main resolution, if it ran.
    fn main(&self, v: &Variant) -> Option<&Run> {
        self.runs
            .iter()
            .find(|(w, _, _)| w == v)
            .and_then(|(_, _, rs)| rs.iter().find(|r| r.n == self.main_level()))
    }

    /// The resolution the figures and the readings table use: the paper's
    /// 50² where it ran, else the finest.
    pub fn main_level(&self) -> usize {
        if self.plan.levels.contains(&MAIN) {
            MAIN
        } else {
            *self.plan.levels.iter().max().unwrap_or(&0)
        }
    }
}

/// The set-up bullets, the reading of every run among them.
pub fn setup(runs: &Runs) -> anyhow::Result<Vec<String>> {
    let plan = runs.plan;
    let levels: Vec<String> = plan.levels.iter().map(|n| format!("{n}²")).collect();
    let readings = runs
        .runs
        .iter()
        .map(|(v, label, _)| Ok((label.clone(), v.options(plan)?.reading())))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut lines = vec![
        "Domain [0, 1]² periodic; u = U sin 2 pi x cos 2 pi y, v = -U cos 2 pi x sin 2 pi y, p = p0 + rho0 U² (cos 4 pi x + cos 4 pi y)/4, rho = rho0 = 1, U = 1.".into(),
        format!("Re = rho0 U L / mu = {} (L = 1), Mach U/c0 = {} (p0 = {:.3}), Pr = {PRANDTL}, gamma = 1.4.", plan.re, plan.mach, p0(plan.mach)),
        format!(
            "Resolutions {}; {} area, {} reconstruction, sigma = {}, SSP-RK3 with CFL = {} and the viscous limit; t = 0..{}.",
            levels.join(", "),
            plan.area.name(),
            plan.reconstruction.name(),
            plan.sigma.map_or("1.5 (2 for the Lagrangian runs with k = 3)".into(), |s| s.to_string()),
            plan.cfl,
            plan.t_end
        ),
        format!("Transports: Eulerian (w = 0) and Lagrangian with particle shifting (C = {}).", plan.shift),
    ];
    lines.extend(common::reading_lines(readings));
    Ok(lines)
}

/// The choices bullets: where the paper is silent, what the case takes.
pub fn choices(plan: &Plan) -> Vec<String> {
    vec![
        "The paper writes the domain as [0, 2 pi]² with the decay rates exp(-8 pi² t/Re) and exp(-16 pi² t/Re), which fit the unit square with wavenumber 2 pi: we use [0, 1]² (DESIGN.md 4).".into(),
        format!("Mach {} ({}; the paper does not give it).", plan.mach, chosen(plan.mach, MACH, "DESIGN.md 4")),
        "The paper names neither the basis degree nor sigma for this case (its Fig. 9 shows sigma 1.5 and 2): the readings run k = 2 and k = 3 at sigma 1.5, and the Lagrangian cubic ones at sigma 2, which the stretched cloud needs (DESIGN.md 2.1; measurements in verify/src/cases/tgv_2d/NOTES.md).".into(),
        "Low-Mach correction of the Riemann states after Thornber et al. 2008 (DESIGN.md 2.2a, beyond the paper); jump damping with the Hermite residual (DESIGN.md 2.2b, beyond the paper).".into(),
        format!(
            "Particle shifting w = u + C U_max sum_j (rbar_i/r_ij)² e_ji with C = {} ({}; the measurements behind it are in verify/src/cases/tgv_2d/NOTES.md).",
            plan.shift,
            chosen(plan.shift, SHIFT, "DESIGN.md 2.3"),
        ),
        "Kinetic energy is volume-averaged, sum_i V_i rho_i |u_i|²/2 / sum_i V_i; max speed is the largest particle speed.".into(),
    ]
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

/// Issue 22's table: per reading and transport at the main resolution, the
/// largest kinetic-energy error, the errors at t = 1 and at the end, and the
/// first time the error leaves the paper's "perfect match".
pub fn readings_section(runs: &Runs) -> anyhow::Result<Section> {
    let (plan, main) = (runs.plan, runs.main_level());
    let t_end = plan.t_end;
    // The errors at t = 1 where the runs go past it, and at the end.
    let times = check_times(t_end);
    let mut columns = vec![
        "reading".to_string(),
        "transport".into(),
        "max |Ek error| (%)".into(),
    ];
    columns.extend(times.iter().map(|t| format!("Ek error t={t} (%)")));
    columns.extend([
        format!("first t with |Ek error| > {MATCH_PERCENT} %"),
        format!("max|u| error t={t_end} (%)"),
        "stopped".into(),
    ]);
    let mut rows = Vec::new();
    for (v, _, _) in &runs.runs {
        let Some(r) = runs.main(v) else { continue };
        let mut row = vec![
            Cell::Text(v.reading_name(plan)?),
            Cell::Text(v.transport().into()),
            Cell::Fixed(100.0 * r.max_energy_error(), 3),
        ];
        row.extend(
            times
                .iter()
                .map(|&t| Cell::Fixed(100.0 * r.energy_error(t), 3)),
        );
        row.push(
            r.first_time_above(MATCH_PERCENT / 100.0)
                .map_or(Cell::Text("never".into()), |t| Cell::Fixed(t, 2)),
        );
        row.push(Cell::Fixed(100.0 * r.speed_error(t_end), 3));
        let stop = r.failure.as_deref().and_then(|f| f.split(':').next());
        row.push(Cell::Text(stop.unwrap_or("no").into()));
        rows.push(row);
    }
    let default = Variant {
        lagrangian: false,
        reading: DEFAULT,
    };
    Ok(Section {
        heading: "Which reading reproduces the paper".into(),
        paragraphs: vec![format!(
            "The paper reports a perfect match of the kinetic-energy decay with the exact one, Eulerian and Lagrangian alike; \
             it is read here as |Ek error| <= {MATCH_PERCENT} % at every sample in [0, {t_end}], at {main}². Rows: the paper's scheme \
             at each degree, with one fix at a time on top of it, and with both; the case's default is {}.",
            default.reading_name(plan)?
        )],
        tables: vec![Table {
            name: "readings".into(),
            caption: format!("Kinetic-energy and maximum-speed errors per reading and transport at {main}², sampled every {SAMPLE}."),
            columns,
            rows,
        }],
        figures: Vec::new(),
    })
}

/// The times the tables quote: t = 1 where the runs go past it, and the end.
fn check_times(t_end: f64) -> Vec<f64> {
    if t_end > 1.0 {
        vec![1.0, t_end]
    } else {
        vec![t_end]
    }
}

/// Every run at every resolution: the errors at t = 1 and at the end, the
/// closest pair, steps and wall time; then the figures of Fig. 13.
pub fn errors_section(runs: &Runs) -> Section {
    let plan = runs.plan;
    let times = check_times(plan.t_end);
    let mut columns = vec!["run".to_string(), "N".to_string()];
    for t in &times {
        columns.push(format!("Ek error t={t}"));
        columns.push(format!("max|u| error t={t}"));
    }
    columns.extend(["min distance / spacing", "steps", "wall s", "stopped"].map(String::from));
    let mut rows = Vec::new();
    for (_, label, rs) in &runs.runs {
        for r in rs {
            let mut row = vec![Cell::Text(label.clone()), Cell::Int(r.n as i64)];
            for &t in &times {
                row.push(Cell::Fixed(100.0 * r.energy_error(t), 2));
                row.push(Cell::Fixed(100.0 * r.speed_error(t), 2));
            }
            row.push(Cell::Fixed(r.min_distance(), 3));
            row.push(Cell::Int(r.steps as i64));
            row.push(Cell::Fixed(r.wall, 1));
            row.push(Cell::Text(r.failure.clone().unwrap_or_else(|| "no".into())));
            rows.push(row);
        }
    }
    Section {
        heading: "Kinetic energy and maximum speed against the exact decay".into(),
        paragraphs: vec!["Errors are relative, in percent: Ek(t)/Ek(0) / exp(-16 pi² t / Re) - 1 and max|u|(t)/U / exp(-8 pi² t / Re) - 1.".into()],
        tables: vec![Table {
            name: "errors".into(),
            caption: "Relative errors (%) of the kinetic energy and maximum speed, the smallest neighbour distance over the mean spacing over the run, steps and wall time.".into(),
            columns,
            rows,
        }],
        figures: history_figures(runs),
    }
}

/// The kinetic-energy error at t = 1 against resolution, with its order.
pub fn convergence_section(runs: &Runs) -> Section {
    let plan = runs.plan;
    let h: Vec<f64> = plan.levels.iter().map(|&n| 1.0 / n as f64).collect();
    let mut rows = Vec::new();
    for (_, label, rs) in runs.runs.iter().filter(|_| h.len() >= 2) {
        let e: Vec<f64> = rs.iter().map(|r| r.energy_error(1.0).abs()).collect();
        let c = convergence(&h, &e, 2);
        let mut row = vec![Cell::Text(label.clone())];
        row.extend(e.iter().map(|x| Cell::Sci(*x)));
        row.push(Cell::Fixed(c.eoc.last().copied().unwrap_or(f64::NAN), 2));
        rows.push(row);
    }
    let mut columns = vec!["run".to_string()];
    columns.extend(plan.levels.iter().map(|n| format!("|Ek error| {n}²")));
    columns.push("order (finest pair)".into());
    Section {
        heading: "Convergence of the kinetic-energy error at t = 1".into(),
        paragraphs: vec![if rows.is_empty() {
            "Only one resolution, or no run to t = 1, at this size.".into()
        } else {
            "Absolute relative error of Ek at t = 1 per resolution.".into()
        }],
        tables: if rows.is_empty() {
            Vec::new()
        } else {
            vec![Table {
                name: "convergence".into(),
                caption: "Kinetic-energy error against resolution.".into(),
                columns,
                rows,
            }]
        },
        figures: Vec::new(),
    }
}

/// Fig. 12: |u| with the particle positions of the default reading's runs.
pub fn maps_section(runs: &Runs) -> Section {
    let main = runs.main_level();
    let mut figures = Vec::new();
    for (v, label, _) in runs.runs.iter().filter(|(v, _, _)| v.reading == DEFAULT) {
        let Some(r) = runs.main(v) else { continue };
        for (t, points) in &r.maps {
            figures.push(Figure {
                name: format!("speed-{}-t{t}", v.stem()),
                caption: format!(
                    "|u| at t = {t}, {label} at {main}², one dot per particle at its position."
                ),
                plot: Plot::Field(FieldPlot {
                    title: format!("|u|, {} t = {t}", v.transport()),
                    value_label: "|u|".into(),
                    points: points.clone(),
                    bounds: (0.0, 1.0, 0.0, 1.0),
                }),
            });
        }
    }
    Section {
        heading: "Velocity magnitude and particle positions (Fig. 12)".into(),
        paragraphs: vec![format!(
            "The default reading; particle shifting coefficient C = {}.",
            runs.plan.shift
        )],
        tables: Vec::new(),
        figures,
    }
}

/// Fig. 13: max speed and kinetic energy against time with the exact curves,
/// and the particle-disorder measure of the Lagrangian runs.
fn history_figures(runs: &Runs) -> Vec<Figure> {
    let (main, re) = (runs.main_level(), runs.plan.re);
    let (mut speed, mut energy, mut disorder) = (Vec::new(), Vec::new(), Vec::new());
    let mut t_max: f64 = 0.0;
    for (v, label, _) in &runs.runs {
        let Some(r) = runs.main(v) else { continue };
        t_max = t_max.max(r.samples.last().map_or(0.0, |s| s.t));
        let style = if v.reading.fix == Fix::None {
            Style::DashedLine
        } else {
            Style::Line
        };
        let series = |f: &dyn Fn(&super::run::Sample) -> f64| Series {
            label: label.clone(),
            points: r.samples.iter().map(|s| (s.t, f(s))).collect(),
            style,
        };
        speed.push(series(&|s| s.max_speed));
        energy.push(series(&|s| s.energy));
        if v.lagrangian {
            disorder.push(series(&|s| s.min_distance));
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
            "{title} against time at {main}²; dashed: the paper's scheme, solid: with a fix."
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
