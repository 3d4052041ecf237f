//! Case `mls-1d` (Section 4.1, Figs. 5-8): accuracy of the MLS reconstruction
//! of `u = sin(2 pi x)` on [0, 4], its sigma sweep and neighbour counts.

use super::mls_accuracy::{
    cloud, measure, neighbour_counts, report_study, study, CloudKind, Quantity, QuantitySpec, SEED,
};
use crate::cases::params;
use crate::harness::{
    Case, CaseReport, Cell, Context, Criterion, Figure, Gate, LinePlot, ParamKind, ParamSpec, Plot,
    Section, Series, Size, Style, Table,
};
use sphmls::{Cloud, Domain};

/// The 1D MLS accuracy test of the paper.
pub struct Mls1d;

fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![32, 64, 128],
        Size::Small => vec![32, 64, 128, 256],
        Size::Paper => vec![16, 32, 64, 128, 256, 512],
    }
}

/// Sigma step of the sweep on [1, 3] at N = 128, and of the threshold search.
fn sweep_step(size: Size) -> f64 {
    match size {
        Size::Quick => 0.05,
        Size::Small | Size::Paper => 0.01,
    }
}

/// Number of random clouds (seeds) over which the smallest working sigma is searched.
fn threshold_seeds(size: Size) -> u64 {
    match size {
        Size::Quick => 4,
        Size::Small => 50,
        Size::Paper => 200,
    }
}

const SWEEP_N: usize = 128;

/// Wall time of the small size with 2 threads on this 2-core machine:
/// the unit of [`Mls1d::estimated_seconds`].
const SMALL_SECONDS_2_THREADS: f64 = 0.94;

/// The parameters of the convergence study of mls-1d and mls-2d.
pub(super) fn study_parameters() -> Vec<ParamSpec> {
    vec![
        ParamSpec {
            name: params::SIGMA.name(),
            help: "run the convergence study at this sigma only",
            kind: ParamKind::Float {
                default: 1.5,
                min: 0.1,
                max: 4.0,
            },
            unset: Some("the study runs sigma = 1.5 and 2.0"),
        },
        ParamSpec {
            name: params::DEGREE.name(),
            help: "basis degree of the convergence study",
            kind: ParamKind::Int {
                default: 2,
                min: 1,
                max: 3,
            },
            unset: Some("the study runs degrees 2 and 3"),
        },
    ]
}

/// The basis degrees and sigmas the convergence study runs: the `degree` and
/// `sigma` overrides, or k = 2, 3 and sigma = 1.5, 2.0.
pub(super) fn study_configs(ctx: &Context) -> (Vec<usize>, Vec<f64>) {
    let degrees = ctx
        .get(&params::DEGREE)
        .map_or(vec![2, 3], |k| vec![k as usize]);
    let sigmas = ctx.get(&params::SIGMA).map_or(vec![1.5, 2.0], |s| vec![s]);
    (degrees, sigmas)
}

/// Drops the sigma = 1.5 against 2.0 section of [`report_study`] when the
/// study ran fewer than two sigmas: it would compare nothing.
pub(super) fn drop_empty_comparison(sections: &mut Vec<Section>, sigmas: &[f64]) {
    if sigmas.len() < 2 {
        sections.retain(|s| s.tables.iter().all(|t| t.name != "sigma-comparison"));
    }
}

fn midpoint_quantities() -> Vec<QuantitySpec<1>> {
    vec![
        QuantitySpec {
            name: "u",
            quantity: Quantity::derivative(0),
            order: 0,
            min_degree: 1,
        },
        QuantitySpec {
            name: "u'",
            quantity: Quantity::derivative(1),
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "u''",
            quantity: Quantity::derivative(2),
            order: 2,
            min_degree: 2,
        },
    ]
}

fn particle_quantities() -> Vec<QuantitySpec<1>> {
    vec![
        QuantitySpec {
            name: "u'",
            quantity: Quantity::derivative(1),
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "u''",
            quantity: Quantity::derivative(2),
            order: 2,
            min_degree: 2,
        },
        QuantitySpec {
            name: "u'''",
            quantity: Quantity::derivative(3),
            order: 3,
            min_degree: 3,
        },
    ]
}

impl Case for Mls1d {
    fn name(&self) -> &'static str {
        "mls-1d"
    }

    fn title(&self) -> &'static str {
        "MLS reconstruction accuracy in 1D"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.1, Figs. 5-8"
    }

    fn describe_size(&self, size: Size) -> String {
        let l = levels(size);
        format!(
            "N = {:?}, bases k = 2, 3, sigma 1.5 and 2.0, uniform and random; sigma sweep [1, 3] step {} at N = {SWEEP_N}; threshold over {} seeds",
            l,
            sweep_step(size),
            threshold_seeds(size)
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        study_parameters()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        // The smallest-sigma search over random clouds takes most of the time.
        let scale = threshold_seeds(ctx.size) as f64 / threshold_seeds(Size::Small) as f64;
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let levels = levels(ctx.size);
        let (degrees, sigmas) = study_configs(ctx);
        let curves = study::<1>(
            &levels,
            &degrees,
            &sigmas,
            &midpoint_quantities(),
            &particle_quantities(),
        )?;
        let (mut sections, mut gates) = report_study(&curves, &levels, |n| 4.0 / n as f64);
        drop_empty_comparison(&mut sections, &sigmas);
        let (sweep, threshold_gate) = sigma_sweep(ctx.size)?;
        sections.push(sweep);
        gates.push(threshold_gate);
        Ok(CaseReport {
            setup: vec![
                "Domain [0, 4], periodic; u(x) = sin(2 pi x) (eq. 18).".into(),
                format!("Resolutions N = {levels:?} particles, dx = 4/N, V = dx, h = sigma V (eq. 8)."),
                format!(
                    "Uniform lattice x_i = (i + 1/2) dx; random cloud: each x_i perturbed uniformly in [-V/2, V/2] \
                     (ChaCha8, seed {SEED} + N)."
                ),
                "Complete polynomial bases of degree k = 2 (quadratic) and 3 (cubic); support |x_j - x_i| <= 2 h_i.".into(),
                "Errors: L2^N = root mean square over the evaluation points. Midpoints: x_ij = (x_i + x_j)/2 for every \
                 neighbour j != i, reconstructed with i's fit (eqs. 19-21). Particles: i's fit at x_i (eqs. 22-24)."
                    .into(),
            ],
            choices: vec![
                "Weight: cubic spline M4 with support q < 2 (DESIGN.md 2.1 [choice]; the paper's ref. [36] weight is not given).".into(),
                "The domain is periodic (the paper does not say). On a bounded [0, 4] the cubic basis at sigma = 1.5 is \
                 singular at the end particles (three weighted points for four terms), yet the paper shows u''' at \
                 sigma = 1.5, so its test cannot have been bounded with a support of 2h."
                    .into(),
                "A moment matrix is singular when a Cholesky pivot falls below 1e-10 of its diagonal entry.".into(),
            ],
            sections,
            gates,
        })
    }
}

/// The sigma sweep of Fig. 7, the neighbour counts of Fig. 8, and the smallest
/// sigma at which every reconstruction on a random cloud works.
fn sigma_sweep(size: Size) -> anyhow::Result<(Section, Gate)> {
    let step = sweep_step(size);
    let steps = (2.0 / step).round() as usize;
    let sigmas: Vec<f64> = (0..=steps).map(|k| 1.0 + k as f64 * step).collect();
    let mut figures = Vec::new();
    let mut count_series: Vec<Series> = Vec::new();
    let mut count_rows = Vec::new();
    for kind in [CloudKind::Uniform, CloudKind::Random] {
        let sweep = Sweep::run(kind, &sigmas)?;
        count_rows.extend(count_rows_at_paper_sigmas(kind, &sigmas, &sweep));
        figures.push(sweep_figure(kind, sweep.errors));
        match kind {
            CloudKind::Uniform => count_series.push(Series {
                label: "uniform".into(),
                points: sweep.max,
                style: Style::Line,
            }),
            CloudKind::Random => {
                count_series.push(Series {
                    label: "random mean".into(),
                    points: sweep.mean,
                    style: Style::Line,
                });
                count_series.push(Series {
                    label: "random min".into(),
                    points: sweep.min,
                    style: Style::DashedLine,
                });
                count_series.push(Series {
                    label: "random max".into(),
                    points: sweep.max,
                    style: Style::DashedLine,
                });
            }
        }
    }
    figures.push(Figure {
        name: "neighbour-counts".into(),
        caption: format!(
            "Neighbours per particle (self included) against sigma, N = {SWEEP_N} (Fig. 8). Uniform: the interior count."
        ),
        plot: Plot::Lines(LinePlot {
            title: "neighbours per particle".into(),
            x_label: "sigma".into(),
            y_label: "neighbours".into(),
            log_x: false,
            log_y: false,
            series: count_series,
            slope_triangles: Vec::new(),
        }),
    });

    let (main, spread) = smallest_working_sigma(size)?;
    let section = Section {
        heading: "sigma sweep and neighbour counts (Figs. 7-8)".into(),
        paragraphs: threshold_paragraphs(size, main, spread),
        tables: vec![Table {
            name: "neighbour-counts".into(),
            caption: format!("Neighbours per particle at N = {SWEEP_N}, self included, beside the paper's numbers."),
            columns: ["cloud", "sigma", "mean", "min", "max", "paper"].map(String::from).to_vec(),
            rows: count_rows,
        }],
        figures,
    };
    // With +-V/2 jitter and support 2h, sigma >= 1 guarantees three weighted
    // points per particle: the threshold cannot exceed 1.
    let gate = Gate::new(
        "smallest working sigma, random cloud (paper 1.37; at most 1 by construction)",
        spread.2.max(main),
        Criterion::AtMost(1.0),
    );
    Ok((section, gate))
}

/// Names of the five quantities of the sweep: three at the midpoints, two at the particles.
const SWEEP_QUANTITIES: [&str; 5] = [
    "u (midpoints)",
    "u' (midpoints)",
    "u'' (midpoints)",
    "u' (particles)",
    "u'' (particles)",
];

/// The sweep of one cloud kind over sigma at N = `SWEEP_N`, quadratic basis:
/// the errors of `SWEEP_QUANTITIES` and the neighbour counts, each a list of
/// (sigma, value) (a sigma whose fit fails has no point).
struct Sweep {
    errors: Vec<Vec<(f64, f64)>>,
    mean: Vec<(f64, f64)>,
    min: Vec<(f64, f64)>,
    max: Vec<(f64, f64)>,
}

impl Sweep {
    fn run(kind: CloudKind, sigmas: &[f64]) -> anyhow::Result<Sweep> {
        let mids: Vec<Quantity<1>> = (0..3).map(Quantity::derivative).collect();
        let parts: Vec<Quantity<1>> = (1..3).map(Quantity::derivative).collect();
        let mut errors: Vec<Vec<(f64, f64)>> = vec![Vec::new(); SWEEP_QUANTITIES.len()];
        let (mut mean, mut min, mut max) = (Vec::new(), Vec::new(), Vec::new());
        for &sigma in sigmas {
            let c = cloud::<1>(kind, SWEEP_N, sigma)?;
            let counts = sphmls::Neighbours::search(&c).map(|nb| neighbour_counts(&nb));
            if let Ok((me, mi, ma)) = counts {
                mean.push((sigma, me));
                min.push((sigma, mi as f64));
                max.push((sigma, ma as f64));
            }
            if let Ok((e, _)) = measure(&c, 2, &mids, &parts) {
                for (s, v) in errors
                    .iter_mut()
                    .zip(e.midpoints.iter().chain(&e.particles))
                {
                    s.push((sigma, *v));
                }
            }
        }
        Ok(Sweep {
            errors,
            mean,
            min,
            max,
        })
    }
}

/// Rows of the neighbour-count table at sigma = 1.5 and 2.0, beside the paper's counts.
fn count_rows_at_paper_sigmas(kind: CloudKind, sigmas: &[f64], sweep: &Sweep) -> Vec<Vec<Cell>> {
    let mut rows = Vec::new();
    for &target in &[1.5, 2.0] {
        let k = sigmas.iter().position(|s| (s - target).abs() < 1e-9);
        if let Some(k) = k {
            let paper = match (kind, target == 1.5) {
                (CloudKind::Uniform, true) => "7",
                (CloudKind::Uniform, false) => "9",
                (CloudKind::Random, true) => "6.094 (mean)",
                (CloudKind::Random, false) => "7.875 (mean)",
            };
            rows.push(vec![
                Cell::Text(kind.name().into()),
                Cell::Fixed(target, 1),
                Cell::Fixed(sweep.mean.get(k).map_or(f64::NAN, |p| p.1), 3),
                Cell::Int(sweep.min.get(k).map_or(-1, |p| p.1 as i64)),
                Cell::Int(sweep.max.get(k).map_or(-1, |p| p.1 as i64)),
                Cell::Text(paper.into()),
            ]);
        }
    }
    rows
}

/// The figure of the errors of one cloud kind against sigma (Fig. 7).
fn sweep_figure(kind: CloudKind, errors: Vec<Vec<(f64, f64)>>) -> Figure {
    Figure {
        name: format!("sigma-sweep-{}", kind.name()),
        caption: format!(
            "L2^N errors against sigma, quadratic basis, N = {SWEEP_N}, {} cloud (Fig. 7). Missing points: the \
             moment matrix of some particle is singular.",
            kind.name()
        ),
        plot: Plot::Lines(LinePlot {
            title: format!("sigma sweep, {} cloud, N = {SWEEP_N}", kind.name()),
            x_label: "sigma".into(),
            y_label: "L2 error".into(),
            log_x: false,
            log_y: true,
            series: SWEEP_QUANTITIES
                .iter()
                .zip(errors)
                .map(|(name, points)| Series { label: name.to_string(), points, style: Style::Line })
                .collect(),
            slope_triangles: Vec::new(),
        }),
    }
}

/// The paragraphs on the smallest working sigma (`main` for the main seed,
/// `spread` = (min, mean, max) over the threshold seeds) and the neighbour counts.
fn threshold_paragraphs(size: Size, main: f64, spread: (f64, f64, f64)) -> Vec<String> {
    vec![
        format!(
            "Smallest sigma at which every particle of the random cloud (N = {SWEEP_N}, seed {}) has a regular moment \
             matrix for the quadratic basis, searched down from 2 in steps of {:.3}: **{main:.3}** (paper: 1.37). With \
             a jitter of +-V/2 the two nearest neighbours of a particle lie closer than 2 dx, so for sigma >= 1 (support \
             2h >= 2 dx) every particle has at least three weighted points and the quadratic fit cannot fail: our \
             threshold is at most 1 by construction, and the paper's 1.37 does not follow from the method as written \
             (it would need a smaller support or a stricter conditioning limit).",
            SEED + SWEEP_N as u64,
            sweep_step(size) / 2.0
        ),
        format!(
            "Over {} random clouds (seeds {}..): smallest working sigma min {:.3}, mean {:.3}, max {:.3}. The threshold \
             is set by the widest gap between consecutive particles, so it is a property of one random draw; the paper \
             reports one draw.",
            threshold_seeds(size),
            SEED + 1000,
            spread.0,
            spread.1,
            spread.2
        ),
        "The paper counts 7 / 9 neighbours on the uniform cloud for sigma = 1.5 / 2, as we do (self included), and \
         random means of 6.094 / 7.875. On a periodic random cloud of fixed density the expected count is that of the \
         lattice, 1 + 4 sigma (7 and 9); the paper's lower means suggest a bounded domain or a different count."
            .into(),
    ]
}

/// Smallest sigma (on a grid of half the sweep step) above which every
/// reconstruction on a random cloud works: for the main seed, and
/// (min, mean, max) over several seeds.
fn smallest_working_sigma(size: Size) -> anyhow::Result<(f64, (f64, f64, f64))> {
    let step = sweep_step(size) / 2.0;
    let search = |seed: u64| -> anyhow::Result<f64> {
        let domain = Domain::periodic([0.0], [4.0])?;
        let works = |sigma: f64| -> anyhow::Result<bool> {
            let c = Cloud::jittered(domain.clone(), [SWEEP_N], sigma, 0.5, seed)?;
            Ok(measure(&c, 2, &[], &[]).is_ok())
        };
        // Walk down from sigma = 2 until the first failure.
        let mut sigma = 2.0;
        while sigma - step >= 0.5 - 1e-12 && works(sigma - step)? {
            sigma -= step;
        }
        Ok(sigma)
    };
    let main = search(SEED + SWEEP_N as u64)?;
    let values: Vec<f64> = (0..threshold_seeds(size))
        .map(|s| search(SEED + 1000 + s))
        .collect::<anyhow::Result<_>>()?;
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    Ok((main, (min, mean, max)))
}
