//! Case `tgv-3d` (Section 4.7, Figs. 22-24): the 3D Taylor-Green vortex in
//! the periodic cube [0, 2 pi)³, Eulerian, inviscid (eq. 32) and at
//! Re = 1600 (eq. 33), with the paper's Rusanov flux and the low-Mach
//! correction (DESIGN.md 2.2a). The Re = 1600 runs are compared with the
//! 512³ spectral DNS read from the reference directory.

use super::common::{self, Scheme};
use super::history::{self, Sample};
use crate::drive::{loop_parameters, Driver, End, Outcome};
use crate::harness::{
    Case, CaseReport, Cell, Context, Criterion, FieldPlot, Figure, Gate, LinePlot, ParamSpec, Plot,
    Section, Series, Size, Style, Table,
};
use anyhow::{bail, Context as _};
use sphmls::physics::Viscosity;
use sphmls::turbulence::{q_criterion, velocity_gradients};
use sphmls::{
    AreaForm, Cloud, Domain, IdealGas, Primitive, RiemannSolver, SchemeOptions, Simulation,
    Transport,
};
use std::f64::consts::PI;
use std::time::Instant;

/// The 3D Taylor-Green vortex of the paper.
pub struct TaylorGreen3d;

const SIGMA: f64 = 1.5;
/// CFL number of the convective time step (the paper does not give one).
const CFL: f64 = 0.8;
const T_END: f64 = 10.0;
/// Reynolds number, Mach number and Prandtl number of eq. (33).
const RE: f64 = 1600.0;
const M0: f64 = 0.1;
const PRANDTL: f64 = 0.71;
/// Mean pressure and gamma of the inviscid case, eq. (32).
const P0_INVISCID: f64 = 100.0;
const GAMMA_INVISCID: f64 = 5.0 / 3.0;
/// Typed DNS values (peak dissipation, Ek(9), Ek(10)), with their citation.
const DNS_VALUES: &str = include_str!("../../../reference-data/tgv3d-re1600-dns.csv");
/// Wall time of the small size with 2 threads (commit 07e35f3, reports/):
/// the unit of [`TaylorGreen3d::estimated_seconds`].
const SMALL_SECONDS_2_THREADS: f64 = 121.0;
/// The DNS time series under the reference directory.
const DNS_FILE: &str = "tgv_re1600_spectral/spectral_Re1600_512.gdiag";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Flow {
    Inviscid,
    Re1600,
}

impl Flow {
    fn label(self) -> &'static str {
        match self {
            Flow::Inviscid => "inviscid",
            Flow::Re1600 => "Re = 1600",
        }
    }
    fn stem(self) -> &'static str {
        match self {
            Flow::Inviscid => "inviscid",
            Flow::Re1600 => "re1600",
        }
    }
    fn gas(self) -> IdealGas {
        match self {
            Flow::Inviscid => IdealGas {
                gamma: GAMMA_INVISCID,
                gas_constant: 1.0,
            },
            // T = 1 with p = rho R T and rho = gamma M0² p: R = 1 / (gamma M0²).
            Flow::Re1600 => IdealGas {
                gamma: 1.4,
                gas_constant: 1.0 / (1.4 * M0 * M0),
            },
        }
    }

    /// Eqs. (32) and (33).
    fn initial(self, x: &[f64; 3]) -> Primitive<3> {
        let (sx, cx) = x[0].sin_cos();
        let (sy, cy) = x[1].sin_cos();
        let cz = x[2].cos();
        let wave =
            (((2.0 * x[0]).cos() + (2.0 * x[1]).cos()) * (2.0 + (2.0 * x[2]).cos()) - 2.0) / 16.0;
        let u = [sx * cy * cz, -cx * sy * cz, 0.0];
        match self {
            Flow::Inviscid => Primitive {
                rho: 1.0,
                u,
                p: P0_INVISCID + wave,
            },
            Flow::Re1600 => {
                let gamma = self.gas().gamma;
                let p = 1.0 / (gamma * M0 * M0) + wave;
                Primitive {
                    rho: gamma * M0 * M0 * p,
                    u,
                    p,
                }
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Variant {
    flow: Flow,
    riemann: RiemannSolver,
}

impl Variant {
    fn label(&self) -> String {
        format!("{}, {}", self.flow.label(), self.riemann.label())
    }

    /// The scheme of this variant: the plan's, with its flux, gas and viscosity.
    fn options(&self, plan: &Plan) -> anyhow::Result<SchemeOptions> {
        let viscosity = match self.flow {
            Flow::Inviscid => None,
            // mu = rho0 U0 L / Re with rho0 = U0 = L = 1.
            Flow::Re1600 => Some(Viscosity::constant(1.0 / RE, PRANDTL)?),
        };
        Ok(SchemeOptions {
            riemann: self.riemann,
            viscosity,
            gas: self.flow.gas(),
            ..plan.scheme.options(AreaForm::Symmetric)
        })
    }
    fn stem(&self) -> String {
        format!("{}-{}", self.flow.stem(), self.riemann.name())
    }
}

struct Plan {
    levels: Vec<usize>,
    t_end: f64,
    /// Interval of the sampled time series.
    sample: f64,
    cfl: f64,
    riemann: Vec<RiemannSolver>,
    /// Sigma and the basis degree (`--set sigma=`, `--set degree=`).
    scheme: Scheme,
}

fn plan(size: Size) -> Plan {
    let (levels, t_end, sample) = match size {
        // A few steps (about nine at 16³) for the CI gates.
        Size::Quick => (vec![16], 0.1, 0.025),
        Size::Small => (vec![16], T_END, 0.1),
        // 64³ is opt-in: `--set n=64`.
        Size::Paper => (vec![16, 32], T_END, 0.1),
    };
    Plan {
        levels,
        t_end,
        sample,
        cfl: CFL,
        riemann: vec![RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach],
        scheme: Scheme::defaults(SIGMA),
    }
}

fn plan_for(ctx: &Context) -> Plan {
    let mut p = plan(ctx.size);
    if let Some(n) = ctx.int("n") {
        p.levels = vec![n as usize];
    }
    if let Some(t) = ctx.float("t_end") {
        p.t_end = t;
        p.sample = p.sample.min(t / 4.0);
    }
    if let Some(c) = ctx.float("cfl") {
        p.cfl = c;
    }
    if let Some(riemann) = common::riemann_override(ctx) {
        p.riemann = vec![riemann];
    }
    p.scheme = Scheme::new(ctx, SIGMA);
    p
}

/// Particle steps of a plan: n³ particles, t_end / dt steps with
/// dt ~ CFL dx / (|u| + c) on dx = 2 pi / n, for two flows and each flux.
fn work(plan: &Plan) -> f64 {
    let per_run: f64 = plan
        .levels
        .iter()
        .map(|&n| (n as f64).powi(4) * plan.t_end / plan.cfl)
        .sum();
    2.0 * plan.riemann.len() as f64 * per_run
}

struct Run {
    variant: Variant,
    n: usize,
    samples: Vec<Sample>,
    /// -dEk/dt at each sample.
    rate: Vec<f64>,
    /// Q at the particles of the slice nearest z = pi at the end: (x, y, Q).
    q_slice: Vec<(f64, f64, f64)>,
    steps: usize,
    wall: f64,
}

impl Run {
    fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }
    fn energy_at(&self, t: f64) -> f64 {
        self.samples
            .iter()
            .find(|s| (s.t - t).abs() < 1e-9)
            .map_or(f64::NAN, |s| s.stats.kinetic_energy)
    }
    fn final_energy_ratio(&self) -> f64 {
        let e0 = self.samples[0].stats.kinetic_energy;
        self.samples
            .last()
            .map_or(f64::NAN, |s| s.stats.kinetic_energy / e0)
    }
    /// Peak of -dEk/dt, skipping the first sample (one-sided difference).
    fn peak_dissipation(&self) -> (f64, f64) {
        let t = self.times();
        history::peak(&t[1..], &self.rate[1..])
    }
}

/// The checkpoint data of a run: the sample counter, then the samples.
fn encode(k: usize, samples: &[Sample]) -> Vec<f64> {
    let mut data = vec![k as f64];
    data.extend(history::encode(samples));
    data
}

/// The inverse of [`encode`]; `None` if the data do not have its layout.
fn decode(data: &[f64]) -> Option<(usize, Vec<Sample>)> {
    let (&k, rest) = data.split_first()?;
    let (samples, rest) = history::decode(rest)?;
    rest.is_empty().then_some((k as usize, samples))
}

fn run_one(variant: Variant, n: usize, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let gas = variant.flow.gas();
    let domain = Domain::periodic([0.0; 3], [2.0 * PI; 3])?;
    let cloud = Cloud::lattice(domain, [n; 3], plan.scheme.sigma)?;
    let states = cloud
        .x
        .iter()
        .map(|x| gas.conservative(&variant.flow.initial(x)))
        .collect();
    let options = variant.options(plan)?;
    let mut sim = Simulation::new(cloud, states, options, Transport::Eulerian)?;
    let mut samples = vec![Sample::of(&sim, &velocity_gradients(&sim))];
    let mut k = 1;
    let stem = format!("{}-{n}", variant.stem());
    let label = format!(
        "tgv-3d {stem} t_end={} sample={} cfl={}{}",
        plan.t_end,
        plan.sample,
        plan.cfl,
        plan.scheme.changes(SIGMA)
    );
    let end = End::Time(plan.t_end);
    let (mut driver, saved) = Driver::start(ctx, "tgv-3d", &stem, label, &mut sim, end)?;
    if let Some(data) = saved {
        (k, samples) = decode(&data).ok_or_else(|| {
            anyhow::anyhow!("tgv-3d {stem}: the checkpoint's time series is damaged")
        })?;
    }
    let clock = Instant::now();
    while sim.time < plan.t_end * (1.0 - 1e-12) {
        let target = (k as f64 * plan.sample).min(plan.t_end);
        let outcome = driver.advance(&mut sim, target, plan.cfl, &|| encode(k, &samples))?;
        if let Outcome::BlewUp(e) = outcome {
            bail!("tgv-3d {} at {n}³: {e}", variant.label());
        }
        samples.push(Sample {
            t: target,
            ..Sample::of(&sim, &velocity_gradients(&sim))
        });
        k += 1;
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &encode(k, &samples))?;
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    let grads = velocity_gradients(&sim);
    let dx = 2.0 * PI / n as f64;
    let q_slice = sim
        .cloud
        .x
        .iter()
        .zip(&grads)
        .filter(|(x, _)| (x[2] - (PI - 0.5 * dx)).abs() < 0.25 * dx)
        .map(|(x, g)| (x[0], x[1], q_criterion(g)))
        .collect();
    history::write_csv(
        &ctx.case_dir("tgv-3d")
            .join(format!("timeseries-{}-{n}.csv", variant.stem())),
        &samples,
        None,
    )?;
    Ok(Run {
        variant,
        n,
        rate: history::dissipation_rate(&samples),
        samples,
        q_slice,
        steps: sim.steps,
        wall,
    })
}

/// The typed DNS values: `(peak time, peak -dEk/dt, Ek(9), Ek(10))`.
fn dns_values() -> anyhow::Result<(f64, f64, f64, f64)> {
    let mut peak = None;
    let mut ek = (f64::NAN, f64::NAN);
    for line in DNS_VALUES.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let [quantity, time, value] = f[..] else {
            bail!("reference-data/tgv3d-re1600-dns.csv: bad line `{line}`");
        };
        let (t, v): (f64, f64) = (time.parse()?, value.parse()?);
        match quantity {
            "peak dissipation -dEk/dt" => peak = Some((t, v)),
            "kinetic energy" if t == 9.0 => ek.0 = v,
            "kinetic energy" if t == 10.0 => ek.1 = v,
            _ => bail!("reference-data/tgv3d-re1600-dns.csv: unknown quantity `{quantity}`"),
        }
    }
    let (t, v) = peak.context("reference-data/tgv3d-re1600-dns.csv has no peak dissipation")?;
    Ok((t, v, ek.0, ek.1))
}

/// The DNS time series `(t, Ek, -dEk/dt, enstrophy)`, if the reference
/// directory has it.
fn dns_series(ctx: &Context) -> anyhow::Result<Option<Vec<[f64; 4]>>> {
    let Some(dir) = &ctx.reference_dir else {
        return Ok(None);
    };
    let path = dir.join(DNS_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty())
    {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}: bad line `{line}`", path.display()))?;
        if v.iter().any(|x| !x.is_finite()) {
            bail!(
                "{}: line {}: a value is not finite in `{line}`",
                path.display(),
                k + 1
            );
        }
        let [t, e, d, z] = v[..] else {
            bail!("{}: expected 4 columns in `{line}`", path.display());
        };
        rows.push([t, e, d, z]);
    }
    Ok(Some(rows))
}

impl Case for TaylorGreen3d {
    fn name(&self) -> &'static str {
        "tgv-3d"
    }

    fn title(&self) -> &'static str {
        "3D Taylor-Green vortex, inviscid and Re = 1600"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.7, Figs. 22-24"
    }

    fn describe_size(&self, size: Size) -> String {
        let p = plan(size);
        let l: Vec<String> = p.levels.iter().map(|n| format!("{n}³")).collect();
        format!(
            "N = {}, t = 0..{}; inviscid and Re = 1600, Rusanov and low-Mach Rusanov{}",
            l.join(", "),
            p.t_end,
            if size == Size::Paper {
                " (64³ with --set n=64)"
            } else {
                ""
            }
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![
            common::resolution(
                16,
                128,
                "run only this resolution, particles per axis (64 is the opt-in paper level)",
            ),
            common::t_end(
                T_END,
                Some("the size's end time (quick 0.1, small and paper 10)"),
            ),
            common::sigma(SIGMA),
            common::degree(),
            common::jump_damping(0.0),
            common::jump_residual(),
            common::cfl(CFL),
            common::riemann(),
        ];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        plan_for(ctx).scheme.check_neighbours_3d()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let scale = work(&plan_for(ctx)) / work(&plan(Size::Small));
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn estimated_bytes(&self, ctx: &Context) -> Option<f64> {
        let n = plan_for(ctx).levels.into_iter().max()? as f64;
        Some(n * n * n * crate::harness::BYTES_PER_3D_PARTICLE)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = plan_for(ctx);
        let mut runs = Vec::new();
        for flow in [Flow::Inviscid, Flow::Re1600] {
            for &riemann in &plan.riemann {
                for &n in &plan.levels {
                    runs.push(run_one(Variant { flow, riemann }, n, &plan, ctx)?);
                }
            }
        }
        build_report(ctx, &plan, &runs)
    }
}

fn build_report(ctx: &Context, plan: &Plan, runs: &[Run]) -> anyhow::Result<CaseReport> {
    let readings = common::reading_lines(
        runs.iter()
            .map(|r| Ok((r.variant.label(), r.variant.options(plan)?.reading())))
            .collect::<anyhow::Result<Vec<_>>>()?,
    );
    let (dns_t, dns_peak, dns_e9, dns_e10) = dns_values()?;
    let dns = dns_series(ctx)?;
    let mut gates = Vec::new();

    // Per-run summary and the gates every size carries.
    let mut rows = Vec::new();
    for r in runs {
        let rise = history::largest_energy_rise(&r.samples);
        let (dm, de) = history::conservation_drift(&r.samples);
        rows.push(vec![
            Cell::Text(r.variant.label()),
            Cell::Int(r.n as i64),
            Cell::Fixed(r.final_energy_ratio(), 4),
            Cell::Sci(rise),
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
        ]);
        let name = format!("{} {}³", r.variant.label(), r.n);
        gates.push(Gate::new(
            format!("{name}: largest rise of Ek between samples / Ek(0) (monotonic decay)"),
            rise,
            Criterion::AtMost(1e-6),
        ));
        gates.push(Gate::new(
            format!("{name}: relative drift of total mass"),
            dm,
            Criterion::AtMost(1e-12),
        ));
        gates.push(Gate::new(
            format!("{name}: relative drift of total energy"),
            de,
            Criterion::AtMost(1e-12),
        ));
    }
    let summary = Section {
        heading: "Runs".into(),
        paragraphs: vec![format!(
            "Ek(t_end)/Ek(0), the largest rise of Ek between samples (sampled every {} time units) relative to Ek(0), \
             the largest relative drift of total mass and energy (the symmetric area conserves both to round-off \
             on a periodic lattice), the largest Mach number, steps and wall time (s, {} thread(s)). The time series of \
             every run are in `timeseries-<flow>-<flux>-<N>.csv`.",
            plan.sample, ctx.threads
        )],
        tables: vec![Table {
            name: "runs".into(),
            caption: "One row per run.".into(),
            columns: [
                "variant",
                "N",
                "Ek(t_end)/Ek(0)",
                "largest Ek rise / Ek(0)",
                "mass drift",
                "energy drift",
                "max Mach",
                "steps",
                "wall s",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        figures: Vec::new(),
    };

    // Fewer losses with the low-Mach correction: its inviscid Ek stays higher.
    for &n in &plan.levels {
        let find = |riemann| {
            runs.iter().find(|r| {
                r.n == n && r.variant.flow == Flow::Inviscid && r.variant.riemann == riemann
            })
        };
        if let (Some(f), Some(l)) = (
            find(RiemannSolver::Rusanov),
            find(RiemannSolver::RusanovLowMach),
        ) {
            gates.push(Gate::new(
                format!(
                    "inviscid {n}³: Ek loss low-Mach Rusanov / Rusanov at t = {}",
                    plan.t_end
                ),
                (1.0 - l.final_energy_ratio()) / (1.0 - f.final_energy_ratio()),
                Criterion::AtMost(1.0),
            ));
        }
    }

    // Peak dissipation of the Re = 1600 runs against the DNS.
    let mut peak_rows = Vec::new();
    let reaches_peak = plan.t_end >= 10.0 - 1e-9;
    for r in runs.iter().filter(|r| r.variant.flow == Flow::Re1600) {
        let (tp, vp) = r.peak_dissipation();
        peak_rows.push(vec![
            Cell::Text(r.variant.riemann.label().into()),
            Cell::Int(r.n as i64),
            Cell::Sci(vp),
            Cell::Fixed(100.0 * (vp / dns_peak - 1.0), 1),
            Cell::Fixed(tp, 2),
            Cell::Fixed(tp - dns_t, 2),
            Cell::Sci(r.energy_at(9.0)),
            Cell::Sci(r.energy_at(10.0)),
        ]);
    }
    peak_rows.push(vec![
        Cell::Text("512³ spectral DNS (reference-data)".into()),
        Cell::Int(512),
        Cell::Sci(dns_peak),
        Cell::Fixed(0.0, 1),
        Cell::Fixed(dns_t, 2),
        Cell::Fixed(0.0, 2),
        Cell::Sci(dns_e9),
        Cell::Sci(dns_e10),
    ]);
    if reaches_peak && plan.levels.len() >= 2 {
        let (coarse, fine) = (plan.levels[0], plan.levels[plan.levels.len() - 1]);
        for &riemann in &plan.riemann {
            let find = |n, flow| {
                runs.iter()
                    .find(|r| r.n == n && r.variant.flow == flow && r.variant.riemann == riemann)
            };
            if let (Some(c), Some(f)) = (find(coarse, Flow::Re1600), find(fine, Flow::Re1600)) {
                let err = |r: &Run| (r.peak_dissipation().1 / dns_peak - 1.0).abs();
                gates.push(Gate::new(
                    format!(
                        "Re = 1600, {}: peak-dissipation error {fine}³ / {coarse}³",
                        riemann.label()
                    ),
                    err(f) / err(c),
                    Criterion::AtMost(1.0),
                ));
            }
            if let (Some(c), Some(f)) = (find(coarse, Flow::Inviscid), find(fine, Flow::Inviscid)) {
                gates.push(Gate::new(
                    format!(
                        "inviscid, {}: Ek loss at t = 10, {fine}³ / {coarse}³",
                        riemann.label()
                    ),
                    (1.0 - f.final_energy_ratio()) / (1.0 - c.final_energy_ratio()),
                    Criterion::AtMost(1.0),
                ));
            }
        }
    }
    let peak = Section {
        heading: "Peak dissipation at Re = 1600 against the DNS".into(),
        paragraphs: vec![format!(
            "Peak of -dEk/dt (centred differences of the sampled Ek, refined by a parabola through the largest \
             sample and its neighbours), its relative error (%), its time and the time error, and Ek at t = 9 \
             and 10, against the 512³ spectral DNS (0.01286 at t = 8.97, Ek(9) = 0.0864, Ek(10) = 0.0745; \
             `reference-data/tgv3d-re1600-dns.csv`).{}",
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
                "flux",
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
            rows: peak_rows,
        }],
        figures: Vec::new(),
    };

    let mut figures = Vec::new();
    for flow in [Flow::Inviscid, Flow::Re1600] {
        figures.extend(flow_figures(flow, runs, dns.as_deref()));
    }
    let fig_note = match (&ctx.reference_dir, &dns) {
        (_, Some(_)) => format!("The DNS curves are read from `{DNS_FILE}` in the reference directory."),
        (Some(d), None) => format!(
            "Skipped: no `{DNS_FILE}` under the reference directory {}, so the Re = 1600 plots have no DNS curve.",
            d.display()
        ),
        (None, None) => "Skipped: no reference directory, so the Re = 1600 plots have no DNS curve.".into(),
    };
    let histories = Section {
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
        figures,
    };

    let q_figures: Vec<Figure> = runs
        .iter()
        .filter(|r| r.n == *plan.levels.last().unwrap_or(&0))
        .filter(|r| r.variant.riemann == *plan.riemann.last().unwrap_or(&RiemannSolver::Rusanov))
        .map(|r| Figure {
            name: format!("q-criterion-{}-{}", r.variant.stem(), r.n),
            caption: format!(
                "Q-criterion at t = {} on the particle layer nearest z = pi, {} at {}³.",
                plan.t_end,
                r.variant.label(),
                r.n
            ),
            plot: Plot::Field(FieldPlot {
                title: format!("Q, {} t = {}", r.variant.label(), plan.t_end),
                value_label: "Q".into(),
                points: r.q_slice.clone(),
                bounds: (0.0, 2.0 * PI, 0.0, 2.0 * PI),
            }),
        })
        .collect();
    let q = Section {
        heading: "Q-criterion (Fig. 24)".into(),
        paragraphs: vec![
            "Q = (|W|² - |S|²)/2 from the MLS velocity gradient, on one particle layer (the paper shows 3D iso-surfaces at 128³)."
                .into(),
        ],
        tables: Vec::new(),
        figures: q_figures,
    };

    Ok(CaseReport {
        setup: vec![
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
                "Resolutions {}; MLS basis degree {}, cubic-spline weight, sigma = {}, symmetric area, conservative \
                 reconstruction, SSP-RK3 with CFL = {} and the viscous limit; t = 0..{}.",
                plan.levels.iter().map(|n| format!("{n}³")).collect::<Vec<_>>().join(", "),
                plan.scheme.degree,
                plan.scheme.sigma,
                plan.cfl,
                plan.t_end
            ),
            format!(
                "Fluxes: {}.",
                plan.riemann.iter().map(|r| r.label()).collect::<Vec<_>>().join(" and ")
            ),
        ]
        .into_iter()
        .chain(readings)
        .collect(),
        choices: vec![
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
            "Low-Mach correction of the Riemann states after Thornber et al. 2008 (DESIGN.md 2.2a, beyond the paper)."
                .into(),
            "-dEk/dt is differentiated from the sampled Ek; the viscous dissipation from the MLS velocity gradients \
             is shown beside it, not used for the peak."
                .into(),
        ],
        sections: vec![summary, peak, histories, q],
        gates,
    })
}

/// Ek, -dEk/dt and enstrophy against t for one flow, every run, with the
/// DNS at Re = 1600.
fn flow_figures(flow: Flow, runs: &[Run], dns: Option<&[[f64; 4]]>) -> Vec<Figure> {
    let runs: Vec<&Run> = runs.iter().filter(|r| r.variant.flow == flow).collect();
    let style = |r: &Run| {
        if r.variant.riemann == RiemannSolver::Rusanov {
            Style::DashedLine
        } else {
            Style::Line
        }
    };
    let label = |r: &Run| format!("{} {}³", r.variant.riemann.label(), r.n);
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
            "{title} against t, {}, on a log scale; dashed: Rusanov, solid: low-Mach Rusanov.",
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
