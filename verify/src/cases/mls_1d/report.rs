//! The report of `mls-1d`: setup, choices, and the sigma sweep section. The
//! convergence study's sections are [`report_study`](super::super::mls_accuracy::report_study)'s; the gates are in
//! [`super::gates`].

use super::super::mls_accuracy::{CloudKind, SEED};
use super::plan::{sweep_step, threshold_seeds, SWEEP_N};
use super::run::{SigmaSweep, Sweep, SWEEP_QUANTITIES};
use crate::harness::{Cell, Figure, LinePlot, Plot, Section, Series, Size, Style, Table};

/// Drops the sigma = 1.5 against 2.0 section of [`report_study`](super::super::mls_accuracy::report_study) when the
/// study ran fewer than two sigmas: it would compare nothing.
pub(crate) fn drop_empty_comparison(sections: &mut Vec<Section>, sigmas: &[f64]) {
    if sigmas.len() < 2 {
        sections.retain(|s| s.tables.iter().all(|t| t.name != "sigma-comparison"));
    }
}

/// The setup lines of the report at resolutions `levels`.
pub(super) fn setup(levels: &[usize]) -> Vec<String> {
    vec![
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
    ]
}

/// The choices of the report.
pub(super) fn choices() -> Vec<String> {
    vec![
        "Weight: cubic spline M4 with support q < 2 (DESIGN.md 2.1 [choice]; the paper's ref. [36] weight is not given).".into(),
        "The domain is periodic (the paper does not say). On a bounded [0, 4] the cubic basis at sigma = 1.5 is \
         singular at the end particles (three weighted points for four terms), yet the paper shows u''' at \
         sigma = 1.5, so its test cannot have been bounded with a support of 2h."
            .into(),
        "A moment matrix is singular when a Cholesky pivot falls below 1e-10 of its diagonal entry.".into(),
    ]
}

/// The section of the sigma sweep of Fig. 7, the neighbour counts of Fig. 8,
/// and the smallest sigma at which every reconstruction on a random cloud works.
pub(super) fn sweep_section(size: Size, sigma_sweep: &SigmaSweep) -> Section {
    let sigmas = &sigma_sweep.sigmas;
    let mut figures = Vec::new();
    let mut count_series: Vec<Series> = Vec::new();
    let mut count_rows = Vec::new();
    for kind in [CloudKind::Uniform, CloudKind::Random] {
        let sweep = sigma_sweep.of(kind);
        count_rows.extend(count_rows_at_paper_sigmas(kind, sigmas, sweep));
        figures.push(sweep_figure(kind, sweep.errors.clone()));
        match kind {
            CloudKind::Uniform => count_series.push(Series {
                label: "uniform".into(),
                points: sweep.max.clone(),
                style: Style::Line,
            }),
            CloudKind::Random => {
                count_series.push(Series {
                    label: "random mean".into(),
                    points: sweep.mean.clone(),
                    style: Style::Line,
                });
                count_series.push(Series {
                    label: "random min".into(),
                    points: sweep.min.clone(),
                    style: Style::DashedLine,
                });
                count_series.push(Series {
                    label: "random max".into(),
                    points: sweep.max.clone(),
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

    let (main, spread) = (sigma_sweep.main, sigma_sweep.spread);
    Section {
        heading: "sigma sweep and neighbour counts (Figs. 7-8)".into(),
        paragraphs: threshold_paragraphs(size, main, spread),
        tables: vec![Table {
            name: "neighbour-counts".into(),
            caption: format!("Neighbours per particle at N = {SWEEP_N}, self included, beside the paper's numbers."),
            columns: ["cloud", "sigma", "mean", "min", "max", "paper"].map(String::from).to_vec(),
            rows: count_rows,
        }],
        figures,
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
