//! The report of `mls-2d`: setup, choices, and the 2D neighbour counts. The
//! convergence study's sections are `report_study`'s; the gates are in
//! [`super::gates`].

use super::super::mls_accuracy::{cloud, neighbour_counts, CloudKind, SEED};
use crate::harness::{Cell, Section, Table};

/// The setup lines of the report at resolutions `levels`.
pub(super) fn setup(levels: &[usize]) -> Vec<String> {
    vec![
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
    ]
}

/// The choices of the report.
pub(super) fn choices() -> Vec<String> {
    vec![
        "Weight: cubic spline M4 with support q < 2 (DESIGN.md 2.1 [choice]).".into(),
        "The paper's \"gradient modulus\" error is measured as |grad u_h - grad u|, which cannot cancel \
         between components."
            .into(),
        "The domain is periodic, as in mls-1d (the paper does not say).".into(),
    ]
}

/// Neighbour counts in 2D on uniform and random clouds beside the paper's numbers.
pub(super) fn counts_section() -> anyhow::Result<Section> {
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
