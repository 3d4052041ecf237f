//! Case `hit` (Section 4.6, Figs. 19-21): the decay of compressible
//! isotropic turbulence in the periodic cube [0, 2 pi)³, Eulerian, from a
//! seeded random field with `E(k) ~ k^4 exp(-2 (k / k0)^2)` (eq. 30),
//! k0 = 4, M_t0 = 0.4 (eq. 27), dilatational energy fraction 0.2,
//! the density and temperature fluctuations of eq. (31), and the viscosity
//! that gives Re_lambda0 = 2157 (eq. 28); the paper's Rusanov and the low-Mach flux.

use super::common::{self, Scheme};
use super::history::{self, Sample};
use crate::drive::{loop_parameters, Driver, End, Outcome, StepSize};
use crate::harness::{
    Case, CaseReport, Cell, Context, Criterion, Figure, Gate, LinePlot, ParamKind, ParamSpec, Plot,
    Section, Series, Size, Style, Table,
};
use sphmls::physics::{Viscosity, ViscosityLaw};
use sphmls::turbulence::{velocity_gradients, Lattice, Spectrum};
use sphmls::{
    AreaForm, Cloud, Domain, IdealGas, Point, Primitive, RiemannSolver, SchemeOptions, Simulation,
    State, Transport,
};
use std::f64::consts::PI;
use std::time::Instant;

/// Decaying isotropic turbulence of the paper.
pub struct Hit;

const SIGMA: f64 = 1.5;
/// Peak wavenumber of eq. (30).
const K0: f64 = 4.0;
/// Initial turbulent Mach number (eq. 27).
const MT0: f64 = 0.4;
/// Share of the initial kinetic energy in the dilatational velocity.
const CHI: f64 = 0.2;
/// Eq. (31): `rho'²/<rho>²` and `T'²/<T>²`.
const RHO_VARIANCE: f64 = 0.032;
const T_VARIANCE: f64 = 0.005;
/// Initial Taylor-microscale Reynolds number (eq. 28).
const RE_LAMBDA0: f64 = 2157.0;
/// Exponent of the power-law viscosity (DESIGN.md 1).
const MU_EXPONENT: f64 = 0.76;
const PRANDTL: f64 = 0.7;
const GAMMA: f64 = 1.4;
/// Time steps per eddy turnover at 32³ (the paper's dt = 0.05 with tau = 12.5).
const STEPS_PER_TAU_32: usize = 250;
/// Where the paper shows the spectrum (Fig. 20 b).
const SPECTRUM_TIME: f64 = 0.3;
/// Samples of the time series per eddy turnover.
const SAMPLES_PER_TAU: usize = 25;
const SEED: u64 = 2022;
/// Wall time of the small size with 2 threads (commit 07e35f3, reports/):
/// the unit of [`Hit::estimated_seconds`].
const SMALL_SECONDS_2_THREADS: f64 = 29.7;

/// The gas: R = 1 / gamma, so that <c> is about 1 at <T> = 1.
fn gas() -> IdealGas {
    IdealGas {
        gamma: GAMMA,
        gas_constant: 1.0 / GAMMA,
    }
}

/// `lambda0 = 2 / k0`: the Taylor microscale `sqrt(5 int E / int k² E)` of eq. (30).
fn lambda0() -> f64 {
    2.0 / K0
}

/// `u_rms0 = M_t0 / sqrt 3` (eqs. 27, 29 with <c> = 1).
fn u_rms0() -> f64 {
    MT0 / 3f64.sqrt()
}

/// Eddy turnover time `tau = lambda0 / u_rms0`.
fn tau() -> f64 {
    lambda0() / u_rms0()
}

/// `mu0 = <rho> u_rms0 lambda0 / Re_lambda0` (eq. 28), at <T> = 1.
fn mu0() -> f64 {
    u_rms0() * lambda0() / RE_LAMBDA0
}

struct Plan {
    levels: Vec<usize>,
    /// End time in eddy turnovers, or a number of steps at the quick size.
    t_end_tau: f64,
    quick_steps: Option<usize>,
    riemann: Vec<RiemannSolver>,
    seed: u64,
    /// Sigma and the basis degree (`--set sigma=`, `--set degree=`).
    scheme: Scheme,
}

fn plan(size: Size) -> Plan {
    let (levels, t_end_tau, quick_steps) = match size {
        Size::Quick => (vec![16], 0.0, Some(4)),
        Size::Small => (vec![16], 1.0, None),
        // 64³ is opt-in: `--set n=64`.
        Size::Paper => (vec![16, 32], 4.0, None),
    };
    Plan {
        levels,
        t_end_tau,
        quick_steps,
        riemann: vec![RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach],
        seed: SEED,
        scheme: Scheme::defaults(SIGMA),
    }
}

fn plan_for(ctx: &Context) -> Plan {
    let mut p = plan(ctx.size);
    if let Some(n) = ctx.int("n") {
        p.levels = vec![n as usize];
    }
    if let Some(t) = ctx.float("t_end") {
        p.t_end_tau = t;
        p.quick_steps = None;
    }
    if let Some(s) = ctx.int("seed") {
        p.seed = s as u64;
    }
    if let Some(riemann) = common::riemann_override(ctx) {
        p.riemann = vec![riemann];
    }
    p.scheme = Scheme::new(ctx, SIGMA);
    p
}

/// Steps per eddy turnover at n³: 250 at 32³, the CFL number kept (the paper).
fn steps_per_tau(n: usize) -> usize {
    (STEPS_PER_TAU_32 * n).div_ceil(32)
}

/// Steps of a run at n³.
fn total_steps(plan: &Plan, n: usize) -> usize {
    plan.quick_steps
        .unwrap_or((plan.t_end_tau * steps_per_tau(n) as f64).round() as usize)
}

/// Particle steps of a plan: n³ particles times the steps, for each flux.
fn work(plan: &Plan) -> f64 {
    let per_flux: f64 = plan
        .levels
        .iter()
        .map(|&n| (n as f64).powi(3) * total_steps(plan, n) as f64)
        .sum();
    plan.riemann.len() as f64 * per_flux
}

/// The initial cloud at n³ with smoothing lengths `sigma V^(1/3)` and the
/// state: velocity, density and temperature fields from independent seeds
/// derived from `seed`.
pub(crate) fn initial_state(
    n: usize,
    sigma: f64,
    seed: u64,
) -> anyhow::Result<(Cloud<3>, Vec<State<3>>)> {
    let domain = Domain::periodic([0.0; 3], [2.0 * PI; 3])?;
    let cloud = Cloud::lattice(domain, [n; 3], sigma)?;
    let lattice = Lattice::cube(&cloud, n)?;
    let u = lattice.isotropic_velocity(K0, CHI, seed)?;
    let rho = lattice.isotropic_scalar(K0, seed.wrapping_add(1))?;
    let t = lattice.isotropic_scalar(K0, seed.wrapping_add(2))?;
    let gas = gas();
    let rho: Vec<f64> = rho.iter().map(|s| 1.0 + RHO_VARIANCE.sqrt() * s).collect();
    let t: Vec<f64> = t.iter().map(|s| 1.0 + T_VARIANCE.sqrt() * s).collect();
    if let Some(i) = (0..rho.len()).find(|&i| rho[i] <= 0.0 || t[i] <= 0.0) {
        anyhow::bail!("seed {seed}: the random fields give particle {i} a non-positive density or temperature");
    }
    // Scale the velocity (<|u|²> = 1) to M_t0 = sqrt(<|u|²>) / <c>.
    let mean_c = t
        .iter()
        .map(|t| (gas.gamma * gas.gas_constant * t).sqrt())
        .sum::<f64>()
        / t.len() as f64;
    let scale = MT0 * mean_c;
    let states = (0..cloud.len())
        .map(|i| {
            gas.conservative(&Primitive {
                rho: rho[i],
                u: u[i].map(|c| c * scale),
                p: rho[i] * gas.gas_constant * t[i],
            })
        })
        .collect();
    Ok((cloud, states))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Variant {
    n: usize,
    riemann: RiemannSolver,
}

impl Variant {
    fn label(&self) -> String {
        format!("{} {}³", self.riemann.label(), self.n)
    }

    /// The scheme of this variant: the plan's, with its flux, the gas and
    /// the power-law viscosity of Re_lambda0.
    fn options(&self, plan: &Plan) -> anyhow::Result<SchemeOptions> {
        let viscosity = Viscosity::new(
            mu0(),
            ViscosityLaw::PowerLaw {
                reference_temperature: 1.0,
                exponent: MU_EXPONENT,
            },
            PRANDTL,
        )?;
        Ok(SchemeOptions {
            riemann: self.riemann,
            viscosity: Some(viscosity),
            gas: gas(),
            ..plan.scheme.options(AreaForm::Symmetric)
        })
    }
    fn stem(&self) -> String {
        format!("{}-{}", self.riemann.name(), self.n)
    }
}

struct Run {
    variant: Variant,
    samples: Vec<Sample>,
    /// The spectra of sqrt(rho) u at t = 0 and nearest t/tau = 0.3 (or the end), with their t/tau.
    initial_spectrum: Spectrum,
    spectrum: (f64, Spectrum),
    /// Dilatational share of the initial velocity energy.
    initial_dilatational: f64,
    steps: usize,
    max_cfl: f64,
    wall: f64,
}

fn weighted_velocity(states: &[State<3>]) -> Vec<Point<3>> {
    states
        .iter()
        .map(|u| {
            let s = u.rho.sqrt();
            u.mom.map(|m| m / s)
        })
        .collect()
}

/// What a run has gathered by a step: the last step whose samples are taken,
/// the largest CFL number, the samples and the spectrum near t/tau = 0.3
/// once taken.
#[derive(Clone, Debug, Default)]
struct Gathered {
    done: usize,
    max_cfl: f64,
    samples: Vec<Sample>,
    spectrum: Option<(f64, Spectrum)>,
}

impl Gathered {
    /// As checkpoint data: `done`, the CFL number, the samples, then the
    /// spectrum if taken (its t/tau, shell count, wavenumbers, energies).
    fn encode(&self) -> Vec<f64> {
        let mut data = vec![self.done as f64, self.max_cfl];
        data.extend(history::encode(&self.samples));
        if let Some((t, s)) = &self.spectrum {
            data.extend([*t, s.energy.len() as f64]);
            data.extend(&s.wavenumber);
            data.extend(&s.energy);
        }
        data
    }

    /// The inverse of [`Gathered::encode`]; `None` if the data do not have
    /// its layout.
    fn decode(data: &[f64]) -> Option<Self> {
        let [done, max_cfl, rest @ ..] = data else {
            return None;
        };
        let (samples, rest) = history::decode(rest)?;
        let spectrum = match rest {
            [] => None,
            [t, shells, values @ ..] if values.len() == 2 * *shells as usize => {
                let (wavenumber, energy) = values.split_at(*shells as usize);
                Some((
                    *t,
                    Spectrum {
                        wavenumber: wavenumber.to_vec(),
                        energy: energy.to_vec(),
                    },
                ))
            }
            _ => return None,
        };
        Some(Self {
            done: *done as usize,
            max_cfl: *max_cfl,
            samples,
            spectrum,
        })
    }
}

fn run_one(variant: Variant, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let n = variant.n;
    let (cloud, states) = initial_state(n, plan.scheme.sigma, plan.seed)?;
    let lattice = Lattice::cube(&cloud, n)?;
    let velocity: Vec<Point<3>> = states.iter().map(|u| u.mom.map(|m| m / u.rho)).collect();
    let initial_dilatational = lattice.dilatational_fraction(&velocity)?;
    let options = variant.options(plan)?;
    let mut sim = Simulation::new(cloud, states, options, Transport::Eulerian)?;
    let per_tau = steps_per_tau(n);
    let dt = tau() / per_tau as f64;
    let total = total_steps(plan, n);
    let every = if plan.quick_steps.is_some() {
        1
    } else {
        (per_tau / SAMPLES_PER_TAU).max(1)
    };
    let spectrum_step = ((SPECTRUM_TIME * per_tau as f64).round() as usize).min(total);
    let initial_spectrum = lattice.spectrum(&weighted_velocity(&sim.states))?;
    let mut run = Gathered {
        samples: vec![Sample::of(&sim, &velocity_gradients(&sim))],
        ..Gathered::default()
    };
    let stem = variant.stem();
    let label = format!(
        "hit {stem} seed={} steps={total} dt={dt:e}{}",
        plan.seed,
        plan.scheme.changes(SIGMA)
    );
    let (mut driver, saved) = Driver::start(ctx, "hit", &stem, label, &mut sim, End::Steps(total))?;
    if let Some(data) = saved {
        run = Gathered::decode(&data).ok_or_else(|| {
            anyhow::anyhow!("hit {stem}: the checkpoint's time series is damaged")
        })?;
    }
    let clock = Instant::now();
    while run.done < total {
        let step = run.done + 1;
        // A checkpoint written during the step holds the state after it, but
        // not yet its samples: a resumed run takes only those.
        if sim.steps < step {
            // The CFL number of the fixed step: dt / (CFL-1 step).
            run.max_cfl = run.max_cfl.max(dt / sim.stable_dt(1.0));
            let extra = || run.encode();
            let outcome = driver.advance_steps(&mut sim, step, StepSize::Fixed(dt), &extra)?;
            if let Outcome::BlewUp(e) = outcome {
                anyhow::bail!("hit {} at step {step}: {e}", variant.label());
            }
        }
        if step.is_multiple_of(every) || step == total {
            run.samples
                .push(Sample::of(&sim, &velocity_gradients(&sim)));
        }
        if step == spectrum_step {
            run.spectrum = Some((
                sim.time / tau(),
                lattice.spectrum(&weighted_velocity(&sim.states))?,
            ));
        }
        run.done = step;
    }
    let earlier_wall = driver.earlier_wall_seconds();
    driver.finish(&sim, &run.encode())?;
    let wall = earlier_wall + clock.elapsed().as_secs_f64();
    history::write_csv(
        &ctx.case_dir("hit")
            .join(format!("timeseries-{}.csv", variant.stem())),
        &run.samples,
        Some(tau()),
    )?;
    Ok(Run {
        variant,
        spectrum: run
            .spectrum
            .unwrap_or_else(|| (0.0, initial_spectrum.clone())),
        samples: run.samples,
        initial_spectrum,
        initial_dilatational,
        steps: total,
        max_cfl: run.max_cfl,
        wall,
    })
}

/// The largest ratio `E(k + 1) / E(k)` over the upper half of the resolved
/// shells, k0 <= k < n/2: above 1 where energy piles up at the smallest scales.
fn pile_up(spectrum: &Spectrum, n: usize) -> f64 {
    let top = n / 2;
    (K0 as usize..top)
        .map(|k| spectrum.energy[k + 1] / spectrum.energy[k])
        .fold(f64::NEG_INFINITY, f64::max)
}

impl Case for Hit {
    fn name(&self) -> &'static str {
        "hit"
    }

    fn title(&self) -> &'static str {
        "Decay of compressible isotropic turbulence"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.6, Figs. 19-21"
    }

    fn describe_size(&self, size: Size) -> String {
        let p = plan(size);
        let l: Vec<String> = p.levels.iter().map(|n| format!("{n}³")).collect();
        let span = match p.quick_steps {
            Some(s) => format!("{s} steps"),
            None => format!("t/tau = 0..{}", p.t_end_tau),
        };
        format!(
            "N = {}, {span}; Rusanov and low-Mach Rusanov{}",
            l.join(", "),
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
            ParamSpec {
                name: "t_end",
                help: "end time in eddy turnovers t/tau",
                kind: ParamKind::Float {
                    default: 1.0,
                    min: 1e-3,
                    max: 10.0,
                },
                unset: Some("the size's end time (quick: a few steps, small 1, paper 4)"),
            },
            ParamSpec {
                name: "seed",
                help: "seed of the random initial fields (ChaCha8)",
                kind: ParamKind::Int {
                    default: SEED as i64,
                    min: 0,
                    max: i64::MAX,
                },
                unset: None,
            },
            common::sigma(SIGMA),
            common::degree(),
            common::jump_damping(0.0),
            common::jump_residual(),
            common::riemann(),
        ];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        if let Some(n) = ctx.int("n").filter(|&n| n / 2 <= K0 as i64) {
            anyhow::bail!(
                "n = {n} leaves no wavenumber shell k0 <= k < n/2 (k0 = {K0}) for the spectrum \
                 gates; use n >= {}",
                2 * K0 as i64 + 2
            );
        }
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
        for &riemann in &plan.riemann {
            for &n in &plan.levels {
                runs.push(run_one(Variant { n, riemann }, &plan, ctx)?);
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
    let mut gates = Vec::new();

    // Initial conditions, per resolution (the same for both fluxes).
    let mut ic_rows = Vec::new();
    let mut seen = Vec::new();
    for r in runs {
        if seen.contains(&r.variant.n) {
            continue;
        }
        seen.push(r.variant.n);
        let s = &r.samples[0].stats;
        let (num, den) = r
            .initial_spectrum
            .energy
            .iter()
            .zip(&r.initial_spectrum.wavenumber)
            .fold((0.0, 0.0), |(a, b), (e, k)| (a + e, b + k * k * e));
        let lambda = (5.0 * num / den).sqrt();
        ic_rows.push(vec![
            Cell::Int(r.variant.n as i64),
            Cell::Fixed(s.turbulent_mach, 4),
            Cell::Fixed(r.initial_dilatational, 4),
            Cell::Fixed(s.density_rms.powi(2), 4),
            Cell::Fixed(s.temperature_rms.powi(2), 5),
            Cell::Fixed(s.u_rms, 4),
            Cell::Fixed(lambda, 4),
            Cell::Fixed(s.u_rms * lambda / mu0(), 0),
        ]);
        let n = r.variant.n;
        for (what, measured, expected) in [
            ("M_t0", s.turbulent_mach, MT0),
            ("dilatational energy fraction", r.initial_dilatational, CHI),
            ("rho'_rms / <rho>", s.density_rms, RHO_VARIANCE.sqrt()),
            ("T'_rms / <T>", s.temperature_rms, T_VARIANCE.sqrt()),
        ] {
            gates.push(Gate::new(
                format!("{n}³ initial {what}"),
                measured,
                Criterion::WithinRelative {
                    expected,
                    relative: 0.02,
                },
            ));
        }
    }
    let ic = Section {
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
            rows: ic_rows,
        }],
        figures: Vec::new(),
    };

    // Runs and their gates.
    let mut rows = Vec::new();
    for r in runs {
        let rise = history::largest_energy_rise(&r.samples);
        let (dm, de) = history::conservation_drift(&r.samples);
        let last = r.samples.last().map(|s| s.stats);
        let e0 = r.samples[0].stats.kinetic_energy;
        let pile = pile_up(&r.spectrum.1, r.variant.n);
        rows.push(vec![
            Cell::Text(r.variant.label()),
            Cell::Fixed(r.samples.last().map_or(f64::NAN, |s| s.t / tau()), 3),
            Cell::Fixed(last.map_or(f64::NAN, |s| s.kinetic_energy / e0), 4),
            Cell::Fixed(last.map_or(f64::NAN, |s| s.density_rms), 4),
            Cell::Fixed(last.map_or(f64::NAN, |s| s.temperature_rms), 4),
            Cell::Fixed(last.map_or(f64::NAN, |s| s.turbulent_mach), 4),
            Cell::Sci(rise),
            Cell::Fixed(pile, 3),
            Cell::Sci(dm),
            Cell::Sci(de),
            Cell::Fixed(r.max_cfl, 3),
            Cell::Int(r.steps as i64),
            Cell::Fixed(r.wall, 1),
        ]);
        let name = r.variant.label();
        gates.push(Gate::new(
            format!("{name}: largest rise of Ek between samples / Ek(0) (monotonic decay)"),
            rise,
            Criterion::AtMost(1e-6),
        ));
        gates.push(Gate::new(
            format!(
                "{name}: largest E(k+1)/E(k), k0 <= k < N/2, at t/tau = {:.3} (no pile-up)",
                r.spectrum.0
            ),
            pile,
            Criterion::AtMost(1.0),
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
    if plan.levels.len() >= 2 {
        let (coarse, fine) = (plan.levels[0], plan.levels[plan.levels.len() - 1]);
        for &riemann in &plan.riemann {
            let ek = |n| {
                runs.iter()
                    .find(|r| r.variant == Variant { n, riemann })
                    .and_then(|r| {
                        let e0 = r.samples[0].stats.kinetic_energy;
                        r.samples.last().map(|s| s.stats.kinetic_energy / e0)
                    })
            };
            if let (Some(c), Some(f)) = (ek(coarse), ek(fine)) {
                gates.push(Gate::new(
                    format!(
                        "{}: Ek loss at the end, {fine}³ / {coarse}³",
                        riemann.label()
                    ),
                    (1.0 - f) / (1.0 - c),
                    Criterion::AtMost(1.0),
                ));
            }
        }
    }
    let runs_section = Section {
        heading: "Runs".into(),
        paragraphs: vec![format!(
            "At the end of each run: t/tau, Ek/Ek(0), rho'_rms/<rho>, T'_rms/<T>, M_t; the largest rise of Ek between \
             samples relative to Ek(0); the largest E(k+1)/E(k) over k0 <= k < N/2 of the spectrum at t/tau = {SPECTRUM_TIME} \
             (pile-up above 1); the largest relative drift of total mass and energy; the largest CFL number of the \
             fixed step; steps; wall time (s, {} thread(s)). Time series: `timeseries-<flux>-<N>.csv`.",
            ctx.threads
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
    };

    let histories = Section {
        heading: "Kinetic energy and thermodynamic fluctuations (Figs. 19, 20 a)".into(),
        paragraphs: vec![reference_note(ctx)],
        tables: Vec::new(),
        figures: history_figures(runs),
    };
    let spectra = Section {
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
    };

    Ok(CaseReport {
        setup: vec![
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
                 area, conservative reconstruction, SSP-RK3.",
                tau(),
                STEPS_PER_TAU_32,
                steps_per_tau(16),
                plan.levels.iter().map(|n| format!("{n}³")).collect::<Vec<_>>().join(", "),
                plan.scheme.degree,
                plan.scheme.sigma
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
            "Low-Mach correction of the Riemann states after Thornber et al. 2008 (DESIGN.md 2.2a, beyond the paper).".into(),
        ],
        sections: vec![ic, runs_section, histories, spectra],
        gates,
    })
}

/// Which reference curves apply: none of those stored is this case.
fn reference_note(ctx: &Context) -> String {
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
        "The figures therefore show this scheme's runs only, one curve per resolution and flux.",
    );
    note
}

fn history_figures(runs: &[Run]) -> Vec<Figure> {
    let style = |r: &Run| {
        if r.variant.riemann == RiemannSolver::Rusanov {
            Style::DashedLine
        } else {
            Style::Line
        }
    };
    let series = |f: &dyn Fn(&Sample, &Sample) -> f64| -> Vec<Series> {
        runs.iter()
            .map(|r| Series {
                label: r.variant.label(),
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
        caption: format!("{title} against t/tau; dashed: Rusanov, solid: low-Mach Rusanov."),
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

fn spectrum_figure(runs: &[Run]) -> Figure {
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
            label: format!("{}, t/tau = {:.3}", r.variant.label(), r.spectrum.0),
            points: shells(&r.spectrum.1, r.variant.n),
            style: if r.variant.riemann == RiemannSolver::Rusanov {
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

#[cfg(test)]
mod tests {
    use super::*;
    use sphmls::turbulence::FlowStatistics;

    /// The initial conditions: the spectrum shape of eq. (30) on every
    /// resolved shell, the dilatational fraction, M_t0 and the rms values of
    /// eq. (31), each within 2%.
    #[test]
    fn initial_conditions_have_the_prescribed_spectrum_and_fluctuations() {
        let n = 16;
        let (cloud, states) = initial_state(n, SIGMA, SEED).unwrap();
        let lattice = Lattice::cube(&cloud, n).unwrap();
        let velocity: Vec<Point<3>> = states.iter().map(|u| u.mom.map(|m| m / u.rho)).collect();
        let spectrum = lattice.spectrum(&velocity).unwrap();
        let shape = |k: f64| k.powi(4) * (-2.0 * (k / K0).powi(2)).exp();
        let peak = spectrum.energy[K0 as usize] / shape(K0);
        for k in 1..n / 2 {
            let ratio = spectrum.energy[k] / (peak * shape(k as f64));
            assert!((ratio - 1.0).abs() < 0.02, "shell {k}: {ratio}");
        }
        let chi = lattice.dilatational_fraction(&velocity).unwrap();
        assert!((chi / CHI - 1.0).abs() < 0.02, "{chi}");
        let options = SchemeOptions {
            gas: gas(),
            ..SchemeOptions::default()
        };
        let sim = Simulation::new(cloud, states, options, Transport::Eulerian).unwrap();
        let s = FlowStatistics::of(&sim);
        assert!((s.turbulent_mach / MT0 - 1.0).abs() < 0.02, "{s:?}");
        assert!(
            (s.density_rms / RHO_VARIANCE.sqrt() - 1.0).abs() < 0.02,
            "{s:?}"
        );
        assert!(
            (s.temperature_rms / T_VARIANCE.sqrt() - 1.0).abs() < 0.02,
            "{s:?}"
        );
        // Seeded: the same seed gives the same state, another seed another one.
        assert_eq!(
            initial_state(8, SIGMA, 5).unwrap().1,
            initial_state(8, SIGMA, 5).unwrap().1
        );
        assert_ne!(
            initial_state(8, SIGMA, 5).unwrap().1,
            initial_state(8, SIGMA, 6).unwrap().1
        );
    }
}
