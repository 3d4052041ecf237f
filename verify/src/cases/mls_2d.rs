//! Case `mls-2d` (Section 4.1, Figs. 9-10): accuracy of the MLS reconstruction
//! of `u = sin(2 pi x) sin(2 pi y)` on [0, 4]², and the 2D neighbour counts.

use super::mls_1d::{drop_empty_comparison, study_configs, study_parameters};
use super::mls_accuracy::{
    cloud, neighbour_counts, report_study, study, CloudKind, Quantity, QuantitySpec, SEED,
};
use crate::harness::{Case, CaseReport, Cell, Context, ParamSpec, Section, Size, Table};

/// The 2D MLS accuracy test of the paper.
pub struct Mls2d;

/// Wall time of the small size with 2 threads on this 2-core machine:
/// the unit of [`Mls2d::estimated_seconds`].
const SMALL_SECONDS_2_THREADS: f64 = 13.9;

/// Particles of the convergence study, over its levels and configurations.
fn work(levels: &[usize], degrees: &[usize], sigmas: &[f64]) -> f64 {
    let particles: f64 = levels.iter().map(|&n| (n * n) as f64).sum();
    particles * (degrees.len() * sigmas.len()) as f64
}

fn levels(size: Size) -> Vec<usize> {
    match size {
        Size::Quick => vec![32, 64, 128],
        Size::Small | Size::Paper => vec![32, 64, 128, 256],
    }
}

fn midpoint_quantities() -> Vec<QuantitySpec<2>> {
    vec![
        QuantitySpec {
            name: "u",
            quantity: Quantity::derivative(0),
            order: 0,
            min_degree: 1,
        },
        QuantitySpec {
            name: "grad u",
            quantity: Quantity::Gradient,
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "laplacian u",
            quantity: Quantity::laplacian(),
            order: 2,
            min_degree: 2,
        },
    ]
}

fn particle_quantities() -> Vec<QuantitySpec<2>> {
    vec![
        QuantitySpec {
            name: "grad u",
            quantity: Quantity::Gradient,
            order: 1,
            min_degree: 1,
        },
        QuantitySpec {
            name: "laplacian u",
            quantity: Quantity::laplacian(),
            order: 2,
            min_degree: 2,
        },
        QuantitySpec {
            name: "u_xxx",
            quantity: Quantity::derivative(3),
            order: 3,
            min_degree: 3,
        },
    ]
}

impl Case for Mls2d {
    fn name(&self) -> &'static str {
        "mls-2d"
    }

    fn title(&self) -> &'static str {
        "MLS reconstruction accuracy in 2D"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.1, Figs. 9-10"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| format!("{n}²")).collect();
        format!(
            "N = {}, bases k = 2, 3, sigma 1.5 and 2.0, uniform and random",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        study_parameters()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let (degrees, sigmas) = study_configs(ctx);
        let scale = work(&levels(ctx.size), &degrees, &sigmas)
            / work(&levels(Size::Small), &[2, 3], &[1.5, 2.0]);
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let levels = levels(ctx.size);
        let (degrees, sigmas) = study_configs(ctx);
        let curves = study::<2>(
            &levels,
            &degrees,
            &sigmas,
            &midpoint_quantities(),
            &particle_quantities(),
        )?;
        let (mut sections, gates) = report_study(&curves, &levels, |n| 4.0 / n as f64);
        drop_empty_comparison(&mut sections, &sigmas);
        sections.push(counts_section()?);
        Ok(CaseReport {
            setup: vec![
                "Domain [0, 4]², periodic; u(x, y) = sin(2 pi x) sin(2 pi y) (eq. 25).".into(),
                format!(
                    "Resolutions N = {} particles, dx = 4/n, V = dx², h = sigma sqrt(V) (eq. 8).",
                    levels.iter().map(|n| format!("{n}²")).collect::<Vec<_>>().join(", ")
                ),
                format!(
                    "Uniform lattice; random cloud: each coordinate perturbed uniformly in [-dx/2, dx/2] (ChaCha8, \
                     seed {SEED} + n)."
                ),
                "Errors (L2^N, root mean square): the reconstruction u, the gradient (Euclidean norm of the error \
                 vector), the Laplacian, and for the cubic basis the third derivative u_xxx at the particles."
                    .into(),
            ],
            choices: vec![
                "Weight: cubic spline M4 with support q < 2 (DESIGN.md 2.1 [choice]).".into(),
                "The paper's \"gradient modulus\" error is measured as |grad u_h - grad u|, which cannot cancel \
                 between components."
                    .into(),
                "The domain is periodic, as in mls-1d (the paper does not say).".into(),
            ],
            sections,
            gates,
        })
    }
}

/// Neighbour counts in 2D on uniform and random clouds beside the paper's numbers.
fn counts_section() -> anyhow::Result<Section> {
    let mut rows = Vec::new();
    for kind in [CloudKind::Uniform, CloudKind::Random] {
        for sigma in [1.5, 2.0] {
            let c = cloud::<2>(kind, 64, sigma)?;
            let nb = sphmls::Neighbours::search(&c)?;
            let (mean, min, max) = neighbour_counts(&nb);
            let paper = match (kind, sigma == 1.5) {
                (CloudKind::Uniform, true) => "25",
                (CloudKind::Uniform, false) => "49",
                _ => "-",
            };
            rows.push(vec![
                Cell::Text(kind.name().into()),
                Cell::Fixed(sigma, 1),
                Cell::Fixed(mean, 2),
                Cell::Int(min as i64),
                Cell::Int(max as i64),
                Cell::Text(paper.into()),
            ]);
        }
    }
    Ok(Section {
        heading: "Neighbour counts in 2D".into(),
        paragraphs: vec![
            "On the uniform lattice, the support |x_j - x_i| <= 2h holds 29 particles at sigma = 1.5 (self included); \
             the paper's 25 leaves out the four at exactly 2h = 3 dx, where the weight is zero anyway (DESIGN.md 2). \
             Max on the uniform cloud is the interior count."
                .into(),
        ],
        tables: vec![Table {
            name: "neighbour-counts-2d".into(),
            caption: "Neighbours per particle at 64², self included.".into(),
            columns: ["cloud", "sigma", "mean", "min", "max", "paper"].map(String::from).to_vec(),
            rows,
        }],
        figures: Vec::new(),
    })
}
