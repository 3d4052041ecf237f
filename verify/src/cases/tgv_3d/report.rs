//! The tgv-3d report: set-up, the readings table, the runs, the peak
//! dissipation against the DNS, the histories (Figs. 22, 23) and Q (Fig. 24).

use super::super::common;
use super::super::history;
use super::super::readings::{self, Fix, Reading};
use super::dns::{DnsValues, DNS_FILE};
use super::gates::{find, ENERGY_RISE};
use super::plan::{self, Flow, Plan, CFL, DEFAULT, M0, P0_INVISCID, PRANDTL, RE, T_END};
use super::run::Run;
use crate::harness::{
    Cell, Context, FieldPlot, Figure, LinePlot, Plot, Section, Series, Style, Table,
};
use std::f64::consts::PI;

/// The set-up lines of `runs` as `plan`; `ranks`: the number of MPI ranks
/// of a run on several (`mpiexec -n N`).
pub fn setup(plan: &Plan, runs: &[Run], ranks: Option<usize>) -> Vec<String> {
    let mut lines = vec![
        "Periodic cube [0, 2 pi)³, cell-centred lattice, Eulerian (w = 0).".into(),
        format!(
            "Inviscid (eq. 32): u = sin x cos y cos z, v = -cos x sin y cos z, w = 0, rho = 1, \
             p = {P0_INVISCID} + ((cos 2x + cos 2y)(2 + cos 2z) - 2)/16, gamma = 5/3."
        ),
        format!(
            "Re = 1600 (eq. 33): same velocity, p = 1/(gamma M0²) + ((cos 2x + cos 2y)(2 + cos 2z) - 2)/16, \
             rho = gamma M0² p (T = 1), M0 = {M0}, gamma = 1.4, Pr = {PRANDTL}, constant mu = 1/{RE}."
        ),
        format!(
            "Resolutions {}; MLS basis degree {}, cubic-spline weight, sigma = {}, symmetric area, \
             SSP-RK3 with CFL = {} and the viscous limit; t = 0..{}.",
            plan.levels
                .iter()
                .map(|n| format!("{n}³"))
                .collect::<Vec<_>>()
                .join(", "),
            readings::degrees(&plan.readings),
            plan.choices.sigma,
            plan.cfl,
            plan.t_end
        ),
    ];
    lines.extend(common::reading_lines(runs.iter().filter_map(|r| {
        let options = r.variant.options(plan).ok()?;
        Some((r.variant.flow.label().to_string(), options.reading()))
    })));
    lines.push(readings::default_line(
        DEFAULT,
        runs.iter().map(|r| (r.variant.reading, r.reading.as_str())),
    ));
    lines.extend(common::ranks_line(ranks));
    lines
}

pub fn choices() -> Vec<String> {
    vec![
        format!(
            "CFL = {CFL} on the acoustic speed |u| + c (the paper does not give its time step for this case): at \
             Mach 0.1 the convective CFL is about {:.2}, so the step is set by stability, not by the accuracy \
             of the vortex dynamics; `--set cfl=0.4` reruns with half the step.",
            CFL / (1.0 + 1.0 / M0)
        ),
        "Ideal gas with R = 1 for the inviscid case and R = 1/(gamma M0²) at Re = 1600, so that T = 1 there (eq. 33 \
         says the temperature is unity); mu = 1/Re with rho0 = U0 = L = 1."
            .into(),
        "The paper runs 32³ to 128³; this machine runs 16³ and 32³ at the paper size, 64³ on request (--set n=64)."
            .into(),
        "The basis degree is the paper's silent choice (DESIGN.md 2.1); the readings are the paper's scheme with \
         k = 2 and k = 3 and the fixes on top of it: the low-Mach correction of the Riemann states after Thornber \
         et al. 2008 (DESIGN.md 2.2a) and jump damping with the Hermite residual (DESIGN.md 2.2b)."
            .into(),
        "-dEk/dt is differentiated from the sampled Ek; the viscous dissipation from the MLS velocity gradients \
         is shown beside it, not used for the peak."
            .into(),
    ]
}

fn stopped(r: &Run) -> Cell {
    Cell::Text(r.failure.clone().unwrap_or_else(|| "-".into()))
}

/// Rows per reading and resolution: the inviscid energy kept and the
/// Re = 1600 dissipation peak and energy against the DNS.
pub fn readings_section(plan: &Plan, runs: &[Run], dns: &DnsValues) -> Section {
    let mut rows = Vec::new();
    for &reading in &plan.readings {
        for &n in &plan.levels {
            let inviscid = find(runs, reading, Flow::Inviscid, n);
            let viscous = find(runs, reading, Flow::Re1600, n);
            let Some(name) = inviscid.or(viscous).map(|r| r.reading.clone()) else {
                continue;
            };
            let (tp, vp) = viscous.map_or((f64::NAN, f64::NAN), Run::peak_dissipation);
            let ek10 = viscous.map_or(f64::NAN, |r| r.energy_at(T_END));
            let stops: Vec<String> = [inviscid, viscous]
                .into_iter()
                .flatten()
                .filter_map(|r| {
                    Some(format!(
                        "{}: {}",
                        r.variant.flow.label(),
                        r.failure.as_ref()?
                    ))
                })
                .collect();
            rows.push(vec![
                Cell::Text(name),
                Cell::Int(n as i64),
                Cell::Fixed(inviscid.map_or(f64::NAN, Run::final_energy_ratio), 4),
                Cell::Fixed(100.0 * (vp / dns.peak - 1.0), 1),
                Cell::Fixed(tp, 2),
                Cell::Fixed(100.0 * (ek10 / dns.ek10 - 1.0), 1),
                Cell::Text(if stops.is_empty() {
                    "-".into()
                } else {
                    stops.join("; ")
                }),
            ]);
        }
    }
    Section {
        heading: "Which reading reproduces the paper".into(),
        paragraphs: [
            format!(
                "Per reading and resolution: the share of the inviscid vortex's kinetic energy kept at t = {} \
                 (the paper's Fig. 22: the less the scheme dissipates, the more it keeps), and at Re = 1600 the \
                 error of the peak of -dEk/dt, its time and the error of Ek(10) against the 512³ spectral DNS \
                 (peak {:.5} at t = {}, Ek(10) = {}). The default reading is the one with the fewest fixes that \
                 decays monotonically at every resolution, keeps the most energy and comes closest to the DNS.",
                plan.t_end, dns.peak, dns.peak_time, dns.ek10
            ),
            cubic_verdict(plan, runs),
            growth_note(runs),
        ]
        .into_iter()
        .filter(|p| !p.is_empty())
        .collect(),
        tables: vec![Table {
            name: "readings".into(),
            caption: "The readings side by side.".into(),
            columns: [
                "reading",
                "N",
                "inviscid Ek(t_end)/Ek(0)",
                "peak -dEk/dt error %",
                "t peak",
                "Ek(10) error %",
                "stopped",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

/// Whether the paper's scheme with k = 3 keeps more inviscid energy than
/// low-Mach k = 2, at the finest resolution both ran.
fn cubic_verdict(plan: &Plan, runs: &[Run]) -> String {
    let (paper, low_mach) = (Reading::new(3, Fix::None), Reading::new(2, Fix::LowMach));
    plan.levels
        .iter()
        .rev()
        .find_map(|&n| {
            let p = find(runs, paper, Flow::Inviscid, n)?;
            let l = find(runs, low_mach, Flow::Inviscid, n)?;
            let (a, b) = (p.final_energy_ratio(), l.final_energy_ratio());
            if let Some(why) = &p.failure {
                return Some(format!(
                    "At {n}³ the {} stops before t = {} ({why}), so it cannot keep more of the inviscid \
                     vortex's energy than the {}'s {b:.4}: the cubic basis grows a mode once the energy has \
                     decayed (NOTES.md).",
                    p.reading, plan.t_end, l.reading
                ));
            }
            let verdict = if a > b {
                "the cubic basis alone removes the low-Mach dissipation the quadratic basis needs a fix for."
                    .to_string()
            } else {
                format!(
                    "the cubic basis alone does not remove the Rusanov flux's low-Mach dissipation at this \
                     resolution (its jumps scale with the sound speed, c / U = {:.1} here){}",
                    plan::inviscid_sound_speed(),
                    if DEFAULT.fix.low_mach() {
                        ", so the default keeps the low-Mach fix."
                    } else {
                        "."
                    }
                )
            };
            Some(format!(
                "At {n}³ the {} keeps Ek(t_end)/Ek(0) = {a:.4} of the inviscid vortex, {} the {}'s {b:.4}: {verdict}",
                p.reading,
                if a > b { "above" } else { "below" },
                l.reading,
            ))
        })
        .unwrap_or_default()
}

/// The inviscid runs whose kinetic energy rises between two samples by more
/// than the monotonic-decay gate allows: the growing mode of the cubic
/// basis, which the default's jump damping removes.
fn growth_note(runs: &[Run]) -> String {
    let grown: Vec<String> = runs
        .iter()
        .filter(|r| r.is_flow(Flow::Inviscid))
        .filter_map(|r| {
            let rise = history::largest_energy_rise(&r.samples);
            (rise > ENERGY_RISE)
                .then(|| format!("{} at {}³ (up to {rise:.3} Ek(0))", r.reading, r.n))
        })
        .collect();
    if grown.is_empty() {
        return String::new();
    }
    format!(
        "The inviscid kinetic energy rises between samples in {}: a growing mode, not physics (an \
         inviscid vortex can only lose energy to the scheme). The default reading adds jump damping for \
         it.",
        grown.join(", ")
    )
}

pub fn runs_section(runs: &[Run], plan: &Plan, threads: usize) -> Section {
    let rows = runs
        .iter()
        .map(|r| {
            let (dm, de) = history::conservation_drift(&r.samples);
            vec![
                Cell::Text(r.label()),
                Cell::Int(r.n as i64),
                Cell::Fixed(r.final_energy_ratio(), 4),
                Cell::Sci(history::largest_energy_rise(&r.samples)),
                Cell::Sci(dm),
                Cell::Sci(de),
                Cell::Fixed(
                    r.samples
                        .iter()
                        .map(|s| s.stats.max_mach)
                        .fold(0.0, f64::max),
                    3,
                ),
                Cell::Int(r.steps as i64),
                Cell::Fixed(r.wall, 1),
                stopped(r),
            ]
        })
        .collect();
    Section {
        heading: "Runs".into(),
        paragraphs: vec![format!(
            "Ek(t_end)/Ek(0), the largest rise of Ek between samples (sampled every {} time units) relative to Ek(0), \
             the largest relative drift of total mass and energy (the symmetric area conserves both to round-off \
             on a periodic lattice), the largest Mach number, steps, wall time (s, {threads} thread(s)) and why a \
             run stopped early. The time series of every run are in `timeseries-<flow>-k<degree>-<fix>-<N>.csv`.",
            plan.sample
        )],
        tables: vec![Table {
            name: "runs".into(),
            caption: "One row per run.".into(),
            columns: [
                "run",
                "N",
                "Ek(t_end)/Ek(0)",
                "largest Ek rise / Ek(0)",
                "mass drift",
                "energy drift",
                "max Mach",
                "steps",
                "wall s",
                "stopped",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

pub fn peak_section(plan: &Plan, runs: &[Run], dns: &DnsValues) -> Section {
    let mut rows: Vec<Vec<Cell>> = runs
        .iter()
        .filter(|r| r.is_flow(Flow::Re1600))
        .map(|r| {
            let (tp, vp) = r.peak_dissipation();
            vec![
                Cell::Text(r.reading.clone()),
                Cell::Int(r.n as i64),
                Cell::Sci(vp),
                Cell::Fixed(100.0 * (vp / dns.peak - 1.0), 1),
                Cell::Fixed(tp, 2),
                Cell::Fixed(tp - dns.peak_time, 2),
                Cell::Sci(r.energy_at(9.0)),
                Cell::Sci(r.energy_at(10.0)),
            ]
        })
        .collect();
    rows.push(vec![
        Cell::Text("512³ spectral DNS (reference-data)".into()),
        Cell::Int(512),
        Cell::Sci(dns.peak),
        Cell::Fixed(0.0, 1),
        Cell::Fixed(dns.peak_time, 2),
        Cell::Fixed(0.0, 2),
        Cell::Sci(dns.ek9),
        Cell::Sci(dns.ek10),
    ]);
    let reaches_peak = plan.t_end >= T_END - 1e-9;
    Section {
        heading: "Peak dissipation at Re = 1600 against the DNS".into(),
        paragraphs: vec![format!(
            "Peak of -dEk/dt (centred differences of the sampled Ek, refined by a parabola through the largest \
             sample and its neighbours), its relative error (%), its time and the time error, and Ek at t = 9 \
             and 10, against the 512³ spectral DNS (`reference-data/tgv3d-re1600-dns.csv`).{}",
            if reaches_peak {
                ""
            } else {
                " This size stops before the DNS peak: the values are those of the run's window."
            }
        )],
        tables: vec![Table {
            name: "peak-dissipation".into(),
            caption: "Peak dissipation and kinetic energy of the Re = 1600 runs against the DNS.".into(),
            columns: [
                "reading",
                "N",
                "peak -dEk/dt",
                "error %",
                "t peak",
                "t error",
                "Ek(9)",
                "Ek(10)",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

pub fn histories_section(ctx: &Context, runs: &[Run], dns: Option<&[[f64; 4]]>) -> Section {
    let fig_note = match (&ctx.reference_dir, dns) {
        (_, Some(_)) => format!("The DNS curves are read from `{DNS_FILE}` in the reference directory."),
        (Some(d), None) => format!(
            "Skipped: no `{DNS_FILE}` under the reference directory {}, so the Re = 1600 plots have no DNS curve.",
            d.display()
        ),
        (None, None) => "Skipped: no reference directory, so the Re = 1600 plots have no DNS curve.".into(),
    };
    Section {
        heading: "Kinetic energy, dissipation rate and enstrophy (Figs. 22, 23)".into(),
        paragraphs: vec![
            fig_note,
            "Ek and the enstrophy are per unit mass, `sum V rho |u|²/2 / sum V rho` and `sum V rho |omega|²/2 / sum V rho`, \
             the vorticity from the MLS gradients at the particles (`sphmls::turbulence`). At Re = 1600 the \
             dissipation plot also shows the resolved viscous dissipation `<tau : grad u>` from the same gradients \
             minus the pressure dilatation: the gap to -dEk/dt is the scheme's numerical dissipation."
                .into(),
        ],
        tables: Vec::new(),
        figures: Flow::ALL
            .into_iter()
            .flat_map(|flow| flow_figures(flow, runs, dns))
            .collect(),
    }
}

/// Ek, -dEk/dt and enstrophy against t for one flow, every run, with the
/// DNS at Re = 1600.
fn flow_figures(flow: Flow, runs: &[Run], dns: Option<&[[f64; 4]]>) -> Vec<Figure> {
    let runs: Vec<&Run> = runs.iter().filter(|r| r.is_flow(flow)).collect();
    let style = |r: &Run| {
        if r.variant.reading.fix == Fix::None {
            Style::DashedLine
        } else {
            Style::Line
        }
    };
    let label = |r: &Run| format!("{} {}³", r.reading, r.n);
    let series = |f: &dyn Fn(&Run, usize) -> f64| -> Vec<Series> {
        runs.iter()
            .map(|r| Series {
                label: label(r),
                points: (0..r.samples.len())
                    .map(|k| (r.samples[k].t, f(r, k)))
                    .collect(),
                style: style(r),
            })
            .collect()
    };
    let dns_curve = |column: usize| -> Option<Series> {
        let t_max = runs
            .iter()
            .filter_map(|r| r.samples.last())
            .map(|s| s.t)
            .fold(0.0, f64::max);
        (flow == Flow::Re1600).then_some(())?;
        Some(Series {
            label: "512³ spectral DNS".into(),
            points: dns?
                .iter()
                .filter(|row| row[0] <= t_max + 1e-9)
                .step_by(10)
                .map(|row| (row[0], row[column]))
                .collect(),
            style: Style::Markers,
        })
    };
    let mut energy = series(&|r, k| r.samples[k].stats.kinetic_energy);
    let mut rate = series(&|r, k| r.rate[k]);
    let mut enstrophy = series(&|r, k| r.samples[k].stats.enstrophy);
    if flow == Flow::Re1600 {
        for r in &runs {
            rate.push(Series {
                label: format!("{}: <tau:grad u> - <p div u>", label(r)),
                points: r
                    .samples
                    .iter()
                    .map(|s| {
                        (
                            s.t,
                            s.stats.viscous_dissipation - s.stats.pressure_dilatation,
                        )
                    })
                    .collect(),
                style: Style::Markers,
            });
        }
    }
    for (list, column) in [(&mut energy, 1), (&mut rate, 2), (&mut enstrophy, 3)] {
        list.extend(dns_curve(column));
    }
    let fig = if flow == Flow::Inviscid { 22 } else { 23 };
    let make = |what: &str, title: &str, y: &str, series: Vec<Series>| Figure {
        name: format!("fig{fig}-{what}-{}", flow.stem()),
        caption: format!(
            "{title} against t, {}, on a log scale; dashed: the paper's scheme, solid: with a fix.",
            flow.label()
        ),
        plot: Plot::Lines(LinePlot {
            title: format!("{title}, {}", flow.label()),
            x_label: "t".into(),
            y_label: y.into(),
            log_x: false,
            log_y: true,
            series,
            slope_triangles: Vec::new(),
        }),
    };
    vec![
        make("kinetic-energy", "kinetic energy", "Ek", energy),
        make("dissipation", "dissipation rate", "-dEk/dt", rate),
        make("enstrophy", "enstrophy", "enstrophy", enstrophy),
    ]
}

/// Q on one layer at the end, for the finest resolution and the default
/// reading (the last one run where the default is not).
pub fn q_section(plan: &Plan, runs: &[Run]) -> Section {
    let finest = plan.levels.iter().copied().max().unwrap_or(0);
    let shown = if plan.readings.contains(&DEFAULT) {
        Some(DEFAULT)
    } else {
        plan.readings.last().copied()
    };
    let figures = runs
        .iter()
        .filter(|r| r.n == finest && Some(r.variant.reading) == shown)
        .map(|r| Figure {
            name: format!("q-criterion-{}-{}", r.variant.stem(), r.n),
            caption: format!(
                "Q-criterion at t = {} on the particle layer nearest z = pi, {} at {}³.",
                r.samples.last().map_or(0.0, |s| s.t),
                r.label(),
                r.n
            ),
            plot: Plot::Field(FieldPlot {
                title: format!("Q, {}", r.label()),
                value_label: "Q".into(),
                points: r.q_slice.clone(),
                bounds: (0.0, 2.0 * PI, 0.0, 2.0 * PI),
            }),
        })
        .collect();
    Section {
        heading: "Q-criterion (Fig. 24)".into(),
        paragraphs: vec![
            "Q = (|W|² - |S|²)/2 from the MLS velocity gradient, on one particle layer (the paper shows 3D iso-surfaces at 128³)."
                .into(),
        ],
        tables: Vec::new(),
        figures,
    }
}
