//! The hit report: set-up, the readings table, the initial conditions, the
//! runs, the decay histories (Figs. 19, 20 a) and the spectrum (Fig. 20 b).

use super::super::common;
use super::super::history::{self, Sample};
use super::super::readings::{self, Fix};
use super::gates::first_per_resolution;
use super::plan::{steps_per_tau, Plan, DEFAULT, SPECTRUM_TIME, STEPS_PER_TAU_32};
use super::run::Run;
use super::setup::{
    lambda0, mu0, tau, u_rms0, CHI, GAMMA, K0, MT0, MU_EXPONENT, PRANDTL, RE_LAMBDA0, RHO_VARIANCE,
    T_VARIANCE,
};
use crate::harness::{Cell, Context, Figure, LinePlot, Plot, Section, Series, Style, Table};
use sphmls::turbulence::Spectrum;

/// The set-up lines of `runs` as `plan`; `ranks`: the number of MPI ranks
/// of a run on several (`mpiexec -n N`).
pub fn setup(plan: &Plan, runs: &[Run], ranks: Option<usize>) -> Vec<String> {
    let mut lines = vec![
        "Periodic cube [0, 2 pi)³, cell-centred lattice, Eulerian (w = 0).".into(),
        format!(
            "Initial velocity: random, seeded (ChaCha8, seed {}), E(k) ~ k^4 exp(-2 (k/k0)²) with k0 = {K0} at every \
             shell (eq. 30), solenoidal plus dilatational with dilatational energy fraction {CHI}, scaled to \
             M_t0 = {MT0} (eq. 27).",
            plan.seed
        ),
        format!(
            "Density and temperature: <rho> = <T> = 1 plus independent random fields with the same spectrum shape, \
             rho'²/<rho>² = {RHO_VARIANCE}, T'²/<T>² = {T_VARIANCE} (eq. 31); p = rho R T with R = 1/gamma, gamma = {GAMMA}."
        ),
        format!(
            "Viscosity mu = mu0 (T/<T>)^{MU_EXPONENT}, mu0 = <rho> u_rms0 lambda0 / Re_lambda0 = {:.4e} (eq. 28, \
             Re_lambda0 = {RE_LAMBDA0}, lambda0 = 2/k0, u_rms0 = M_t0 <c>/sqrt 3 = {:.4}), Pr = {PRANDTL}.",
            mu0(),
            u_rms0()
        ),
        format!(
            "Eddy turnover time tau = lambda0 / u_rms0 = {:.4}; fixed dt = tau/{} at 32³, with the CFL number kept at \
             other resolutions (dt = tau/{} at 16³); resolutions {}; MLS basis degree {}, sigma = {}, symmetric \
             area, SSP-RK3.",
            tau(),
            STEPS_PER_TAU_32,
            steps_per_tau(16),
            plan.levels.iter().map(|n| format!("{n}³")).collect::<Vec<_>>().join(", "),
            readings::degrees(&plan.readings),
            plan.choices.sigma
        ),
    ];
    lines.extend(common::reading_lines(runs.iter().filter_map(|r| {
        let options = r.variant.options(plan).ok()?;
        Some((format!("{}³", r.variant.n), options.reading()))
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
        "tau = lambda0 / u_rms0 [choice]: the paper gives tau = 12.5 and dt = 0.05 at 32³ in units it does not \
         state; we keep its 250 steps per eddy turnover at 32³ and its constant CFL at finer resolutions."
            .into(),
        "Units <rho> = <T> = 1 and R = 1/gamma, so <c> is about 1; lambda0 = 2/k0 is the Taylor microscale of the \
         continuous spectrum (eq. 30), used with u_rms0 for mu0 and tau. The discrete lambda is in the table."
            .into(),
        "Each Fourier mode of shell k gets the amplitude sqrt(E(k)/N_k) with a random direction and phase, so the \
         initial spectrum has exactly the shape of eq. (30) on every shell; modes with a Nyquist component are empty."
            .into(),
        "The paper gives only the rms of the density and temperature fluctuations (eq. 31): we take them as \
         independent random fields with the velocity's spectrum shape, so the pressure is not in acoustic \
         equilibrium at t = 0."
            .into(),
        format!("Power-law exponent {MU_EXPONENT} (DESIGN.md 1) and Pr = {PRANDTL}: the paper gives neither for this case."),
        "The basis degree is the paper's silent choice (DESIGN.md 2.1); the readings are the paper's scheme with \
         k = 2 and k = 3 and the fixes on top of it: the low-Mach correction of the Riemann states after Thornber \
         et al. 2008 (DESIGN.md 2.2a) and jump damping with the Hermite residual (DESIGN.md 2.2b)."
            .into(),
    ]
}

/// Ek/Ek(0) of a run at the sample nearest t/tau, NaN past its end.
fn energy_at(r: &Run, t_tau: f64) -> f64 {
    let e0 = r.samples[0].stats.kinetic_energy;
    r.samples
        .iter()
        .find(|s| (s.t / tau() - t_tau).abs() < 0.5 / steps_per_tau(r.variant.n) as f64)
        .map_or(f64::NAN, |s| s.stats.kinetic_energy / e0)
}

/// Rows per reading and resolution: the energy kept at t/tau = 1 and at the
/// end, the density fluctuation, the spectrum's pile-up.
pub fn readings_section(plan: &Plan, runs: &[Run]) -> Section {
    let mut rows = Vec::new();
    for &reading in &plan.readings {
        for r in runs.iter().filter(|r| r.variant.reading == reading) {
            let last = r.samples.last().map(|s| s.stats);
            rows.push(vec![
                Cell::Text(r.reading.clone()),
                Cell::Int(r.variant.n as i64),
                Cell::Fixed(energy_at(r, 1.0), 4),
                Cell::Fixed(r.final_energy_ratio(), 4),
                Cell::Fixed(last.map_or(f64::NAN, |s| s.density_rms), 4),
                Cell::Fixed(r.pile_up(), 3),
                Cell::Text(r.failure.clone().unwrap_or_else(|| "-".into())),
            ]);
        }
    }
    Section {
        heading: "Which reading reproduces the paper".into(),
        paragraphs: vec![format!(
            "Per reading and resolution: Ek/Ek(0) at t/tau = 1 and at the end (t/tau = {}), rho'_rms/<rho> at the \
             end and the largest E(k+1)/E(k) over k0 <= k < N/2 at t/tau = {SPECTRUM_TIME}. The paper's reference \
             curve (its ref. [69]) is not public, so no run here is measured against it: the table shows how much \
             each reading dissipates and whether its spectrum piles up. The default is tgv-3d's, where the DNS \
             decides.",
            plan.quick_steps.map_or(plan.t_end_tau, |s| s as f64 / steps_per_tau(16) as f64)
        )],
        tables: vec![Table {
            name: "readings".into(),
            caption: "The readings side by side.".into(),
            columns: [
                "reading",
                "N",
                "Ek/Ek(0) at t/tau = 1",
                "Ek/Ek(0) at the end",
                "rho'_rms at the end",
                "largest E(k+1)/E(k)",
                "stopped",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

pub fn initial_section(runs: &[Run]) -> Section {
    let rows = first_per_resolution(runs)
        .into_iter()
        .map(|r| {
            let s = &r.samples[0].stats;
            let (num, den) = r
                .initial_spectrum
                .energy
                .iter()
                .zip(&r.initial_spectrum.wavenumber)
                .fold((0.0, 0.0), |(a, b), (e, k)| (a + e, b + k * k * e));
            let lambda = (5.0 * num / den).sqrt();
            vec![
                Cell::Int(r.variant.n as i64),
                Cell::Fixed(s.turbulent_mach, 4),
                Cell::Fixed(r.initial_dilatational, 4),
                Cell::Fixed(s.density_rms.powi(2), 4),
                Cell::Fixed(s.temperature_rms.powi(2), 5),
                Cell::Fixed(s.u_rms, 4),
                Cell::Fixed(lambda, 4),
                Cell::Fixed(s.u_rms * lambda / mu0(), 0),
            ]
        })
        .collect();
    Section {
        heading: "Initial conditions".into(),
        paragraphs: vec![format!(
            "Measured on the initial particle state: M_t = sqrt(<u'.u'>)/<c> (eq. 27), the dilatational share of the \
             velocity energy (Helmholtz split on the lattice), rho'²/<rho>² and T'²/<T>² (eq. 31), u_rms (eq. 29), \
             the Taylor microscale sqrt(5 int E / int k² E) of the discrete spectrum and the Re_lambda it gives \
             with mu0 = {:.4e} (targets {MT0}, {CHI}, {RHO_VARIANCE}, {T_VARIANCE}, {:.4}, lambda0 = 2/k0 = {}, \
             Re_lambda0 = {RE_LAMBDA0}).",
            mu0(),
            u_rms0(),
            lambda0()
        )],
        tables: vec![Table {
            name: "initial-conditions".into(),
            caption: "Initial-condition statistics per resolution.".into(),
            columns: [
                "N",
                "M_t",
                "dilatational fraction",
                "rho'²/<rho>²",
                "T'²/<T>²",
                "u_rms",
                "lambda",
                "Re_lambda",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

pub fn runs_section(runs: &[Run], threads: usize) -> Section {
    let rows = runs
        .iter()
        .map(|r| {
            let (dm, de) = history::conservation_drift(&r.samples);
            let last = r.samples.last().map(|s| s.stats);
            let e0 = r.samples[0].stats.kinetic_energy;
            vec![
                Cell::Text(r.label()),
                Cell::Fixed(r.samples.last().map_or(f64::NAN, |s| s.t / tau()), 3),
                Cell::Fixed(last.map_or(f64::NAN, |s| s.kinetic_energy / e0), 4),
                Cell::Fixed(last.map_or(f64::NAN, |s| s.density_rms), 4),
                Cell::Fixed(last.map_or(f64::NAN, |s| s.temperature_rms), 4),
                Cell::Fixed(last.map_or(f64::NAN, |s| s.turbulent_mach), 4),
                Cell::Sci(history::largest_energy_rise(&r.samples)),
                Cell::Fixed(r.pile_up(), 3),
                Cell::Sci(dm),
                Cell::Sci(de),
                Cell::Fixed(r.max_cfl, 3),
                Cell::Int(r.steps as i64),
                Cell::Fixed(r.wall, 1),
            ]
        })
        .collect();
    Section {
        heading: "Runs".into(),
        paragraphs: vec![format!(
            "At the end of each run: t/tau, Ek/Ek(0), rho'_rms/<rho>, T'_rms/<T>, M_t; the largest rise of Ek between \
             samples relative to Ek(0); the largest E(k+1)/E(k) over k0 <= k < N/2 of the spectrum at t/tau = {SPECTRUM_TIME} \
             (pile-up above 1); the largest relative drift of total mass and energy; the largest CFL number of the \
             fixed step; steps; wall time (s, {threads} thread(s)). Time series: `timeseries-k<degree>-<fix>-<N>.csv`."
        )],
        tables: vec![Table {
            name: "runs".into(),
            caption: "One row per run.".into(),
            columns: [
                "run",
                "t/tau",
                "Ek/Ek(0)",
                "rho'_rms",
                "T'_rms",
                "M_t",
                "largest Ek rise",
                "largest E(k+1)/E(k)",
                "mass drift",
                "energy drift",
                "max CFL",
                "steps",
                "wall s",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    }
}

pub fn histories_section(ctx: &Context, runs: &[Run]) -> Section {
    Section {
        heading: "Kinetic energy and thermodynamic fluctuations (Figs. 19, 20 a)".into(),
        paragraphs: vec![reference_note(ctx)],
        tables: Vec::new(),
        figures: history_figures(runs),
    }
}

pub fn spectrum_section(runs: &[Run]) -> Section {
    Section {
        heading: format!("Energy spectrum at t/tau = {SPECTRUM_TIME} (Fig. 20 b)"),
        paragraphs: vec![
            "E(k) of sqrt(rho) u (the paper's E = rho |u|², halved so that sum_k E(k) = <rho |u|²>/2), summed over the \
             shells round(|k|) = k of the particle lattice (`sphmls::turbulence::Lattice::spectrum`), with the \
             initial spectrum and a k^-5/3 line through the spectrum at k0. Shells beyond N/2 hold only the corners \
             of the cube and are not drawn."
                .into(),
        ],
        tables: Vec::new(),
        figures: vec![spectrum_figure(runs)],
    }
}

/// Which reference curves apply: none of those stored is this case.
pub fn reference_note(ctx: &Context) -> String {
    let present = |dir: &str| {
        ctx.reference_dir
            .as_ref()
            .is_some_and(|d| d.join(dir).is_dir())
    };
    let mut note = String::from(
        "The paper compares with a sixth-order compact-difference solution (its ref. [69]) of case 6 of \
         Spyropoulos and Blaisdell (ref. [64]); that curve is not public. ",
    );
    if present("hit_spyropoulos_jaxfluids") {
        note.push_str(
            "Skipped: `hit_spyropoulos_jaxfluids` holds cases 1-3 of ref. [64] (density rms only, other M_t0 and \
             Re_lambda0), not case 6. ",
        );
    }
    if present("hit_pelec") {
        note.push_str(
            "Skipped: `hit_pelec` holds the curves of Movahed's runs at M_t0 = 0.1, not this case. ",
        );
    }
    if ctx.reference_dir.is_none() {
        note.push_str("No reference directory was given. ");
    }
    note.push_str(
        "The figures therefore show this scheme's runs only, one curve per resolution and reading.",
    );
    note
}

pub fn history_figures(runs: &[Run]) -> Vec<Figure> {
    let style = |r: &Run| {
        if r.variant.reading.fix == Fix::None {
            Style::DashedLine
        } else {
            Style::Line
        }
    };
    let series = |f: &dyn Fn(&Sample, &Sample) -> f64| -> Vec<Series> {
        runs.iter()
            .map(|r| Series {
                label: r.label(),
                points: r
                    .samples
                    .iter()
                    .map(|s| (s.t / tau(), f(s, &r.samples[0])))
                    .collect(),
                style: style(r),
            })
            .collect()
    };
    let make = |name: &str, title: &str, y: &str, series: Vec<Series>| Figure {
        name: name.into(),
        caption: format!("{title} against t/tau; dashed: the paper's scheme, solid: with a fix."),
        plot: Plot::Lines(LinePlot {
            title: title.into(),
            x_label: "t / tau".into(),
            y_label: y.into(),
            log_x: false,
            log_y: false,
            series,
            slope_triangles: Vec::new(),
        }),
    };
    vec![
        make(
            "fig19-kinetic-energy",
            "kinetic energy / Ek(0)",
            "Ek / Ek(0)",
            series(&|s, s0| s.stats.kinetic_energy / s0.stats.kinetic_energy),
        ),
        make(
            "fig19-density-rms",
            "density fluctuation rho'_rms / <rho>",
            "rho'_rms / <rho>",
            series(&|s, _| s.stats.density_rms),
        ),
        make(
            "fig20-temperature-rms",
            "temperature fluctuation T'_rms / <T>",
            "T'_rms / <T>",
            series(&|s, _| s.stats.temperature_rms),
        ),
        make(
            "turbulent-mach",
            "turbulent Mach number",
            "M_t",
            series(&|s, _| s.stats.turbulent_mach),
        ),
    ]
}

pub fn spectrum_figure(runs: &[Run]) -> Figure {
    let shells = |s: &Spectrum, n: usize| -> Vec<(f64, f64)> {
        (1..=n / 2)
            .map(|k| (s.wavenumber[k], s.energy[k]))
            .collect()
    };
    let mut series = Vec::new();
    let mut at = 0.0;
    for r in runs {
        at = r.spectrum.0;
        series.push(Series {
            label: format!("{}, t/tau = {:.3}", r.label(), r.spectrum.0),
            points: shells(&r.spectrum.1, r.variant.n),
            style: if r.variant.reading.fix == Fix::None {
                Style::DashedLine
            } else {
                Style::LineMarkers
            },
        });
    }
    if let Some(r) = runs.iter().max_by_key(|r| r.variant.n) {
        series.push(Series {
            label: format!("initial, {}³", r.variant.n),
            points: shells(&r.initial_spectrum, r.variant.n),
            style: Style::Markers,
        });
        let k0 = K0 as usize;
        let anchor = r.spectrum.1.energy[k0];
        series.push(Series {
            label: "k^-5/3".into(),
            points: (k0..=r.variant.n / 2)
                .map(|k| (k as f64, anchor * (k as f64 / K0).powf(-5.0 / 3.0)))
                .collect(),
            style: Style::DashedLine,
        });
    }
    Figure {
        name: "fig20-spectrum".into(),
        caption: format!(
            "Energy spectrum E(k) of sqrt(rho) u at t/tau = {at:.3} (the step nearest {SPECTRUM_TIME}, or the end of a \
             shorter run), the initial spectrum and a k^-5/3 line."
        ),
        plot: Plot::Lines(LinePlot {
            title: "energy spectrum".into(),
            x_label: "k".into(),
            y_label: "E(k)".into(),
            log_x: true,
            log_y: true,
            series,
            slope_triangles: Vec::new(),
        }),
    }
}
